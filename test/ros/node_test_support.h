#pragma once
// What the node tests that run a node in the test process share: a scratch folder of the test's own, spinning until
// a condition holds, stepping the simulated clock, and the three-joint Mean model file (means 0.5, 0.5, -0.25).

#include <ros/ros.h>
#include <unistd.h>

#include <filesystem>
#include <functional>
#include <string>

#include "../live_repair_fixtures.h"
#include "corimp/impute/imputer_factory.h"

namespace corimp::test {

/// `name` in a folder of this test process (`test` names it), made on first use.
inline std::string scratchFile(const std::string& test, const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("corimp_" + test + "_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  return (dir / name).string();
}

/// Spins until `done` holds (true) or `seconds` of wall time have passed (false).
inline bool spinUntil(const std::function<bool()>& done, double seconds = 3.0) {
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(seconds);
  while (ros::WallTime::now() < end) {
    ros::spinOnce();
    if (done()) return true;
    ros::WallDuration(0.0005).sleep();
  }
  return false;
}

/// Moves the simulated clock (use_sim_time, set by the test) on by `seconds`.
inline void advanceClock(double seconds) { ros::Time::setNow(ros::Time::now() + ros::Duration(seconds)); }

/// threeChannelMean saved for joints j0..j2, in `test`'s scratch folder.
inline std::string meanModelFile(const std::string& test) {
  const std::string path = scratchFile(test, "mean.h5");
  saveImputer(*threeChannelMean(), path, {{"joint_names", "j0,j1,j2"}});
  return path;
}

}  // namespace corimp::test
