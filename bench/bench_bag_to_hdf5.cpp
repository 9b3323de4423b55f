// bag_to_hdf5 against python rosbag + h5py (peer_bag_to_hdf5.py) on the same large bags, in the
// same run: messages/s and peak resident memory of each, at several bag sizes (memory must stay flat).
// The bags (a 32-joint robot's joint_states at 500 Hz, 12 effort command topics at 250 Hz with
// dropouts) are written into --dir and deleted afterwards; both outputs are checked to be equal.
#include <rosbag/bag.h>
#include <sensor_msgs/JointState.h>
#include <std_msgs/Float64.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <random>
#include <thread>

#include "corimp/data/error.h"
#include "corimp/data/hdf5_dataset.h"

namespace {

constexpr int kPublishedJoints = 32;
constexpr int kCommandedJoints = 12;

std::string jointName(int j) {
  char name[16];
  std::snprintf(name, sizeof name, "joint_%02d", j);
  return name;
}

/// Records until the bag holds `bytes`; returns the number of messages written.
long writeBag(const std::string& path, std::uint64_t bytes) {
  rosbag::Bag bag(path, rosbag::bagmode::Write);
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  sensor_msgs::JointState state;
  for (int j = 0; j < kPublishedJoints; ++j) state.name.push_back(jointName(j));
  state.position.resize(kPublishedJoints);
  state.velocity.resize(kPublishedJoints);
  state.effort.resize(kPublishedJoints);
  std::vector<std::string> command_topics;
  for (int j = 0; j < kCommandedJoints; ++j) command_topics.push_back("/" + jointName(j) + "/command");
  std_msgs::Float64 command;
  long messages = 0;
  for (long tick = 0; bag.getSize() < bytes || tick % 1000 != 0; ++tick) {  // 2 ms ticks, whole seconds
    ros::Time now;
    now.fromNSec(1'000'000'000'000ull + static_cast<std::uint64_t>(tick) * 2'000'000ull);
    state.header.stamp = now;
    for (int j = 0; j < kPublishedJoints; ++j) {
      state.position[j] = std::sin(1e-3 * tick + j);
      state.velocity[j] = std::cos(1e-3 * tick + j);
      state.effort[j] = uniform(rng);
    }
    bag.write("/joint_states", now, state);
    ++messages;
    if (tick % 2 != 0) continue;
    for (int j = 0; j < kCommandedJoints; ++j) {
      if (rng() % 50 == 0) continue;  // a 2% message drop: two in a row make the channel stale
      command.data = uniform(rng);
      bag.write(command_topics[j], now + ros::Duration(0, 500'000), command);
      ++messages;
    }
  }
  bag.close();
  return messages;
}

/// \brief Wall time, CPU time and peak resident memory of one child process.
struct ChildRun {
  double seconds = 0.0;
  double cpu_seconds = 0.0;  ///< user + system: what the shared, loaded machine does not distort
  double peak_mib = 0.0;
};

/// Runs `argv` and samples the child's own VmHWM until it exits (wait4's ru_maxrss would also count
/// the memory of this forking process).
ChildRun runChild(const std::vector<std::string>& argv) {
  std::vector<char*> args;
  for (const std::string& arg : argv) args.push_back(const_cast<char*>(arg.c_str()));
  args.push_back(nullptr);
  const auto started = std::chrono::steady_clock::now();
  const pid_t pid = fork();
  if (pid == 0) {
    if (std::freopen("/dev/null", "w", stdout) == nullptr) _exit(127);  // the table is ours to print
    execv(args[0], args.data());
    _exit(127);
  }
  ChildRun run;
  const std::string status_path = "/proc/" + std::to_string(pid) + "/status";
  int status = 0;
  rusage usage{};
  while (wait4(pid, &status, WNOHANG, &usage) == 0) {
    std::ifstream proc(status_path);
    for (std::string line; std::getline(proc, line);)
      if (line.rfind("VmHWM:", 0) == 0) run.peak_mib = std::max(run.peak_mib, std::stod(line.substr(6)) / 1024.0);
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  run.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  run.cpu_seconds =
      usage.ru_utime.tv_sec + usage.ru_stime.tv_sec + 1e-6 * (usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) throw corimp::Error(argv[0] + " failed");
  return run;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"bag_to_hdf5 vs python rosbag + h5py: messages/s and peak memory"};
  std::vector<double> sizes_mb = {256, 1024};
  std::string dir = "/tmp", json_path;
  app.add_option("--sizes-mb", sizes_mb, "bag sizes to convert (MiB)")->delimiter(',');
  app.add_option("--dir", dir, "where to write the bags (deleted afterwards)");
  app.add_option("--json", json_path, "also write the results as JSON");
  bool keep_bag = false;
  app.add_flag("--keep-bag", keep_bag, "keep the last bag (and its config) to convert it again by hand");
  CLI11_PARSE(app, argc, argv);

  std::vector<std::string> joints;
  for (int j = 0; j < kCommandedJoints; ++j) joints.push_back(jointName(j));
  std::string joint_list;
  for (const std::string& joint : joints) joint_list += (joint_list.empty() ? "" : ",") + joint;
  const std::string stem = dir + "/corimp_bench_bag_" + std::to_string(getpid());
  const std::string config_path = stem + ".yaml";
  {
    std::ofstream config(config_path);
    config << "joints: [" << joint_list << "]\nrate: 100\ntime_source: record\nstale_after: 0.01\n"
           << "episodes: {gap: 0.05}\n";
  }
  nlohmann::json results = nlohmann::json::array();
  const std::string bag = stem + ".bag", ours = stem + "_ours.hdf5", theirs = stem + "_peer.hdf5";
  const auto remove_data = [&] {
    for (const std::string& path : {ours, theirs}) std::filesystem::remove(path);
    if (!keep_bag) std::filesystem::remove(bag);
  };
  try {
    // msg/s per CPU-second (user + system) and per wall second; ratio = peer CPU time / ours.
    std::printf("%8s %9s | %7s %7s %10s %10s %7s | %7s %7s %10s %10s %7s | %6s %6s\n", "bag MiB", "messages", "ours s",
                "cpu s", "msg/cpu-s", "msg/wall-s", "MiB", "peer s", "cpu s", "msg/cpu-s", "msg/wall-s", "MiB", "cpu x",
                "wall x");
    std::fflush(stdout);
    for (double size_mb : sizes_mb) {
      const long messages = writeBag(bag, static_cast<std::uint64_t>(size_mb * 1024 * 1024));
      const double actual_mib = std::filesystem::file_size(bag) / (1024.0 * 1024.0);
      const ChildRun cpp = runChild({CORIMP_TOOL_DIR "/bag_to_hdf5", bag, "-o", ours, "--config", config_path, "-q"});
      const ChildRun peer =
          runChild({"/usr/bin/python3", CORIMP_BENCH_DIR "/peer_bag_to_hdf5.py", bag, "-o", theirs, "--joints",
                    joint_list, "--rate", "100", "--stale-after", "0.01", "--gap", "0.05"});
      const corimp::Transitions a = corimp::readDataset(ours), b = corimp::readDataset(theirs);
      const bool equal = a.observations == b.observations && a.actions == b.actions && a.action_mask == b.action_mask &&
                         a.timeouts == b.timeouts;
      remove_data();
      if (!equal) throw corimp::Error("outputs differ at bag size " + std::to_string(size_mb) + " MiB");
      std::printf("%8.0f %9ld | %7.2f %7.2f %10.0f %10.0f %7.1f | %7.2f %7.2f %10.0f %10.0f %7.1f | %5.1fx %5.1fx\n",
                  actual_mib, messages, cpp.seconds, cpp.cpu_seconds, messages / cpp.cpu_seconds,
                  messages / cpp.seconds, cpp.peak_mib, peer.seconds, peer.cpu_seconds, messages / peer.cpu_seconds,
                  messages / peer.seconds, peer.peak_mib, peer.cpu_seconds / cpp.cpu_seconds,
                  peer.seconds / cpp.seconds);
      std::fflush(stdout);
      results.push_back({{"bag_mib", actual_mib},
                         {"messages", messages},
                         {"rows", a.rows()},
                         {"ours_seconds", cpp.seconds},
                         {"ours_cpu_seconds", cpp.cpu_seconds},
                         {"ours_messages_per_second", messages / cpp.seconds},
                         {"ours_peak_mib", cpp.peak_mib},
                         {"peer_seconds", peer.seconds},
                         {"peer_cpu_seconds", peer.cpu_seconds},
                         {"peer_messages_per_second", messages / peer.seconds},
                         {"peer_peak_mib", peer.peak_mib},
                         {"cpu_ratio", peer.cpu_seconds / cpp.cpu_seconds},
                         {"wall_ratio", peer.seconds / cpp.seconds},
                         {"outputs_equal", equal}});
    }
  } catch (const std::exception& e) {
    remove_data();
    std::filesystem::remove(config_path);
    std::cerr << "bench_bag_to_hdf5: error: " << e.what() << std::endl;
    return 1;
  }
  if (keep_bag)
    std::printf("kept %s and %s\n", bag.c_str(), config_path.c_str());
  else
    std::filesystem::remove(config_path);
  if (!json_path.empty()) std::ofstream(json_path) << results.dump(2) << "\n";
  return 0;
}
