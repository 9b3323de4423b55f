#include "corimp/ros/repair_monitor.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include <nlohmann/json.hpp>

#include "corimp/data/atomic_file.h"
#include "corimp/data/error.h"
#include "corimp/data/json_file.h"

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
  return {{"imputed", e.imputed},      {"rmse_model", e.rmseModel()},
          {"rmse_zero", e.rmseZero()}, {"rmse_hold", e.rmseHold()},
          {"observed", e.observed},    {"observed_max_abs_error", e.observed_max_abs_error}};
}

}  // namespace

double RepairErrors::rmseModel() const { return rmse(sse_model, imputed); }
double RepairErrors::rmseZero() const { return rmse(sse_zero, imputed); }
double RepairErrors::rmseHold() const { return rmse(sse_hold, imputed); }

RepairMonitor::RepairMonitor(ros::NodeHandle nh, ros::NodeHandle pnh) : nh_(nh), pnh_(pnh) {}

void RepairMonitor::loadParams(ParamReader& params) {
  params.read("joints", joints_);
  params.read("truth_topics", truthTopics_);
  params.read("repaired_topic", repairedTopic_);
  params.read("print_period", printPeriod_);
  params.read("match_window", matchWindow_);
  params.read("output_file", outputFile_);
  params.rejectUnknown();
  if (joints_.empty()) throw Error("param 'joints' is empty; list the joints in the imputer's order");
  if (truthTopics_.empty())
    for (const std::string& joint : joints_) truthTopics_.push_back("truth/" + joint + "/command");
  if (truthTopics_.size() != joints_.size() || !(printPeriod_ > 0.0) || !(matchWindow_ > 0.0)) {
    char text[256];
    std::snprintf(text, sizeof text,
                  "param 'truth_topics' has %zu topics for %zu joints; print_period %g and "
                  "match_window %g must be positive",
                  truthTopics_.size(), joints_.size(), printPeriod_, matchWindow_);
    throw Error(text);
  }
}

bool RepairMonitor::initialize() {
  if (!loadParamsOrFatal(pnh_, [this](ParamReader& params) { loadParams(params); })) return false;
  const std::size_t n = joints_.size();
  truth_.assign(n, {});
  truthNewest_.assign(n, 0);
  lastObserved_.assign(n, 0.0);
  perJoint_.assign(n, RepairErrors{});
  const ros::TransportHints hints = ros::TransportHints().tcpNoDelay();
  for (std::size_t j = 0; j < n; ++j) {
    subscribers_.push_back(nh_.subscribe<std_msgs::Float64>(
        truthTopics_[j], 10,
        [this, j](const ros::MessageEvent<const std_msgs::Float64>& event) { truthCallback(event, j); },
        ros::VoidConstPtr(), hints));
  }
  subscribers_.push_back(nh_.subscribe(repairedTopic_, 10, &RepairMonitor::repairedCallback, this, hints));
  printTimer_ = nh_.createWallTimer(ros::WallDuration(printPeriod_), &RepairMonitor::printTable, this);
  return true;
}

void RepairMonitor::truthCallback(const ros::MessageEvent<const std_msgs::Float64>& event, std::size_t channel) {
  truthNewest_[channel] = (truthNewest_[channel] + 1) % kTruthHistory;
  truth_[channel][truthNewest_[channel]] = {event.getMessage()->data, event.getReceiptTime()};
  scoreComplete(event.getReceiptTime());
}

void RepairMonitor::repairedCallback(const corimp::RepairedEffort::ConstPtr& msg) {
  if (msg->name != joints_) {
    ROS_WARN_ONCE("%s: RepairedEffort joints differ from param 'joints'; ignoring those messages",
                  pnh_.getNamespace().c_str());
    return;
  }
  const ros::Duration window(matchWindow_);
  if (!pending_.empty() && msg->header.stamp - pending_.back()->header.stamp < window) {
    pending_.back() = msg;
    ++lateTicks_;
    return;
  }
  pending_.push_back(msg);
}

void RepairMonitor::scoreComplete(ros::Time now) {
  const ros::Duration window(matchWindow_);
  while (!pending_.empty() && now > pending_.front()->header.stamp + window) {
    score(*pending_.front());
    pending_.pop_front();
  }
}

void RepairMonitor::score(const corimp::RepairedEffort& msg) {
  const ros::Time deadline = msg.header.stamp + ros::Duration(matchWindow_);
  const ros::Time earliest = msg.header.stamp - ros::Duration(2.0 * matchWindow_);
  std::vector<double> truth(joints_.size());
  for (std::size_t j = 0; j < joints_.size(); ++j) {
    // the newest truth received by the deadline
    const TruthSample* sample = &truth_[j][truthNewest_[j]];
    for (std::size_t age = 1; age < kTruthHistory && sample->received > deadline; ++age)
      sample = &truth_[j][(truthNewest_[j] + kTruthHistory - age) % kTruthHistory];
    if (sample->received > deadline || sample->received < earliest) {
      ++unmatched_;
      return;
    }
    truth[j] = sample->value;
  }
  for (std::size_t j = 0; j < joints_.size(); ++j) {
    const bool observed = msg.observed[j];
    add(perJoint_[j], observed, msg.effort[j], truth[j], lastObserved_[j]);
    add(total_, observed, msg.effort[j], truth[j], lastObserved_[j]);
    if (observed) lastObserved_[j] = msg.effort[j];
  }
  ++ticks_;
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
  std::printf("repair_monitor: %llu ticks scored, %llu late ticks ignored, %llu unmatched\n%s",
              static_cast<unsigned long long>(ticks_), static_cast<unsigned long long>(lateTicks_),
              static_cast<unsigned long long>(unmatched_), table().c_str());
  std::fflush(stdout);
}

void RepairMonitor::writeOutput() const {
  if (outputFile_.empty()) return;
  const bool json = outputFile_.size() >= 5 && outputFile_.compare(outputFile_.size() - 5, 5, ".json") == 0;
  try {
    if (json) {
      nlohmann::json doc = {{"ticks", ticks_},
                            {"late_ticks", lateTicks_},
                            {"unmatched", unmatched_},
                            {"all", toJson(total_)},
                            {"joints", nlohmann::json::object()}};
      for (std::size_t j = 0; j < joints_.size(); ++j) doc["joints"][joints_[j]] = toJson(perJoint_[j]);
      writeJsonFile(outputFile_, doc);
      return;
    }
    std::ostringstream out;
    out << "joint,imputed,rmse_model,rmse_zero,rmse_hold,observed,observed_max_abs_error\n";
    const auto row = [&](const std::string& name, const RepairErrors& e) {
      out << name << "," << e.imputed << "," << e.rmseModel() << "," << e.rmseZero() << "," << e.rmseHold() << ","
          << e.observed << "," << e.observed_max_abs_error << "\n";
    };
    for (std::size_t j = 0; j < joints_.size(); ++j) row(joints_[j], perJoint_[j]);
    row("all", total_);
    writeFileAtomically(outputFile_, out.str());
  } catch (const std::exception& e) {
    ROS_ERROR("%s: %s", pnh_.getNamespace().c_str(), e.what());
  }
}

}  // namespace corimp
