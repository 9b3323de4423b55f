// SlurmBackend on a real single-node Slurm (test/slurm_cluster.py, started once for the suite): steps
// go in dependency order as sbatch arrays, a failed step is resubmitted `retries` times, a task that
// leaves no status file fails, max_parallel caps the tasks queued at once, a stop cancels what has not
// started and SIGINTs what runs, and a request the cluster can never run or a refused sbatch is an Error.
// The step processes are a stand-in runner (a bash script writing status.json as runStep does), so no
// tool runs. A cluster that cannot start fails every test.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "corimp/data/error.h"
#include "corimp/experiment/process.h"
#include "corimp/experiment/slurm_backend.h"
#include "corimp/experiment/step_runner.h"

namespace corimp::experiment {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

// `runner --out DIR --run-step ID`: appends a line to steps/ID/attempts, then writes status.json (exit 1
// for "bad"; none at all for "vanish"). With FAKE_SLOW set it waits for SIGINT instead, and then leaves
// no status, as an interrupted step does.
constexpr const char* kFakeRunner = R"SH(#!/bin/bash
out="$2"; id="$4"; dir="$out/steps/$id"; mkdir -p "$dir"
# FAKE_DEAF: the first SIGINT is lost, as one sent while the batch step was still starting
[ -n "$FAKE_SLOW" ] && trap 'if [ -n "$FAKE_DEAF" ] && [ -z "$lost" ]; then lost=1; echo lost >> "$dir/attempts";
  else echo SIGINT >> "$dir/attempts"; exit 130; fi' INT
echo "start $id $SLURM_ARRAY_JOB_ID $SLURM_ARRAY_TASK_ID OMP=$OMP_NUM_THREADS cwd=$PWD" >> "$dir/attempts"
if [ -n "$FAKE_SLOW" ]; then
  sleep 60 & wait $!
  [ -n "$FAKE_DEAF" ] && { sleep 60 & wait $!; }
fi
[ "$id" = vanish ] && { echo "vanish: gone without a word" >&2; exit 7; }
code=0; err=""
[ "$id" = bad ] && { code=1; err="error: bad step"; }
printf '{"exit_code": %d, "seconds": 0.1, "error": "%s", "host": "%s"}\n' $code "$err" "$(hostname)" > "$dir/status.json.tmp"
mv "$dir/status.json.tmp" "$dir/status.json"
exit $code
)SH";

std::string g_work;           // the suite's folder
std::string g_cluster_error;  // why the cluster did not start, empty if it did

std::string slurpFile(const std::string& path) {
  std::ifstream file(path);
  std::stringstream text;
  text << file.rdbuf();
  return text.str();
}

std::string fixtureScript() { return std::string(CORIMP_TEST_DIR) + "/slurm_cluster.py"; }

class SlurmBackendTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    g_work = fs::absolute("test_slurm_backend_work").string();
    const std::string cluster = g_work + "/cluster";
    runCommand({"/usr/bin/python3", fixtureScript(), "stop", cluster});  // one left by an aborted run
    fs::remove_all(g_work);
    fs::create_directories(g_work);
    const CommandOutput started = runCommand({"/usr/bin/python3", fixtureScript(), "start", cluster});
    if (started.exit_code != 0) {
      g_cluster_error = "slurm_cluster.py start failed:\n" + started.output;
      return;
    }
    setenv("SLURM_CONF", (cluster + "/slurm.conf").c_str(), 1);
    std::ofstream runner(g_work + "/fake_runner.sh");
    runner << kFakeRunner;
    runner.close();
    fs::permissions(g_work + "/fake_runner.sh", fs::perms::owner_all | fs::perms::group_read | fs::perms::group_exec);
  }

  static void TearDownTestSuite() {
    const CommandOutput stopped = runCommand({"/usr/bin/python3", fixtureScript(), "stop", g_work + "/cluster"});
    EXPECT_EQ(stopped.exit_code, 0) << stopped.output;
  }

  void SetUp() override { ASSERT_TRUE(g_cluster_error.empty()) << g_cluster_error; }

  /// a0..a3 <- b0 (a0, a1), b1 (a2) <- c0 (b0, b1); bad <- after-bad; plus `extra` without deps.
  Plan makeTestPlan(const std::string& name, const std::vector<std::string>& extra = {}) {
    Plan plan;
    plan.name = name;
    plan.out_dir = g_work + "/" + name;
    fs::create_directories(plan.out_dir);
    auto add = [&](const std::string& id, std::vector<std::string> deps, int priority = 0) {
      Step step;
      step.id = id;
      step.kind = "test";
      step.deps = std::move(deps);
      step.priority = priority;
      plan.steps.push_back(step);
    };
    for (const char* id : {"a0", "a1", "a2", "a3"}) add(id, {});
    add("b0", {"a0", "a1"}, 1);
    add("b1", {"a2"});
    add("c0", {"b0", "b1"});
    add("bad", {});
    add("after-bad", {"bad"});
    for (const std::string& id : extra) add(id, {});
    return plan;
  }

  static std::vector<std::string> allIds(const Plan& plan) {
    std::vector<std::string> ids;
    for (const Step& step : plan.steps) ids.push_back(step.id);
    return ids;
  }

  static SlurmSettings quickSettings() {
    SlurmSettings settings;
    settings.mem = "64M";
    settings.time = "00:05:00";
    settings.poll_seconds = 0.5;
    settings.retries = 1;
    return settings;
  }

  static const Step& stepOf(const Plan& plan, const std::string& id) {
    for (const Step& step : plan.steps)
      if (step.id == id) return step;
    throw Error("no step " + id);
  }

  static int attempts(const Plan& plan, const std::string& id) {
    std::ifstream file(plan.out_dir + "/steps/" + id + "/attempts");
    int count = 0;
    for (std::string line; std::getline(file, line);) count += line.rfind("start ", 0) == 0;
    return count;
  }

  static std::string queueOf(const std::string& name) {
    return runCommand({"squeue", "-h", "-n", "corimp-" + name, "-o", "%i %t"}).output;
  }
};

/// Records what the backend reports; asks to stop once `stop_after_started` steps have started (and, with
/// `out_dir` set, their runners have said so in steps/<id>/attempts, so they are past their trap: squeue calls
/// a task running before its batch script has begun, and a SIGINT then is lost, which the backend's SIGINTs at
/// each poll make up for but the test would not see).
class RecordingMonitor : public RunMonitor {
 public:
  void stepStarted(const Step& step) override {
    started.push_back(step.id);
    running.insert(step.id);
    most_running = std::max(most_running, static_cast<int>(running.size()));
  }
  void stepFinished(const Step& step, const StepStatus& status) override {
    running.erase(step.id);
    finished[step.id] = status;
    order.push_back(step.id);
  }
  void tick() override {}
  bool stopRequested() const override {
    if (stop_after_started <= 0 || static_cast<int>(started.size()) < stop_after_started) return false;
    return std::all_of(started.begin(), started.end(), [this](const std::string& id) {
      return out_dir.empty() || slurpFile(out_dir + "/steps/" + id + "/attempts").find("start") != std::string::npos;
    });
  }

  std::vector<std::string> started, order;
  std::set<std::string> running;
  std::map<std::string, StepStatus> finished;
  int most_running = 0;
  int stop_after_started = 0;
  std::string out_dir;
};

