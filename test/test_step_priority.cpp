// A step spawned with SpawnOptions::nice runs at that nice in a session of its own whose autogroup is lowered
// too (the kernel's autogroup scheduling makes a nice count only within its session); without it, a step stays
// in the runner's session at the runner's nice. The child reports itself from /proc, as the kernel sees it.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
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
  std::string autogroup;  ///< "/autogroup-N nice K", or empty without autogroup scheduling
};

/// Starts /bin/sh with `nice` and reads back the session, nice and autogroup it ran with.
ChildView spawnAndLook(int nice) {
  const std::string log = (std::filesystem::temp_directory_path() /
                           ("corimp_step_priority_" + std::to_string(getpid()) + "_" + std::to_string(nice)))
                              .string();
  std::filesystem::remove(log);
  SpawnOptions options;
  options.log_path = log;
  options.nice = nice;
  // cat's /proc/self is cat's, which inherits the shell's session, nice and autogroup
  const pid_t child =
      spawnProcess({"/bin/sh", "-c", "cat /proc/self/stat; cat /proc/self/autogroup 2>/dev/null"}, options);
  EXPECT_EQ(waitProcess(child), 0);
  std::ifstream in(log);
  std::string stat, autogroup;
  std::getline(in, stat);
  std::getline(in, autogroup);
  std::filesystem::remove(log);
  // fields after the ")" that closes the command name: state(3) ppid pgrp session(6) ... nice(19)
  std::istringstream fields(stat.substr(stat.rfind(')') + 2));
  std::vector<std::string> field((std::istream_iterator<std::string>(fields)), std::istream_iterator<std::string>());
  EXPECT_GE(field.size(), 17u) << stat;
  if (field.size() < 17) return {};
  return {std::stol(field[3]), std::stoi(field[16]), autogroup};
}

int ownNice() {
  errno = 0;
  return getpriority(PRIO_PROCESS, 0);
}

TEST(StepPriority, ANiceStepRunsInASessionOfItsOwnWithItsAutogroupLowered) {
  const ChildView view = spawnAndLook(12);
  EXPECT_NE(view.session, static_cast<long>(getsid(0)));
  // a user may not raise priority: from a runner already above 12 the step keeps the runner's nice
  EXPECT_EQ(view.nice, geteuid() == 0 ? 12 : std::max(12, ownNice()));
  if (std::filesystem::exists("/proc/self/autogroup")) {
    EXPECT_NE(view.autogroup.find(" nice 12"), std::string::npos) << view.autogroup;
  }
}

TEST(StepPriority, WithoutNiceAStepStaysInTheRunnersSessionAtItsNice) {
  const ChildView view = spawnAndLook(0);
  EXPECT_EQ(view.session, static_cast<long>(getsid(0)));
  EXPECT_EQ(view.nice, ownNice());
}

}  // namespace
}  // namespace corimp::experiment
