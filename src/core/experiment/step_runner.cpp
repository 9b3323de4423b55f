#include "corimp/experiment/step_runner.h"

#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>

#include "corimp/data/atomic_file.h"
#include "corimp/data/error.h"
#include "corimp/data/json_file.h"
#include "corimp/experiment/process.h"

namespace corimp::experiment {
namespace {

volatile std::sig_atomic_t g_child = 0;
volatile std::sig_atomic_t g_interrupted = 0;

void passOnStop(int) {
  g_interrupted = 1;
  if (g_child > 0) kill(static_cast<pid_t>(g_child), SIGINT);
}

bool exists(const std::string& path) {
  struct stat info;
  return stat(path.c_str(), &info) == 0;
}

/// The line that says why a tool failed: its last "error:" line, else its last line.
std::string failureLine(const std::string& log_path) {
  std::ifstream log(log_path);
  std::string line, last, last_error;
  while (std::getline(log, line)) {
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    last = line;
    if (line.find("error") != std::string::npos) last_error = line;
  }
  std::string reason = last_error.empty() ? last : last_error;
  if (reason.size() > 300) reason = reason.substr(0, 300) + "...";
  return reason;
}

/// What a step's result depends on: its arguments (not the tool's path: a rebuild elsewhere changes no result).
std::string settingsOf(const Step& step) {
  std::string settings;
  for (std::size_t i = 1; i < step.argv.size(); ++i) settings += (i > 1 ? " " : "") + step.argv[i];
  return settings;
}

std::string readText(const std::string& path) {
  std::ifstream file(path);
  return std::string(std::istreambuf_iterator<char>(file), std::istreambuf_iterator<char>());
}

/// An earlier attempt of the step with other settings (the YAML was edited between invocations) leaves
/// outputs, or a training's checkpoint, that must not be kept or resumed.
void removeOtherSettingsOutputs(const Plan& plan, const Step& step) {
  const std::string settings_path = stepDir(plan, step) + "/settings.txt";
  const std::string settings = settingsOf(step);
  if (exists(settings_path) && readText(settings_path) != settings + "\n") {
    for (const std::string& output : step.outputs) std::filesystem::remove(output);
    if (step.kind == "train" && !step.outputs.empty())  // the agent's folder: checkpoint, curve, snapshots
      std::filesystem::remove_all(std::filesystem::path(step.outputs.front()).parent_path());
  }
  writeFileAtomically(settings_path, settings + "\n");
}

std::string hostName() {
  char name[256] = {0};
  gethostname(name, sizeof name - 1);
  return name;
}

}  // namespace

std::string stepDir(const Plan& plan, const Step& step) { return plan.out_dir + "/steps/" + step.id; }

StepStatus readStepStatus(const Plan& plan, const Step& step) {
  StepStatus status;
  std::ifstream file(stepDir(plan, step) + "/status.json");
  if (!file) return status;
  try {
    const nlohmann::json json = nlohmann::json::parse(file);
    status.exit_code = json.at("exit_code");
    status.seconds = json.at("seconds");
    status.error = json.at("error");
    status.host = json.value("host", "");
    if (json.contains("settings") && json.at("settings").get<std::string>() != settingsOf(step))
      return StepStatus{};  // made with other settings: make it again
  } catch (const nlohmann::json::exception&) {
    return status;  // unreadable: as if it never ran (status files are written atomically)
  }
  status.state = status.exit_code == 0 ? StepState::Done : StepState::Failed;
  if (status.state == StepState::Done)
    for (const std::string& output : step.outputs)
      if (!exists(output)) {
        status.state = StepState::Pending;  // its output was removed: make it again
        break;
      }
  return status;
}

void clearStepStatus(const Plan& plan, const Step& step) {
  std::filesystem::remove(stepDir(plan, step) + "/status.json");
}

int runStep(const Plan& plan, const Step& step) {
  const std::string dir = stepDir(plan, step);
  std::filesystem::create_directories(dir);
  for (const std::string& output : step.outputs)
    std::filesystem::create_directories(std::filesystem::path(output).parent_path());
  removeOtherSettingsOutputs(plan, step);
  const std::string log_path = dir + "/log.txt";
  {
    std::ofstream log(log_path, std::ios::app);
    log << "# " << hostName() << ":";
    for (const std::string& arg : step.argv) log << " " << arg;
    log << "\n";
  }
  std::signal(SIGINT, passOnStop);
  std::signal(SIGTERM, passOnStop);
  const auto start = std::chrono::steady_clock::now();
  SpawnOptions options;
  options.log_path = log_path;
  options.die_with_parent = true;
  const pid_t child = spawnProcess(step.argv, options);
  g_child = child;
  double cpu_seconds = 0.0;
  const int exit_code = waitProcess(child, &cpu_seconds);
  g_child = 0;
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (g_interrupted) return 130;

  nlohmann::json status = {{"exit_code", exit_code}, {"seconds", seconds}, {"cpu_seconds", cpu_seconds},
                           {"host", hostName()},     {"error", ""},        {"settings", settingsOf(step)}};
  if (exit_code != 0) {
    status["error"] = failureLine(log_path);
  } else {
    for (const std::string& output : step.outputs)
      if (!exists(output)) {
        status["exit_code"] = 1;
        status["error"] = step.argv[0] + " exited 0 but did not write " + output;
        break;
      }
  }
  writeJsonFile(dir + "/status.json", status);
  return status["exit_code"].get<int>();
}

}  // namespace corimp::experiment
