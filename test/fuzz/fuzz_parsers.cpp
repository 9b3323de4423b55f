// Fuzzes the parsers of fuzz_targets.h with mutations of real files (a seeded mutation loop of our own:
// the library is built with gcc and without sanitizers, so each input runs in a forked child instead,
// where a crash, a hang or an allocation beyond the cap cannot take the driver down).
//
//   fuzz_parsers list
//   fuzz_parsers replay --target T FILE|DIR...            every input once; exit 1 if one fails
//   fuzz_parsers run --target T --corpus DIR [--seconds S | --inputs N] [--seed N] [--failures DIR]
//
// Outcome of one input: accepted, or rejected with one clear line (a corimp::Error); a failure is
// anything else — a crash, a hang (> --timeout s), std::bad_alloc under the --cap-mb address-space
// cap, another exception type, an error message that is empty or spans lines, a NaN in an output, or a
// file left in the scratch folder that should not be there. Crashes and hangs with libhdf5 on the stack
// are counted apart: the exit status counts only ours.
#include <dlfcn.h>
#include <execinfo.h>
#include <fcntl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <random>
#include <sstream>

#include "corimp/data/error.h"
#include "corimp/data/read_watchdog.h"
#include "fuzz_targets.h"

namespace fs = std::filesystem;
using corimp::ReadWatchdog;
using corimp::fuzz::FuzzTarget;

namespace {

struct Limits {
  int timeout_seconds = 5;
  long cap_mb = 2048;
  bool in_process = false;  ///< no child: for a debugger (the first input's outcome ends the driver)
};

/// Failed: ours to fix. InLibhdf5: a crash or hang with libhdf5 on the stack (corrupted metadata that
/// Debian's HDF5 1.10 itself does not survive; no check of ours runs before the call that dies).
enum class Verdict { Accepted, Rejected, Failed, InLibhdf5 };

struct Outcome {
  Verdict verdict = Verdict::Failed;
  std::string message;  ///< the rejection's line, or what failed
};

std::string readBytes(const std::string& path) {
  std::ifstream file(path, std::ios::binary);
  if (!file) throw corimp::Error(path + ": cannot read");
  return std::string(std::istreambuf_iterator<char>(file), std::istreambuf_iterator<char>());
}

void writeBytes(const std::string& path, const std::string& bytes) {
  std::ofstream file(path, std::ios::binary | std::ios::trunc);
  file.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!file) throw corimp::Error(path + ": cannot write");
}

int g_message_fd = -1;

/// A fatal signal (or the hang alarm) in the child: is libhdf5 on the stack? Then say so and exit 30;
/// otherwise die of the signal, as a crash or hang of ours.
void onFatalSignal(int sig) {
  void* frames[64];
  const int depth = backtrace(frames, 64);
  for (int i = 0; i < depth; ++i) {
    Dl_info info;
    if (dladdr(frames[i], &info) != 0 && info.dli_fname != nullptr && std::strstr(info.dli_fname, "libhdf5")) {
      char text[96];
      const int n = std::snprintf(text, sizeof text, "inside libhdf5: %s (%s)", sig == SIGALRM ? "hang" : "crash",
                                  strsignal(sig));
      if (write(g_message_fd, text, static_cast<size_t>(n)) < 0) _exit(31);
      _exit(30);
    }
  }
  std::signal(sig, SIG_DFL);
  std::raise(sig);
}

/// Child side: exit code 0 accepted, 10 rejected, 20 a failure, 30 a failure inside libhdf5; the message
/// goes through `fd`.
[[noreturn]] void runChild(const FuzzTarget& target, const std::string& input, const std::string& scratch,
                           const Limits& limits, int fd) {
  const rlim_t cap = static_cast<rlim_t>(limits.cap_mb) << 20;
  const rlimit address_space{cap, cap};
  setrlimit(RLIMIT_AS, &address_space);
  g_message_fd = fd;
  void* warm[1];
  backtrace(warm, 1);  // loads the unwinder now: the signal handler must not
  struct sigaction action {};
  action.sa_handler = onFatalSignal;
  action.sa_flags = SA_RESETHAND;
  for (const int sig : {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT, SIGALRM}) sigaction(sig, &action, nullptr);
  // A read our watchdog finds stuck is its one line, a rejection; it must fire before the hang alarm.
  ReadWatchdog::setStuckHandler([](const char* line) {
    if (write(g_message_fd, line, std::strlen(line)) < 0) _exit(31);
    _exit(10);
  });
  setenv("CORIMP_READ_TIMEOUT", std::to_string(std::max(1, limits.timeout_seconds / 2)).c_str(), 1);
  alarm(static_cast<unsigned>(limits.timeout_seconds));
  const int null = open("/dev/null", O_WRONLY);
  dup2(null, STDOUT_FILENO);
  dup2(null, STDERR_FILENO);
  int code = 20;
  std::string message;
  try {
    target.run(input, scratch);
    code = 0;
  } catch (const corimp::fuzz::FuzzFailure& e) {
    message = e.what();
  } catch (const corimp::Error& e) {
    message = e.what();
    code = 10;
    if (message.empty() || message.find('\n') != std::string::npos) {
      message = "rejected with an error that is empty or spans lines: " + message;
      code = 20;
    }
  } catch (const std::bad_alloc&) {
    message = "allocation beyond the " + std::to_string(limits.cap_mb) + " MiB cap";
  } catch (const std::exception& e) {
    message = std::string("not a corimp::Error: ") + e.what();
  }
  if (!message.empty() && write(fd, message.data(), std::min<size_t>(message.size(), 4000)) < 0) code = 20;
  _exit(code);
}