TEST_F(SlurmBackendTest, RunsStepsInDependencyOrderAndRetriesAFailedOne) {
  const Plan plan = makeTestPlan("order");
  RecordingMonitor monitor;
  SlurmBackend(g_work + "/fake_runner.sh", quickSettings(), 3).run(plan, allIds(plan), monitor);

  for (const char* id : {"a0", "a1", "a2", "a3", "b0", "b1", "c0"}) {
    EXPECT_EQ(readStepStatus(plan, stepOf(plan, id)).state, StepState::Done) << id;
    ASSERT_TRUE(monitor.finished.count(id)) << id;
    EXPECT_EQ(monitor.finished[id].state, StepState::Done) << id;
    EXPECT_EQ(attempts(plan, id), 1) << id;
  }
  auto position = [&](const std::string& id) {
    return std::find(monitor.order.begin(), monitor.order.end(), id) - monitor.order.begin();
  };
  EXPECT_GT(position("b0"), std::max(position("a0"), position("a1")));
  EXPECT_GT(position("b1"), position("a2"));
  EXPECT_GT(position("c0"), std::max(position("b0"), position("b1")));
  // retries = 1: "bad" ran twice and failed with its own error; what needs it never started.
  EXPECT_EQ(attempts(plan, "bad"), 2);
  ASSERT_TRUE(monitor.finished.count("bad"));
  EXPECT_EQ(monitor.finished["bad"].state, StepState::Failed);
  EXPECT_EQ(monitor.finished["bad"].error, "error: bad step");
  EXPECT_FALSE(fs::exists(plan.out_dir + "/steps/after-bad"));
  EXPECT_FALSE(monitor.finished.count("after-bad"));
  // Each task ran its own step in the run folder, with the thread count of the settings.
  const std::string line = slurpFile(plan.out_dir + "/steps/c0/attempts");
  EXPECT_NE(line.find("OMP=3 cwd=" + plan.out_dir), std::string::npos) << line;
  EXPECT_TRUE(fs::exists(plan.out_dir + "/slurm/array-0.sh"));
  EXPECT_EQ(slurpFile(plan.out_dir + "/slurm/array-0.steps").substr(0, 3), "a0\n");
  EXPECT_EQ(queueOf("order"), "");
}

TEST_F(SlurmBackendTest, ATaskWithoutAStatusFileFailedAndSaysHowItEnded) {
  Plan plan = makeTestPlan("vanish", {"vanish"});
  SlurmSettings settings = quickSettings();
  settings.retries = 0;
  RecordingMonitor monitor;
  SlurmBackend(g_work + "/fake_runner.sh", settings, 1).run(plan, {"vanish"}, monitor);
  ASSERT_TRUE(monitor.finished.count("vanish"));
  const StepStatus& status = monitor.finished["vanish"];
  EXPECT_EQ(status.state, StepState::Failed);
  EXPECT_NE(status.error.find("ended without a status file"), std::string::npos) << status.error;
  EXPECT_NE(status.error.find("NonZeroExitCode"), std::string::npos) << status.error;  // squeue -t all
  EXPECT_NE(status.error.find("vanish: gone without a word"), std::string::npos) << status.error;
  EXPECT_EQ(attempts(plan, "vanish"), 1);
  EXPECT_EQ(monitor.finished.size(), 1u) << "only the step asked for runs";
}

TEST_F(SlurmBackendTest, MaxParallelCapsTheTasksQueuedAtOnce) {
  const Plan plan = makeTestPlan("parallel");
  SlurmSettings settings = quickSettings();
  settings.max_parallel = 1;
  settings.retries = 0;
  RecordingMonitor monitor;
  SlurmBackend(g_work + "/fake_runner.sh", settings, 1).run(plan, allIds(plan), monitor);
  EXPECT_EQ(monitor.most_running, 1);
  EXPECT_EQ(monitor.finished.size(), 8u);  // all but after-bad
  int arrays = 0;
  for (const auto& entry : fs::directory_iterator(plan.out_dir + "/slurm")) {
    if (entry.path().extension() != ".steps") continue;
    ++arrays;
    const std::string list = slurpFile(entry.path().string());
    EXPECT_EQ(std::count(list.begin(), list.end(), '\n'), 1) << entry.path() << ": " << list;
  }
  EXPECT_EQ(arrays, 8) << "one single-task array per step";
}

