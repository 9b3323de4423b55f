#include "corimp/ros/repair_monitor.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>

#include <nlohmann/json.hpp>

namespace corimp {
namespace {

double rmse(double sse, std::uint64_t count) { return count ? std::sqrt(sse / static_cast<double>(count)) : 0.0; }

void add(RepairErrors& errors, bool observed, double repaired, double truth, double held) {
  if (observed) {
    ++errors.observed;
    errors.observed_max_abs_error = std::max(errors.observed_max_abs_error, std::abs(repaired - truth));
    return;
  }
  ++errors.imputed;
  errors.sse_model += (repaired - truth) * (repaired - truth);
  errors.sse_zero += truth * truth;
  errors.sse_hold += (held - truth) * (held - truth);
}

nlohmann::json toJson(const RepairErrors& e) {
  return {{"imputed", e.imputed},           {"rmse_model", e.rmseModel()}, {"rmse_zero", e.rmseZero()},
          {"rmse_hold", e.rmseHold()},      {"observed", e.observed},
          {"observed_max_abs_error", e.observed_max_abs_error}};
}

}  // namespace

double RepairErrors::rmseModel() const { return rmse(sse_model, imputed); }
double RepairErrors::rmseZero() const { return rmse(sse_zero, imputed); }
double RepairErrors::rmseHold() const { return rmse(sse_hold, imputed); }

RepairMonitor::RepairMonitor(ros::NodeHandle nh, ros::NodeHandle pnh) : nh_(nh), pnh_(pnh) {}

bool RepairMonitor::loadParams() {
  pnh_.param("joints", joints_, std::vector<std::string>());
  pnh_.param("truth_topics", truthTopics_, std::vector<std::string>());
  pnh_.param("repaired_topic", repairedTopic_, std::string("repaired_effort"));
  pnh_.param("print_period", printPeriod_, 5.0);
  pnh_.param("output_file", outputFile_, std::string());
  const std::string ns = pnh_.getNamespace();
  if (joints_.empty()) {
    ROS_FATAL("%s: param 'joints' is empty; list the joints in the imputer's order", ns.c_str());
    return false;
  }
  if (truthTopics_.empty())
    for (const std::string& joint : joints_) truthTopics_.push_back("truth/" + joint + "/command");
  if (truthTopics_.size() != joints_.size() || !(printPeriod_ > 0.0)) {
    ROS_FATAL("%s: param 'truth_topics' has %zu topics for %zu joints, print_period %g must be positive", ns.c_str(),
              truthTopics_.size(), joints_.size(), printPeriod_);
    return false;
  }
  return true;
}

bool RepairMonitor::initialize() {
  if (!loadParams()) return false;
  const std::size_t n = joints_.size();
  truth_.assign(n, 0.0);
  truthArrived_.assign(n, 0);
  lastObserved_.assign(n, 0.0);
  perJoint_.assign(n, RepairErrors{});
  const ros::TransportHints hints = ros::TransportHints().tcpNoDelay();
  for (std::size_t j = 0; j < n; ++j) {
    subscribers_.push_back(nh_.subscribe<std_msgs::Float64>(
        truthTopics_[j], 10, [this, j](const std_msgs::Float64::ConstPtr& msg) { truthCallback(msg, j); },
        ros::VoidConstPtr(), hints));
  }
  subscribers_.push_back(nh_.subscribe(repairedTopic_, 10, &RepairMonitor::repairedCallback, this, hints));
  printTimer_ = nh_.createWallTimer(ros::WallDuration(printPeriod_), &RepairMonitor::printTable, this);
  return true;
}

void RepairMonitor::truthCallback(const std_msgs::Float64::ConstPtr& msg, std::size_t channel) {
  truth_[channel] = msg->data;
  truthArrived_[channel] = 1;
  scoreIfReady();
}

void RepairMonitor::repairedCallback(const corimp::RepairedEffort::ConstPtr& msg) {
  if (msg->name != joints_) {
    ROS_WARN_ONCE("%s: RepairedEffort joints differ from param 'joints'; ignoring those messages",
                  pnh_.getNamespace().c_str());
    return;
  }
  // No truth of a new step yet: a second tick for the step just scored (a channel came after max_wait).
  if (ticks_ > 0 && std::none_of(truthArrived_.begin(), truthArrived_.end(), [](std::uint8_t a) { return a != 0; })) {
    ++lateTicks_;
    return;
  }
  pending_ = msg;
  scoreIfReady();
}

void RepairMonitor::scoreIfReady() {
  if (!pending_) return;
  for (std::uint8_t arrived : truthArrived_)
    if (!arrived) return;
  for (std::size_t j = 0; j < joints_.size(); ++j) {
    const bool observed = pending_->observed[j];
    add(perJoint_[j], observed, pending_->effort[j], truth_[j], lastObserved_[j]);
    add(total_, observed, pending_->effort[j], truth_[j], lastObserved_[j]);
    if (observed) lastObserved_[j] = pending_->effort[j];
    truthArrived_[j] = 0;
  }
  ++ticks_;
  pending_.reset();
}

std::string RepairMonitor::table() const {
  std::string text;
  char line[256];
  std::snprintf(line, sizeof line, "%-12s %9s %11s %11s %11s %10s\n", "joint", "imputed", "rmse_model", "rmse_zero",
                "rmse_hold", "obs_maxerr");
  text += line;
  const auto row = [&](const std::string& name, const RepairErrors& e) {
    std::snprintf(line, sizeof line, "%-12s %9llu %11.5f %11.5f %11.5f %10.3g\n", name.c_str(),
                  static_cast<unsigned long long>(e.imputed), e.rmseModel(), e.rmseZero(), e.rmseHold(),
                  e.observed_max_abs_error);
    text += line;
  };
  for (std::size_t j = 0; j < joints_.size(); ++j) row(joints_[j], perJoint_[j]);
  row("all", total_);
  return text;
}

void RepairMonitor::printTable(const ros::WallTimerEvent&) { print(); }

void RepairMonitor::print() const {
  std::printf("repair_monitor: %llu ticks scored, %llu late ticks ignored\n%s", static_cast<unsigned long long>(ticks_),
              static_cast<unsigned long long>(lateTicks_), table().c_str());
  std::fflush(stdout);
}

void RepairMonitor::writeOutput() const {
  if (outputFile_.empty()) return;
  std::ofstream out(outputFile_);
  const bool json = outputFile_.size() >= 5 && outputFile_.compare(outputFile_.size() - 5, 5, ".json") == 0;
  if (json) {
    nlohmann::json doc = {{"ticks", ticks_}, {"late_ticks", lateTicks_}, {"all", toJson(total_)}, {"joints", nlohmann::json::object()}};
    for (std::size_t j = 0; j < joints_.size(); ++j) doc["joints"][joints_[j]] = toJson(perJoint_[j]);
    out << doc.dump(2) << "\n";
  } else {
    out << "joint,imputed,rmse_model,rmse_zero,rmse_hold,observed,observed_max_abs_error\n";
    const auto row = [&](const std::string& name, const RepairErrors& e) {
      out << name << "," << e.imputed << "," << e.rmseModel() << "," << e.rmseZero() << "," << e.rmseHold() << ","
          << e.observed << "," << e.observed_max_abs_error << "\n";
    };
    for (std::size_t j = 0; j < joints_.size(); ++j) row(joints_[j], perJoint_[j]);
    row("all", total_);
  }
  if (!out) ROS_ERROR("%s: could not write %s", pnh_.getNamespace().c_str(), outputFile_.c_str());
}

}  // namespace corimp
