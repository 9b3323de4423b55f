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

void addEntry(RepairErrors& errors, bool observed, double repaired, double truth, const double* held) {
  errors.truth_sum += truth;
  errors.truth_sum_squares += truth * truth;
  if (!std::isfinite(repaired)) ++errors.nonfinite;
  // Before a channel's first observed value hold-last has nothing to hold: such an entry is counted, not scored
  // (a replay starting with a dropped step would give hold-last the whole torque as its error).
  if (!observed && !held) {
    ++errors.before_first_observed;
    return;
  }
  if (observed) {
    ++errors.observed;
    errors.observed_max_abs_error = std::max(errors.observed_max_abs_error, std::abs(repaired - truth));
    return;
  }
  ++errors.imputed;
  errors.sse_model += (repaired - truth) * (repaired - truth);
  errors.sse_zero += truth * truth;
  errors.sse_hold += (*held - truth) * (*held - truth);
}

nlohmann::json toJson(const RepairErrors& e) {
  return {{"imputed", e.imputed},      {"rmse_model", e.rmseModel()},
          {"rmse_zero", e.rmseZero()}, {"rmse_hold", e.rmseHold()},
          {"observed", e.observed},    {"observed_max_abs_error", e.observed_max_abs_error},
          {"nonfinite", e.nonfinite},  {"before_first_observed", e.before_first_observed},
          {"truth_std", e.truthStd()}};
}

}  // namespace

double RepairErrors::rmseModel() const { return rmse(sse_model, imputed); }
double RepairErrors::rmseZero() const { return rmse(sse_zero, imputed); }
double RepairErrors::rmseHold() const { return rmse(sse_hold, imputed); }
double RepairErrors::truthStd() const {
  const std::uint64_t n = imputed + before_first_observed + observed;
  if (n == 0) return 0.0;
  const double mean = truth_sum / static_cast<double>(n);
  return std::sqrt(std::max(0.0, truth_sum_squares / static_cast<double>(n) - mean * mean));
}

RepairMonitor::RepairMonitor(ros::NodeHandle nh, ros::NodeHandle pnh) : nh_(nh), pnh_(pnh) {}

void RepairMonitor::loadParams(ParamReader& params) {
  params.read("joints", joints_);
  params.read("joints_by_index", jointsByIndex_);
  truthByStamp_ = params.choice<bool>("truth_type", "float64", {{"float64", false}, {"joint_state", true}});
  params.read("truth_topics", truthTopics_);
  params.read("truth_state_topic", truthStateTopic_);
  params.read("repaired_topic", repairedTopic_);
  params.read("print_period", printPeriod_);
  params.read("match_window", matchWindow_);
  params.read("output_file", outputFile_);
  params.rejectUnknown();
  if (joints_.empty()) throw Error("param 'joints' is empty; list the joints in the imputer's order");
  if (truthByStamp_ && truthStateTopic_.empty())
    throw Error("param 'truth_state_topic' is empty (truth_type joint_state needs the dropper's truth JointState)");
  truthIndex_ = JointIndex(joints_, jointsByIndex_);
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
  everObserved_.assign(n, 0);
  perJoint_.assign(n, RepairErrors{});
  const ros::TransportHints hints = ros::TransportHints().tcpNoDelay();
  if (truthByStamp_) {
    // a queue as long as the history: a replay's burst of steps must not lose a truth its repair will ask for
    subscribers_.push_back(
        nh_.subscribe(truthStateTopic_, kStampHistory, &RepairMonitor::truthStateCallback, this, hints));
  } else {
    for (std::size_t j = 0; j < n; ++j) {
      subscribers_.push_back(nh_.subscribe<std_msgs::Float64>(
          truthTopics_[j], 10,
          [this, j](const ros::MessageEvent<const std_msgs::Float64>& event) { truthCallback(event, j); },
          ros::VoidConstPtr(), hints));
    }
  }
  subscribers_.push_back(
      nh_.subscribe(repairedTopic_, truthByStamp_ ? kStampHistory : 10, &RepairMonitor::repairedCallback, this, hints));
  printTimer_ = nh_.createWallTimer(ros::WallDuration(printPeriod_), &RepairMonitor::printTable, this);
  return true;
}

void RepairMonitor::truthCallback(const ros::MessageEvent<const std_msgs::Float64>& event, std::size_t channel) {
  truthNewest_[channel] = (truthNewest_[channel] + 1) % kTruthHistory;
  truth_[channel][truthNewest_[channel]] = {event.getMessage()->data, event.getReceiptTime()};
  scoreComplete(event.getReceiptTime());
}