/// The files a target may leave in its scratch folder: its input, and the bag target's converted file
/// (empty folders are no output).
bool allowedLeftover(const std::string& name, const std::string& input_name, Verdict verdict) {
  return name == input_name || (verdict == Verdict::Accepted && name == "converted.h5");
}

Outcome runOne(const FuzzTarget& target, const std::string& bytes, const std::string& scratch, const Limits& limits) {
  fs::remove_all(scratch);
  fs::create_directories(scratch);
  const std::string input_name = "input" + target.extension;
  const std::string input = scratch + "/" + input_name;
  writeBytes(input, bytes);
  int pipe_fds[2];
  if (pipe(pipe_fds) != 0) throw corimp::Error("pipe failed");
  const pid_t child = limits.in_process ? 0 : fork();
  if (child < 0) throw corimp::Error("fork failed");
  if (child == 0) {
    close(pipe_fds[0]);
    runChild(target, input, scratch, limits, pipe_fds[1]);
  }
  close(pipe_fds[1]);
  std::string message;
  char buffer[512];
  for (ssize_t n; (n = read(pipe_fds[0], buffer, sizeof buffer)) > 0;) message.append(buffer, static_cast<size_t>(n));
  close(pipe_fds[0]);
  int status = 0;
  waitpid(child, &status, 0);

  Outcome outcome;
  if (WIFSIGNALED(status)) {
    const int sig = WTERMSIG(status);
    outcome.message = sig == SIGALRM ? "hang: over " + std::to_string(limits.timeout_seconds) + " s"
                                     : std::string("crash: signal ") + strsignal(sig);
    return outcome;
  }
  const int code = WEXITSTATUS(status);
  outcome.message = message;
  if (code == 30) outcome.verdict = Verdict::InLibhdf5;
  if (code == 0) outcome.verdict = Verdict::Accepted;
  if (code == 10) outcome.verdict = Verdict::Rejected;
  if (code != 0 && code != 10) return outcome;
  for (const fs::directory_entry& entry : fs::recursive_directory_iterator(scratch))
    if (entry.is_regular_file() && !allowedLeftover(entry.path().filename().string(), input_name, outcome.verdict)) {
      outcome.verdict = Verdict::Failed;
      outcome.message = "left " + entry.path().filename().string() + " behind after " +
                        (code == 0 ? "accepting" : "rejecting: " + message);
      break;
    }
  return outcome;
}

// ---- mutations ----

class Mutator {
 public:
  Mutator(std::vector<std::string> corpus, bool text, std::uint64_t seed)
      : corpus_(std::move(corpus)), text_(text), rng_(seed) {}

  std::string next() {
    std::string bytes = corpus_[pick(corpus_.size())];
    const int count = 1 + static_cast<int>(pick(4));
    for (int i = 0; i < count; ++i) mutate(bytes);
    return bytes;
  }

 private:
  std::size_t pick(std::size_t n) { return n == 0 ? 0 : std::uniform_int_distribution<std::size_t>(0, n - 1)(rng_); }

  /// Offsets near the start half of the time: HDF5 and bag headers (superblock, object headers,
  /// record headers) sit there, and most of a file is array data.
  std::size_t offset(const std::string& bytes) {
    if (bytes.empty()) return 0;
    return pick(2) == 0 ? pick(std::min<std::size_t>(bytes.size(), 4096)) : pick(bytes.size());
  }

  template <typename T>
  void overwrite(std::string& bytes, T value) {
    if (bytes.size() < sizeof value) return;
    const std::size_t at = std::min(offset(bytes), bytes.size() - sizeof value);
    std::memcpy(&bytes[at], &value, sizeof value);
  }