TEST_F(SlurmBackendTest, AStopCancelsWhatWaitsAndInterruptsWhatRuns) {
  const Plan plan = makeTestPlan("stop");
  RecordingMonitor monitor;
  monitor.stop_after_started = 2;  // the node's 2 CPUs: a0 and a1 run, a2, a3 and bad wait
  monitor.out_dir = plan.out_dir;
  setenv("FAKE_SLOW", "1", 1);
  const auto start = Clock::now();
  SlurmBackend(g_work + "/fake_runner.sh", quickSettings(), 1).run(plan, allIds(plan), monitor);
  unsetenv("FAKE_SLOW");
  EXPECT_LT(std::chrono::duration<double>(Clock::now() - start).count(), 30.0);
  ASSERT_EQ(monitor.started.size(), 2u);
  for (const std::string& id : monitor.started) {
    ASSERT_TRUE(monitor.finished.count(id)) << id;
    EXPECT_EQ(monitor.finished[id].state, StepState::Pending) << id << " was interrupted: it stays pending";
    EXPECT_NE(slurpFile(plan.out_dir + "/steps/" + id + "/attempts").find("SIGINT"), std::string::npos) << id;
    EXPECT_FALSE(fs::exists(plan.out_dir + "/steps/" + id + "/status.json")) << id;
  }
  EXPECT_EQ(monitor.finished.size(), 2u) << "steps that never started are not reported";
  for (const char* id : {"a2", "a3", "bad"}) EXPECT_EQ(attempts(plan, id), 0) << id;
  EXPECT_EQ(queueOf("stop"), "");
}

// A task that missed the stop's first SIGINT gets another at the next poll, not a run to its end.
TEST_F(SlurmBackendTest, AStopSignalsUntilTheRunningStepsEnd) {
  const Plan plan = makeTestPlan("deaf");
  RecordingMonitor monitor;
  monitor.stop_after_started = 2;
  monitor.out_dir = plan.out_dir;
  setenv("FAKE_SLOW", "1", 1);
  setenv("FAKE_DEAF", "1", 1);
  const auto start = Clock::now();
  SlurmBackend(g_work + "/fake_runner.sh", quickSettings(), 1).run(plan, allIds(plan), monitor);
  unsetenv("FAKE_DEAF");
  unsetenv("FAKE_SLOW");
  EXPECT_LT(std::chrono::duration<double>(Clock::now() - start).count(), 30.0);
  ASSERT_EQ(monitor.started.size(), 2u);
  for (const std::string& id : monitor.started) {
    const std::string attempts = slurpFile(plan.out_dir + "/steps/" + id + "/attempts");
    EXPECT_NE(attempts.find("lost\nSIGINT"), std::string::npos) << id << ": " << attempts;
    EXPECT_EQ(monitor.finished[id].state, StepState::Pending) << id;
    EXPECT_FALSE(fs::exists(plan.out_dir + "/steps/" + id + "/status.json")) << id;
  }
  EXPECT_EQ(queueOf("deaf"), "");
}

TEST_F(SlurmBackendTest, ARequestTheClusterCanNeverRunIsAnError) {
  const Plan plan = makeTestPlan("huge");
  SlurmSettings settings = quickSettings();
  settings.cpus_per_task = 64;  // the node has 2: sbatch accepts it, and it would pend forever
  RecordingMonitor monitor;
  try {
    SlurmBackend(g_work + "/fake_runner.sh", settings, 1).run(plan, allIds(plan), monitor);
    FAIL() << "expected an Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("PartitionConfig"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("cpus_per_task 64"), std::string::npos) << e.what();
  }
  EXPECT_EQ(queueOf("huge"), "") << "its jobs must be cancelled";
}

TEST_F(SlurmBackendTest, ARefusedSbatchIsAnErrorWithItsMessage) {
  const Plan plan = makeTestPlan("refused");
  SlurmSettings settings = quickSettings();
  settings.partition = "no-such-partition";
  RecordingMonitor monitor;
  try {
    SlurmBackend(g_work + "/fake_runner.sh", settings, 1).run(plan, allIds(plan), monitor);
    FAIL() << "expected an Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("invalid partition specified"), std::string::npos) << e.what();
  }
  Plan relative = plan;
  relative.out_dir = "relative/run";
  EXPECT_THROW(SlurmBackend(g_work + "/fake_runner.sh", quickSettings(), 1).run(relative, {"a0"}, monitor), Error);
}

}  // namespace
}  // namespace corimp::experiment