void RepairMonitor::truthStateCallback(const sensor_msgs::JointState::ConstPtr& msg) {
  if (stampedTruth_.size() == kStampHistory) {
    unansweredDropped_ += stampedTruth_.front().answered == 0 ? 1 : 0;
    stampedTruth_.pop_front();
  }
  StampedTruth truth{msg->header.stamp, std::vector<double>(joints_.size(), std::nan("")), 0};
  const std::vector<int>& index = truthIndex_.of(msg->name);
  for (std::size_t j = 0; j < joints_.size(); ++j)
    if (index[j] >= 0 && static_cast<std::size_t>(index[j]) < msg->effort.size())
      truth.effort[j] = msg->effort[index[j]];
  stampedTruth_.push_back(std::move(truth));
  // the repairs that came before their truth
  for (std::size_t k = awaitingTruth_.size(); k-- > 0;) {
    if (!scoreByStamp(*awaitingTruth_[k])) continue;
    awaitingTruth_.erase(awaitingTruth_.begin() + static_cast<std::ptrdiff_t>(k));
  }
}

bool RepairMonitor::scoreByStamp(const corimp::RepairedEffort& msg) {
  for (auto truth = stampedTruth_.rbegin(); truth != stampedTruth_.rend(); ++truth) {
    if (truth->stamp != msg.header.stamp) continue;
    if (truth->answered++ > 0) {
      ++duplicateStamps_;
      return true;
    }
    add(msg, truth->effort);
    return true;
  }
  return false;
}

std::uint64_t RepairMonitor::unanswered() const {
  std::uint64_t count = unansweredDropped_;
  for (const StampedTruth& truth : stampedTruth_) count += truth.answered == 0 ? 1 : 0;
  return count;
}

void RepairMonitor::repairedCallback(const corimp::RepairedEffort::ConstPtr& msg) {
  if (msg->name != joints_) {
    ROS_WARN_ONCE("%s: RepairedEffort joints differ from param 'joints'; ignoring those messages",
                  pnh_.getNamespace().c_str());
    return;
  }
  if (truthByStamp_) {
    if (scoreByStamp(*msg)) return;
    awaitingTruth_.push_back(msg);
    if (awaitingTruth_.size() > kStampHistory) {
      ++unmatched_;
      awaitingTruth_.pop_front();
    }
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
  add(msg, truth);
}

void RepairMonitor::add(const corimp::RepairedEffort& msg, const std::vector<double>& truth) {
  for (std::size_t j = 0; j < joints_.size(); ++j) {
    const bool observed = msg.observed[j];
    const double* held = everObserved_[j] ? &lastObserved_[j] : nullptr;
    addEntry(perJoint_[j], observed, msg.effort[j], truth[j], held);
    addEntry(total_, observed, msg.effort[j], truth[j], held);
    if (observed) lastObserved_[j] = msg.effort[j];
    everObserved_[j] = everObserved_[j] || observed;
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
  if (truthByStamp_) {
    std::printf(
        "repair_monitor: %llu ticks scored by stamp, %llu duplicate stamps, %llu unmatched, %llu unanswered\n%s",
        static_cast<unsigned long long>(ticks_), static_cast<unsigned long long>(duplicateStamps_),
        static_cast<unsigned long long>(unmatched_ + awaitingTruth_.size()),
        static_cast<unsigned long long>(unanswered()), table().c_str());
  } else {
    std::printf("repair_monitor: %llu ticks scored, %llu late ticks ignored, %llu unmatched\n%s",
                static_cast<unsigned long long>(ticks_), static_cast<unsigned long long>(lateTicks_),
                static_cast<unsigned long long>(unmatched_), table().c_str());
  }
  std::fflush(stdout);
}

void RepairMonitor::writeOutput() const {
  if (outputFile_.empty()) return;
  const bool json = outputFile_.size() >= 5 && outputFile_.compare(outputFile_.size() - 5, 5, ".json") == 0;
  try {
    if (json) {
      nlohmann::json doc = {{"ticks", ticks_},
                            {"late_ticks", lateTicks_},
                            {"unmatched", unmatched_ + awaitingTruth_.size()},
                            {"matched_by", truthByStamp_ ? "stamp" : "receipt time"},
                            {"duplicate_stamps", duplicateStamps_},
                            {"unanswered", unanswered()},
                            {"all", toJson(total_)},
                            {"joints", nlohmann::json::object()}};
      for (std::size_t j = 0; j < joints_.size(); ++j) doc["joints"][joints_[j]] = toJson(perJoint_[j]);
      writeJsonFile(outputFile_, doc);
      return;
    }
    std::ostringstream out;
    out << "joint,imputed,rmse_model,rmse_zero,rmse_hold,observed,observed_max_abs_error,nonfinite,truth_std\n";
    const auto row = [&](const std::string& name, const RepairErrors& e) {
      out << name << "," << e.imputed << "," << e.rmseModel() << "," << e.rmseZero() << "," << e.rmseHold() << ","
          << e.observed << "," << e.observed_max_abs_error << "," << e.nonfinite << "," << e.truthStd() << "\n";
    };
    for (std::size_t j = 0; j < joints_.size(); ++j) row(joints_[j], perJoint_[j]);
    row("all", total_);
    writeFileAtomically(outputFile_, out.str());
  } catch (const std::exception& e) {
    ROS_ERROR("%s: %s", pnh_.getNamespace().c_str(), e.what());
  }
}

}  // namespace corimp