  void mutate(std::string& bytes) {
    if (text_ && pick(2) == 0) return mutateText(bytes);
    static const std::int64_t kInts[] = {
        0, 1, -1, 255, 65535, 0x7fffffff, -0x80000000LL, 0x100000000LL, 0x7fffffffffffffffLL, 1LL << 40};
    static const float kFloats[] = {NAN, INFINITY, -INFINITY, 1e30f, -1e30f, 0.0f};
    switch (pick(8)) {
      case 0:
        for (std::size_t i = 0, n = 1 + pick(8); i < n && !bytes.empty(); ++i)
          bytes[offset(bytes)] ^= static_cast<char>(1u << pick(8));
        break;
      case 1:
        if (!bytes.empty()) bytes[offset(bytes)] = static_cast<char>(pick(256));
        break;
      case 2:
        overwrite(bytes, static_cast<std::int32_t>(kInts[pick(std::size(kInts))]));
        break;
      case 3:
        overwrite(bytes, kInts[pick(std::size(kInts))]);
        break;
      case 4:
        overwrite(bytes, kFloats[pick(std::size(kFloats))]);
        break;
      case 5:
        bytes.resize(pick(bytes.size() + 1));  // truncated
        break;
      case 6: {
        const std::size_t at = offset(bytes);
        bytes.erase(at, pick(std::min<std::size_t>(bytes.size() - at, 512) + 1));
        break;
      }
      default: {  // a piece of another corpus file spliced in
        const std::string& other = corpus_[pick(corpus_.size())];
        const std::size_t from = pick(other.size()), length = pick(std::min<std::size_t>(other.size() - from, 512) + 1);
        bytes.insert(std::min(offset(bytes), bytes.size()), other.substr(from, length));
      }
    }
  }

  /// YAML-aware: numbers made extreme, lines dropped, doubled or taken from another file.
  void mutateText(std::string& text) {
    std::vector<std::string> lines;
    std::istringstream in(text);
    for (std::string line; std::getline(in, line);) lines.push_back(line);
    if (lines.empty()) lines.push_back("");
    static const char* kValues[] = {"-1",    "0",    "1e308", "nan", "-.inf", "99999999999999999999",
                                    "\"\"",  "[]",   "{}",    "~",   "[1, 2", "1..0",
                                    "0.5.5", "true", "-0"};
    const std::size_t at = pick(lines.size());
    std::string& line = lines[at];
    switch (pick(5)) {
      case 0: {
        const std::size_t colon = line.find(": ");
        if (colon != std::string::npos) line = line.substr(0, colon + 2) + kValues[pick(std::size(kValues))];
        break;
      }
      case 1:
        lines.erase(lines.begin() + static_cast<long>(at));
        break;
      case 2:
        lines.insert(lines.begin() + static_cast<long>(at), line);
        break;
      case 3: {
        std::istringstream other(corpus_[pick(corpus_.size())]);
        std::vector<std::string> other_lines;
        for (std::string l; std::getline(other, l);) other_lines.push_back(l);
        if (!other_lines.empty())
          lines.insert(lines.begin() + static_cast<long>(at), other_lines[pick(other_lines.size())]);
        break;
      }
      default:
        line = (pick(2) ? "  " : "") + line.substr(std::min<std::size_t>(line.size(), pick(3)));  // indentation
    }
    text.clear();
    for (const std::string& l : lines) text += l + "\n";
  }

  std::vector<std::string> corpus_;
  bool text_;
  std::mt19937_64 rng_;
};

std::vector<std::string> inputFiles(const std::vector<std::string>& paths) {
  std::vector<std::string> files;
  for (const std::string& path : paths) {
    if (fs::is_directory(path)) {
      for (const fs::directory_entry& entry : fs::directory_iterator(path))
        if (entry.is_regular_file() && entry.path().extension() != ".why") files.push_back(entry.path().string());
    } else if (fs::exists(path)) {
      files.push_back(path);
    } else {
      throw corimp::Error(path + ": no such file or folder");
    }
  }
  std::sort(files.begin(), files.end());
  return files;
}

std::string hexHash(const std::string& bytes) {
  std::ostringstream text;
  text << std::hex << std::hash<std::string>{}(bytes);
  return text.str();
}

struct Tally {
  long inputs = 0, accepted = 0, rejected = 0, failures = 0, in_libhdf5 = 0;
  void add(Verdict verdict) {
    ++inputs;
    (verdict == Verdict::Accepted   ? accepted
     : verdict == Verdict::Rejected ? rejected
     : verdict == Verdict::Failed   ? failures
                                    : in_libhdf5) += 1;
  }
};

/// target, inputs, accepted, rejected, failures (ours), failures inside libhdf5
void printTally(const std::string& target, const Tally& tally) {
  std::printf("%-16s %9ld %9ld %9ld %9ld %9ld\n", target.c_str(), tally.inputs, tally.accepted, tally.rejected,
              tally.failures, tally.in_libhdf5);
}

