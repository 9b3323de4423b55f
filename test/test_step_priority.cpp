// A step spawned with SpawnOptions::background runs at nice 19 in a session of its own whose autogroup is at nice
// 19 too, in the runner's scheduling policy (not SCHED_IDLE, which made nodes' wake-ups later in
// bench/background_load.py); without it, a step keeps the runner's session and nice. The child reports itself
// from /proc, as the kernel sees it.
#include <gtest/gtest.h>
#include <sched.h>
#include <sys/resource.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include "corimp/experiment/process.h"

namespace corimp::experiment {
namespace {

struct ChildView {
  long session = 0;
  int nice = 0;
  int policy = -1;
  std::string autogroup;  ///< "/autogroup-N nice K", or empty without autogroup scheduling
};

/// Starts /bin/sh and reads back the session, nice, policy and autogroup it ran with.
ChildView spawnAndLook(bool background) {
  const std::string log = (std::filesystem::temp_directory_path() /
                           ("corimp_step_priority_" + std::to_string(getpid()) + (background ? "_bg" : "_fg")))
                              .string();
  std::filesystem::remove(log);
  SpawnOptions options;
  options.log_path = log;
  options.background = background;
  // cat's /proc/self is cat's, which inherits the shell's session, nice, policy and autogroup
  const pid_t child =
      spawnProcess({"/bin/sh", "-c", "cat /proc/self/stat; cat /proc/self/autogroup 2>/dev/null"}, options);
  EXPECT_EQ(waitProcess(child), 0);
  std::ifstream in(log);
  std::string stat, autogroup;
  std::getline(in, stat);
  std::getline(in, autogroup);
  std::filesystem::remove(log);
  // fields after the ")" that closes the command name: state(3) ppid pgrp session(6) ... nice(19) ... policy(41)
  std::istringstream fields(stat.substr(stat.rfind(')') + 2));
  std::vector<std::string> field((std::istream_iterator<std::string>(fields)), std::istream_iterator<std::string>());
  EXPECT_GE(field.size(), 39u) << stat;
  if (field.size() < 39) return {};
  return {std::stol(field[3]), std::stoi(field[16]), std::stoi(field[38]), autogroup};
}

TEST(StepPriority, ABackgroundStepRunsAtNice19InASessionOfItsOwnWithItsAutogroupLowered) {
  const ChildView view = spawnAndLook(true);
  EXPECT_NE(view.session, static_cast<long>(getsid(0)));
  EXPECT_EQ(view.nice, 19);
  EXPECT_EQ(view.policy, sched_getscheduler(0));
  if (std::filesystem::exists("/proc/self/autogroup")) {
    EXPECT_NE(view.autogroup.find(" nice 19"), std::string::npos) << view.autogroup;
  }
}

TEST(StepPriority, OtherwiseAStepKeepsTheRunnersSessionPolicyAndNice) {
  const ChildView view = spawnAndLook(false);
  EXPECT_EQ(view.session, static_cast<long>(getsid(0)));
  EXPECT_EQ(view.policy, sched_getscheduler(0));
  EXPECT_EQ(view.nice, getpriority(PRIO_PROCESS, 0));
}

}  // namespace
}  // namespace corimp::experiment