std::string scratchDir() { return (fs::temp_directory_path() / ("corimp-fuzz-" + std::to_string(getpid()))).string(); }

int replay(const FuzzTarget& target, const std::vector<std::string>& paths, const Limits& limits, bool verbose) {
  Tally tally;
  const std::string scratch = scratchDir();
  for (const std::string& file : inputFiles(paths)) {
    const Outcome outcome = runOne(target, readBytes(file), scratch, limits);
    tally.add(outcome.verdict);
    static const char* kNames[] = {"accepted", "rejected", "FAILED", "libhdf5"};
    if (verbose || outcome.verdict == Verdict::Failed)
      std::printf("%s %s%s%s\n", kNames[static_cast<int>(outcome.verdict)], file.c_str(),
                  outcome.message.empty() ? "" : ": ", outcome.message.c_str());
  }
  fs::remove_all(scratch);
  printTally(target.name, tally);
  return tally.failures == 0 ? 0 : 1;
}

int fuzz(const FuzzTarget& target, const std::vector<std::string>& corpus_paths, double seconds, long inputs,
         std::uint64_t seed, const std::string& failures_dir, const Limits& limits) {
  std::vector<std::string> corpus;
  for (const std::string& file : inputFiles(corpus_paths)) corpus.push_back(readBytes(file));
  if (corpus.empty()) throw corimp::Error("--corpus: no files to start from");
  Mutator mutator(corpus, target.extension == ".yaml", seed);
  const std::string scratch = scratchDir();
  const auto start = std::chrono::steady_clock::now();
  const auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
  Tally tally;
  while ((inputs > 0 && tally.inputs < inputs) || (inputs <= 0 && elapsed() < seconds)) {
    const std::string bytes = mutator.next();
    const Outcome outcome = runOne(target, bytes, scratch, limits);
    tally.add(outcome.verdict);
    if (outcome.verdict != Verdict::Failed && outcome.verdict != Verdict::InLibhdf5) continue;
    std::fprintf(stderr, "%s: failure: %s\n", target.name.c_str(), outcome.message.c_str());
    if (!failures_dir.empty()) {
      const std::string folder = failures_dir + (outcome.verdict == Verdict::Failed ? "/" : "/libhdf5/") + target.name;
      const std::string base = folder + "/" + hexHash(bytes);
      fs::create_directories(folder);
      writeBytes(base + target.extension, bytes);
      writeBytes(base + ".why", outcome.message + "\n");
    }
  }
  fs::remove_all(scratch);
  printTally(target.name, tally);
  return tally.failures == 0 ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Fuzzes corimp's file parsers with mutated real files; each input runs in a child process."};
  app.require_subcommand(1);
  Limits limits;
  app.add_option("--timeout", limits.timeout_seconds, "seconds an input may take before it counts as a hang");
  app.add_option("--cap-mb", limits.cap_mb, "address-space cap of the child, MiB");
  app.add_flag("--in-process", limits.in_process, "run the input in this process (to debug one input)");
  std::string target_name, failures_dir;
  std::vector<std::string> paths, corpus;
  double seconds = 10.0;
  long inputs = 0;
  std::uint64_t seed = 1;
  CLI::App* list = app.add_subcommand("list", "the targets");
  CLI::App* replay_cmd = app.add_subcommand("replay", "run every input once");
  replay_cmd->add_option("--target", target_name, "target")->required();
  replay_cmd->add_option("inputs", paths, "files or folders")->required();
  bool verbose = false;
  replay_cmd->add_flag("--verbose", verbose, "print every input's outcome");
  CLI::App* run_cmd = app.add_subcommand("run", "mutate the corpus for a while");
  run_cmd->add_option("--target", target_name, "target")->required();
  run_cmd->add_option("--corpus", corpus, "files or folders to mutate")->required();
  run_cmd->add_option("--seconds", seconds, "how long (unless --inputs)");
  run_cmd->add_option("--inputs", inputs, "how many inputs (overrides --seconds)");
  run_cmd->add_option("--seed", seed, "seed of the mutations");
  run_cmd->add_option("--failures", failures_dir, "save failing inputs in DIR/<target>/ (with a .why)");
  CLI11_PARSE(app, argc, argv);
  try {
    if (list->parsed()) {
      for (const FuzzTarget& target : corimp::fuzz::fuzzTargets()) std::printf("%s\n", target.name.c_str());
      return 0;
    }
    const FuzzTarget& target = corimp::fuzz::fuzzTarget(target_name);
    if (replay_cmd->parsed()) return replay(target, paths, limits, verbose);
    return fuzz(target, corpus, seconds, inputs, seed, failures_dir, limits);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzz_parsers: error: %s\n", e.what());
    return 2;
  }
}
