#include "corimp/ros/bag_converter.h"

#include <corimp/StepOutcome.h>
#include <ros/serialization.h>
#include <sensor_msgs/JointState.h>
#include <std_msgs/Bool.h>
#include <std_msgs/Float64.h>
#include <std_msgs/Float64MultiArray.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <map>
#include <numeric>
#include <set>
#include <unordered_map>

#include "corimp/bag2/cdr_reader.h"
#include "corimp/bag2/ros2_messages.h"
#include "corimp/bag2/rosbag2_folder.h"
#include "corimp/data/error.h"
#include "corimp/data/hdf5_dataset.h"
#include "corimp/data/text.h"
#include "corimp/ros/bag_reader.h"
#include "corimp/sim/locomotion_task.h"
#include "corimp/stream/converter_layout.h"
#include "corimp/stream/group_command.h"
#include "corimp/stream/joint_index.h"
#include "corimp/stream/recordings.h"
#include "corimp/stream/resampler.h"
#include "corimp/stream/transition_assembler.h"

namespace corimp {
namespace {

std::string secondsText(TimeNs ns) {
  char text[32];
  std::snprintf(text, sizeof text, "%.6f", static_cast<double>(ns) * 1e-9);
  return text;
}

/// "0, 1, ..., n - 1": a nameless JointState's fields, read by index (joints_by_index)
std::vector<int> firstIndices(size_t n) {
  std::vector<int> indices(n);
  std::iota(indices.begin(), indices.end(), 0);
  return indices;
}

/// `values` as comma-separated floats ("-87,-12.5"), each the shortest text that reads back the same double
std::string floatsText(const std::vector<double>& values) {
  std::vector<std::string> texts;
  for (double value : values) {
    char text[32];
    texts.emplace_back(text, std::to_chars(text, text + sizeof text, value).ptr);
  }
  return joined(texts);
}

/// rewards.source function: Gym's locomotion reward of the task, recomputed from the resampled stream — the
/// root x joint's velocity over the row, and the control cost of its observed (clipped) actions.
StepReward gymReward(const ConverterConfig& config, const ChannelLayout& layout, double period_seconds) {
  const LocomotionTask task = locomotionTask(config.reward_function);  // throws listing the valid names
  if (static_cast<size_t>(task.nu) != config.action_joints.size())
    throw Error("rewards.function '" + config.reward_function + "' takes " + std::to_string(task.nu) +
                " actions, actions.joints lists " + std::to_string(config.action_joints.size()));
  // Gym v3 pays the alive bonus on every step of tasks that end on falling; none of ours pays it otherwise.
  if (task.healthy_reward != 0.0 && !task.terminate_when_unhealthy)
    throw Error("rewards.function '" + config.reward_function +
                "': an alive bonus without termination needs "
                "the task's health rule, which the converter does not evaluate");
  const auto root = std::find(config.joints.begin(), config.joints.end(), config.root_x_joint);
  const int root_channel = layout.position[root - config.joints.begin()];
  return [task, root_channel, period_seconds](const GridSample& before, const GridSample& after, const float* actions,
                                              const std::uint8_t* mask) {
    const double x_velocity = (after.values[root_channel] - before.values[root_channel]) / period_seconds;
    // healthy: the check above leaves only tasks whose bonus does not depend on it
    return stepReward(task, x_velocity, /*healthy=*/true, actions, mask);
  };
}

/// \brief Walks the length fields of a serialised message: roscpp's deserializer sizes every array and
/// string from its length before it checks that the bytes are there, so one corrupted length in a bag
/// would allocate gigabytes. Each length must fit in what is left of the message.
class LengthWalk {
 public:
  explicit LengthWalk(const BagMessage& message) : at_(message.data), left_(message.size) {}
  void skip(std::uint64_t bytes) {
    if (bytes > left_) throw ros::serialization::StreamOverrunException("a length exceeds the message");
    at_ += bytes;
    left_ -= bytes;
  }
  std::uint32_t length() {
    std::uint32_t n = 0;
    if (left_ >= 4) std::memcpy(&n, at_, 4);
    skip(4);
    return n;
  }
  void string() { skip(length()); }
  void header() {  // seq, stamp, frame_id
    skip(12);
    string();
  }
  void strings() {  // each takes at least its 4-byte length, so a huge count runs out of bytes soon
    for (std::uint32_t n = length(); n > 0; --n) string();
  }
  void doubles() { skip(8ull * length()); }

 private:
  const std::uint8_t* at_;
  std::uint64_t left_;
};

void checkLengths(const BagMessage& message, const sensor_msgs::JointState&) {
  LengthWalk walk(message);
  walk.header();
  walk.strings();  // name
  walk.doubles();  // position
  walk.doubles();  // velocity
  walk.doubles();  // effort
}
void checkLengths(const BagMessage& message, const std_msgs::Float64MultiArray&) {
  LengthWalk walk(message);
  for (std::uint32_t n = walk.length(); n > 0; --n) {  // layout.dim: label, size, stride
    walk.string();
    walk.skip(8);
  }
  walk.skip(4);    // data_offset
  walk.doubles();  // data
}
void checkLengths(const BagMessage& message, const corimp::StepOutcome&) { LengthWalk(message).header(); }
template <class Message>
void checkLengths(const BagMessage&, const Message&) {}  // std_msgs Float64 and Bool: fixed size

/// Deserialises a bag message into `message`, reusing its storage (no allocation per message once
/// its arrays have grown), which rosbag's instantiate<T>() cannot do.
template <class Message>
void deserialize(const BagMessage& bag_message, Message& message) {
  checkLengths(bag_message, message);
  ros::serialization::IStream in(const_cast<std::uint8_t*>(bag_message.data), bag_message.size);
  ros::serialization::deserialize(in, message);
}

/// \brief How one configured topic's messages feed the resampler.
struct TopicHandler {
  enum class Kind { JointStates, Float64, Bool, StepOutcome, GroupCommand };
  Kind kind = Kind::Float64;
  std::string topic;
  std::string key;                      ///< the config key that names the topic (the first, if several do)
  std::vector<int> float_channels;      ///< Float64, StepOutcome (its reward): every channel the value goes to
  std::vector<int> position_channels;   ///< JointStates: per joint (empty: positions not read)
  std::vector<int> velocity_channels;   ///< JointStates: per joint (empty: velocities not read)
  std::vector<int> effort_channels;     ///< JointStates: per action joint (empty: efforts not read)
  JointIndex position_index;            ///< JointStates: the joints of position/velocity channels
  JointIndex effort_index;              ///< JointStates: the joints of effort channels
  std::vector<int> position_order;      ///< JointStates without names (joints_by_index): the fields' order
  std::vector<int> effort_order;        ///< likewise for the effort channels
  std::shared_ptr<GroupCommand> group;  ///< GroupCommand: the array's entries per action joint (to effort_channels)
  TimeNs last_time = std::numeric_limits<TimeNs>::min();
  std::int64_t messages = 0;

  /// Trait<M>::value() of the message type M of `kind` (its DataType or MD5Sum).
  template <template <class> class Trait>
  static const char* messageTrait(Kind kind) {
    switch (kind) {
      case Kind::JointStates:
        return Trait<sensor_msgs::JointState>::value();
      case Kind::Bool:
        return Trait<std_msgs::Bool>::value();
      case Kind::StepOutcome:
        return Trait<corimp::StepOutcome>::value();
      case Kind::GroupCommand:
        return Trait<std_msgs::Float64MultiArray>::value();
      default:
        return Trait<std_msgs::Float64>::value();
    }
  }
  static const char* typeName(Kind kind) { return messageTrait<ros::message_traits::DataType>(kind); }
  /// the type's ROS 2 name: "sensor_msgs/msg/JointState" for "sensor_msgs/JointState"
  static std::string ros2TypeName(Kind kind) {
    const std::string name = typeName(kind);
    const size_t slash = name.find('/');
    return name.substr(0, slash) + "/msg" + name.substr(slash);
  }
  static const char* md5(Kind kind) { return messageTrait<ros::message_traits::MD5Sum>(kind); }
};

}  // namespace

class BagConverter::Impl {
 public:
  Impl(ConverterConfig config, std::vector<std::string> bag_paths)
      : config_(std::move(config)),
        paths_(std::move(bag_paths)),
        layout_(converterLayout(config_)),
        reward_(config_.reward_source == RewardSource::Function
                    ? gymReward(config_, layout_, static_cast<double>(resamplerSettings(config_).period) * 1e-9)
                    : StepReward()) {
    if (paths_.empty()) throw Error("no bag given");
    // a rosbag2 folder gives a reader per storage file (several for a split bag), merged in time like ROS 1 bags
    for (const std::string& path : paths_) {
      if (!bag2::isRosbag2(path)) {
        readers_.push_back(std::make_unique<BagReader>(path));
        continue;
      }
      for (auto& source : bag2::openRosbag2(path)) readers_.push_back(std::move(source));
    }
    buildHandlers();
    checkTopics();
    findRecordings();
  }

  ConversionReport convert(const std::string& output_path, const ProgressHooks<ConversionProgress>& progress) {
    const auto started = std::chrono::steady_clock::now();
    const auto [start, end] = timeWindow();
    std::set<std::string> topics;
    for (const auto& [topic, handler] : handlers_) topics.insert(topic);
    ConversionProgress status;
    for (const auto& reader : readers_) status.total_messages += reader->select(topics, start, end);
    const auto empty_window = [&] {
      return Error(joined(paths_, ", ") + ": no messages on the configured topics in the time window " +
                   windowText(start, end) + " (window.start " + std::to_string(config_.window_start) +
                   " s, window.duration " + std::to_string(config_.window_duration) + " s)");
    };
    if (status.total_messages == 0) throw empty_window();

    DatasetWriteOptions options;
    options.gzip_level = config_.gzip_level;
    options.chunk_rows = static_cast<hsize_t>(config_.chunk_rows);
    DatasetWriter writer(output_path, static_cast<Eigen::Index>(layout_.observation.size()),
                         static_cast<Eigen::Index>(layout_.action.size()), options,
                         static_cast<Eigen::Index>(layout_.position.size()),
                         static_cast<Eigen::Index>(layout_.velocity.size()));
    Resampler resampler(resamplerSettings(config_), layout_.roles);
    TransitionAssembler assembler(config_, layout_, writer, reward_);
    pushed_.assign(layout_.roles.size(), false);
    int recording = -1;
    std::int64_t recordings = 0, dropped_samples = 0, late_messages = 0;
    // Each recording has a grid (and episodes) of its own: the time between two is neither sampled nor lost.
    const auto end_recording = [&] {
      resampler.finish(assembler);
      dropped_samples += resampler.droppedSamples();
      late_messages += resampler.lateMessages();
    };

    const TimeNs delay = config_.time_source == TimeSource::Header ? nanoseconds(config_.max_delay) : 0;
    auto last_report = started;
    // All bags merged by record time: each reader is time-ordered, so the earliest head comes next.
    std::vector<BagMessage> heads(readers_.size());
    std::vector<bool> has_head(readers_.size());
    for (size_t b = 0; b < readers_.size(); ++b) has_head[b] = readers_[b]->next(heads[b]);
    for (;;) {
      int earliest = -1;
      for (size_t b = 0; b < readers_.size(); ++b)
        if (has_head[b] && (earliest < 0 || heads[b].time < heads[earliest].time)) earliest = static_cast<int>(b);
      if (earliest < 0) break;
      const BagMessage& message = heads[earliest];
      if (recordingOfBag_[earliest] != recording) {
        if (recording >= 0) {
          end_recording();
          resampler = Resampler(resamplerSettings(config_), layout_.roles);
          assembler.startRecording();
          for (auto& [topic, handler] : handlers_) handler.last_time = std::numeric_limits<TimeNs>::min();
        }
        recording = recordingOfBag_[earliest];
        ++recordings;
      }
      handle(message, resampler);
      // Everything up to the record time has been read; header stamps may still lag by max_delay.
      resampler.advance(message.time - 1 - delay, assembler);
      has_head[earliest] = readers_[earliest]->next(heads[earliest]);
      if ((++status.messages & 4095) != 0) continue;
      if (progress.stopRequested())
        throw Error(output_path + ": interrupted after " + std::to_string(status.messages) +
                    " messages; nothing written");
      const auto now = std::chrono::steady_clock::now();
      if (now - last_report >= std::chrono::seconds(1)) {
        last_report = now;
        status.elapsed_seconds = std::chrono::duration<double>(now - started).count();
        progress.tell(status);
      }
    }
    if (status.messages == 0) throw empty_window();
    end_recording();
    assembler.flush();
    if (assembler.rows() == 0) throw Error(joined(paths_, ", ") + ": no transitions: " + whyNoRows());

    ConversionReport report;
    report.messages = status.messages;
    report.rows = assembler.rows();
    report.episodes = assembler.episodes();
    report.recordings = recordings;
    report.dropped_samples = dropped_samples;
    for (std::int64_t count : assembler.staleEntries()) report.stale_action_entries += count;
    report.missing_rewards = assembler.missingRewards();
    report.late_messages = late_messages;
    report.discarded_episodes = assembler.discardedEpisodes();
    report.discarded_rows = assembler.discardedRows();
    report.metadata = provenance(report, assembler, start, end);
    writer.finish(report.metadata);
    report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    return report;
  }

 private:
  TopicHandler& handlerFor(const std::string& topic, TopicHandler::Kind kind, const std::string& key) {
    TopicHandler& handler = handlers_[topic];
    if (handler.topic.empty()) {
      handler.topic = topic;
      handler.key = key;
      handler.kind = kind;
    } else if (handler.kind != kind) {
      throw Error("topic '" + topic + "' is configured both as " + TopicHandler::typeName(handler.kind) + " (" +
                  handler.key + ") and " + TopicHandler::typeName(kind) + " (" + key +
                  "); give one of them another topic");
    }
    return handler;
  }

  void buildHandlers() {
    using Kind = TopicHandler::Kind;
    TopicHandler& states = handlerFor(config_.joint_states_topic, Kind::JointStates, "observations.joint_states_topic");
    states.position_channels = layout_.position;
    states.velocity_channels = layout_.velocity;
    states.position_index = JointIndex(config_.joints);
    states.position_order = firstIndices(config_.joints.size());
    for (size_t i = 0; i < config_.extra_observation_topics.size(); ++i)
      handlerFor(config_.extra_observation_topics[i], Kind::Float64, "observations.extra_topics")
          .float_channels.push_back(layout_.extra[i]);
    if (config_.action_source == ActionSource::Float64Topics) {
      for (size_t j = 0; j < config_.action_topics.size(); ++j)
        handlerFor(config_.action_topics[j], Kind::Float64, "actions.topics (or actions.topic_pattern)")
            .float_channels.push_back(layout_.action[j]);
    } else if (config_.action_source == ActionSource::Float64MultiArray) {
      TopicHandler& group = handlerFor(config_.action_array_topic, Kind::GroupCommand, "actions.array_topic");
      group.effort_channels = layout_.action;
      group.group = std::make_shared<GroupCommand>(config_.action_joints);
    } else {
      TopicHandler& efforts =
          handlerFor(config_.action_joint_state_topic, Kind::JointStates, "actions.joint_state_topic");
      efforts.effort_channels = layout_.action;
      efforts.effort_index = JointIndex(config_.action_joints);
      efforts.effort_order = firstIndices(config_.action_joints.size());
    }
    if (config_.reward_source == RewardSource::Topic)
      handlerFor(config_.reward_topic, Kind::Float64, "rewards.topic").float_channels.push_back(layout_.reward);
    if (!config_.episode_end_topic.empty()) handlerFor(config_.episode_end_topic, Kind::Bool, "episodes.end_topic");
    if (!config_.episode_outcome_topic.empty()) {
      TopicHandler& outcomes = handlerFor(config_.episode_outcome_topic, Kind::StepOutcome, "episodes.outcome_topic");
      if (config_.reward_source == RewardSource::Outcome) outcomes.float_channels.push_back(layout_.reward);
    }
  }

  /// Every configured topic must be in some bag, with the type (and message definition) expected.
  void checkTopics() const {
    std::set<std::string> present;
    for (const auto& reader : readers_) {
      for (const BagConnection& connection : reader->connections()) {
        present.insert(connection.topic);
        const auto found = handlers_.find(connection.topic);
        if (found == handlers_.end()) continue;
        const TopicHandler& handler = found->second;
        if (connection.encoding != "ros1") {
          checkRos2Topic(*reader, connection, handler);
          continue;
        }
        const std::string expected = TopicHandler::typeName(handler.kind);
        if (connection.datatype != expected)
          throw Error(reader->path() + ": topic '" + connection.topic + "' is " + connection.datatype + ", expected " +
                      expected + " for " + handler.key);
        if (connection.md5sum != TopicHandler::md5(handler.kind))
          throw Error(reader->path() + ": topic '" + connection.topic + "' has " + expected + " md5sum " +
                      connection.md5sum + ", expected " + TopicHandler::md5(handler.kind) +
                      " (a different message definition)");
      }
    }
    for (const auto& [topic, handler] : handlers_)
      if (!present.count(topic))
        throw Error(joined(paths_, ", ") + ": topic '" + topic + "' (" + TopicHandler::typeName(handler.kind) +
                    ") is not in the bag; it has " +
                    (present.empty() ? std::string("no topics") : joined({present.begin(), present.end()}, ", ")) +
                    "; fix " + handler.key);
  }

  /// A ROS 2 topic must be CDR of the type's ROS 2 name; a type the converter has no CDR decoder for is refused.
  static void checkRos2Topic(const MessageSource& reader, const BagConnection& connection,
                             const TopicHandler& handler) {
    const std::string expected = TopicHandler::ros2TypeName(handler.kind);
    if (connection.encoding != "cdr")
      throw Error(reader.path() + ": topic '" + connection.topic + "' is serialised as '" + connection.encoding +
                  "', expected cdr");
    if (connection.datatype != expected)
      throw Error(reader.path() + ": topic '" + connection.topic + "' is " + connection.datatype + ", expected " +
                  expected + " for " + handler.key);
  }

  /// Bags that overlap in record time, or follow each other within episodes.gap, are one recording.
  void findRecordings() {
    std::vector<RecordSpan> spans;
    std::vector<size_t> holding;  // the bags with messages (an empty one joins recording 0: it sends nothing)
    for (size_t b = 0; b < readers_.size(); ++b)
      if (readers_[b]->beginTime() <= readers_[b]->endTime()) {
        spans.push_back({readers_[b]->beginTime(), readers_[b]->endTime()});
        holding.push_back(b);
      }
    const std::vector<int> recording = recordingOfEachBag(spans, nanoseconds(config_.episode_gap));
    recordingOfBag_.assign(readers_.size(), 0);
    for (size_t i = 0; i < holding.size(); ++i) recordingOfBag_[holding[i]] = recording[i];
  }

  std::pair<TimeNs, TimeNs> timeWindow() const {
    TimeNs begin = std::numeric_limits<TimeNs>::max();
    for (const auto& reader : readers_) begin = std::min(begin, reader->beginTime());
    if (begin == std::numeric_limits<TimeNs>::max()) throw Error(joined(paths_, ", ") + ": the bags hold no messages");
    const TimeNs start = begin + nanoseconds(config_.window_start);
    const TimeNs end = config_.window_duration > 0.0 ? start + nanoseconds(config_.window_duration)
                                                     : std::numeric_limits<TimeNs>::max();
    return {start, end};
  }

  static std::string windowText(TimeNs start, TimeNs end) {
    return "[" + secondsText(start) + ", " +
           (end == std::numeric_limits<TimeNs>::max() ? std::string("end") : secondsText(end)) + "]";
  }

  void handle(const BagMessage& message, Resampler& resampler) {
    TopicHandler*& cached = handlerOfConnection_[message.connection];
    if (cached == nullptr) cached = &handlers_.at(message.connection->topic);
    TopicHandler& handler = *cached;
    ++handler.messages;
    if (message.connection->encoding == "cdr") return handleCdr(handler, message, resampler);
    try {
      switch (handler.kind) {
        case TopicHandler::Kind::Float64:
          deserialize(message, floatMessage_);
          for (int channel : handler.float_channels) push(resampler, channel, message.time, floatMessage_.data);
          break;
        case TopicHandler::Kind::Bool:
          deserialize(message, boolMessage_);
          resampler.endEpisode(message.time, boolMessage_.data);
          break;
        case TopicHandler::Kind::JointStates:
          deserialize(message, jointState_);
          handleJointState(handler, message.time, resampler);
          break;
        case TopicHandler::Kind::StepOutcome:
          deserialize(message, outcome_);
          handleOutcome(handler, message.time, resampler);
          break;
        case TopicHandler::Kind::GroupCommand:
          deserialize(message, arrayMessage_);
          handleGroupCommand(handler, message.time, arrayMessage_.layout.dim, arrayMessage_.layout.data_offset,
                             arrayMessage_.data, resampler);
          break;
      }
    } catch (const ros::serialization::StreamOverrunException&) {
      throw Error("topic '" + handler.topic + "': the message recorded at " + secondsText(message.time) +
                  " s is shorter than a " + TopicHandler::typeName(handler.kind) + " (corrupt bag?)");
    }
  }

  /// A ROS 2 message: decoded from CDR into the ROS 1 message's fields, then handled as a ROS 1 one.
  void handleCdr(TopicHandler& handler, const BagMessage& message, Resampler& resampler) {
    try {
      switch (handler.kind) {
        case TopicHandler::Kind::Float64: {
          const double value = bag2::decodeFloat64(message.data, message.size);
          for (int channel : handler.float_channels) push(resampler, channel, message.time, value);
          break;
        }
        case TopicHandler::Kind::Bool:
          resampler.endEpisode(message.time, bag2::decodeBool(message.data, message.size));
          break;
        case TopicHandler::Kind::JointStates:
          bag2::decodeJointState(message.data, message.size, ros2JointState_);
          copyJointState(handler, message.time);
          handleJointState(handler, message.time, resampler);
          break;
        case TopicHandler::Kind::GroupCommand:
          bag2::decodeFloat64MultiArray(message.data, message.size, ros2Array_);
          handleGroupCommand(handler, message.time, ros2Array_.dim, ros2Array_.data_offset, ros2Array_.data, resampler);
          break;
        case TopicHandler::Kind::StepOutcome:
          bag2::decodeStepOutcome(message.data, message.size, ros2Outcome_);
          outcome_.header.stamp = rosTime(handler, ros2Outcome_.stamp, message.time);
          outcome_.reward = ros2Outcome_.reward;
          outcome_.terminated = ros2Outcome_.terminated;
          outcome_.truncated = ros2Outcome_.truncated;
          handleOutcome(handler, message.time, resampler);
          break;
      }
    } catch (const bag2::CdrError& e) {
      throw Error("topic '" + handler.topic + "': the message recorded at " + secondsText(message.time) +
                  " s is not a CDR " + TopicHandler::ros2TypeName(handler.kind) + " (" + e.what() + "; corrupt bag?)");
    }
  }

  /// a ROS 2 header stamp as ROS 1's, refused if ROS 1's time cannot hold it
  static ros::Time rosTime(const TopicHandler& handler, const bag2::Ros2Time& stamp, TimeNs record_time) {
    if (stamp.sec < 0 || stamp.nanosec >= 1'000'000'000u)
      throw Error("topic '" + handler.topic + "': the message recorded at " + secondsText(record_time) +
                  " s has header.stamp " + std::to_string(stamp.sec) + " s " + std::to_string(stamp.nanosec) +
                  " ns, expected a time after 1970 with nanosec below 1e9");
    return ros::Time(static_cast<std::uint32_t>(stamp.sec), stamp.nanosec);
  }

  /// ros2JointState_ into jointState_ (assign reuses their storage)
  void copyJointState(const TopicHandler& handler, TimeNs record_time) {
    jointState_.header.stamp = rosTime(handler, ros2JointState_.stamp, record_time);
    jointState_.header.frame_id.assign(ros2JointState_.frame_id);
    jointState_.name.resize(ros2JointState_.name.size());
    for (size_t i = 0; i < ros2JointState_.name.size(); ++i) jointState_.name[i].assign(ros2JointState_.name[i]);
    jointState_.position.assign(ros2JointState_.position.begin(), ros2JointState_.position.end());
    jointState_.velocity.assign(ros2JointState_.velocity.begin(), ros2JointState_.velocity.end());
    jointState_.effort.assign(ros2JointState_.effort.begin(), ros2JointState_.effort.end());
  }

  /// the time a stamped message is placed at (header or record time), checked to be in order on its topic
  TimeNs stampedTime(TopicHandler& handler, const ros::Time& stamp, TimeNs record_time) const {
    TimeNs time = record_time;
    if (config_.time_source == TimeSource::Header) {
      if (stamp.isZero())
        throw Error("topic '" + handler.topic + "': header.stamp is 0 at record time " + secondsText(record_time) +
                    " s; the publisher does not stamp its messages, convert with time_source: record");
      time = static_cast<TimeNs>(stamp.toNSec());
    }
    if (time < handler.last_time)
      throw Error("topic '" + handler.topic +
                  "': " + (config_.time_source == TimeSource::Header ? "header" : "record") + " stamps out of order (" +
                  secondsText(time) + " s after " + secondsText(handler.last_time) + " s, record time " +
                  secondsText(record_time) + " s); resampling needs each topic in time order" +
                  (config_.time_source == TimeSource::Header ? ", or convert with time_source: record" : ""));
    handler.last_time = time;
    return time;
  }

  void handleOutcome(TopicHandler& handler, TimeNs record_time, Resampler& resampler) {
    const TimeNs time = stampedTime(handler, outcome_.header.stamp, record_time);
    for (int channel : handler.float_channels) push(resampler, channel, time, outcome_.reward);
    // D4RL's rule: a step that reaches the time limit is a timeout, even if the robot also fell on it.
    if (outcome_.terminated || outcome_.truncated)
      resampler.endEpisode(time, outcome_.terminated && !outcome_.truncated);
  }

  void handleJointState(TopicHandler& handler, TimeNs record_time, Resampler& resampler) {
    const sensor_msgs::JointState& state = jointState_;
    const TimeNs time = stampedTime(handler, state.header.stamp, record_time);
    const std::string where = "topic '" + handler.topic + "' at " + secondsText(time) + " s: ";
    // Named joints are found by name; a message without names holds them in the config's order.
    const bool by_index = state.name.empty();
    if (by_index && !config_.joints_by_index)
      for (const auto& [field, field_name] : jointFields(state))
        if (!field->empty())
          throw Error(
              where + "a JointState without names (" + std::to_string(field->size()) + " " + field_name +
              " values); set joints_by_index: true with joints (and actions.joints) in the order of its fields");
    const std::vector<int>& position_index = by_index ? handler.position_order : handler.position_index.of(state.name);
    const std::vector<int>& effort_index = by_index ? handler.effort_order : handler.effort_index.of(state.name);
    const auto check_length = [&](const std::vector<double>& field, const char* field_name, bool read, size_t joints,
                                  const char* joints_key) {
      if (field.empty()) return;
      if (!by_index && field.size() != state.name.size())
        throw Error(where + std::to_string(state.name.size()) + " names but " + std::to_string(field.size()) + " " +
                    field_name + " values");
      if (by_index && read && field.size() != joints)
        throw Error(where + "a JointState without names has " + std::to_string(field.size()) + " " + field_name +
                    " values but " + joints_key + " lists " + std::to_string(joints) +
                    " (joints_by_index reads them in order): list one joint per value");
    };
    const bool observed = !handler.position_channels.empty() || !handler.velocity_channels.empty();
    check_length(state.position, "position", observed, config_.joints.size(), "joints");
    check_length(state.velocity, "velocity", observed, config_.joints.size(), "joints");
    check_length(state.effort, "effort", !handler.effort_channels.empty(), config_.action_joints.size(),
                 "actions.joints");
    // An absent joint or an empty field leaves an observation held (other publishers may share the
    // topic) but makes an effort missing right away, as the live imputer treats it. A message that
    // carries an observed joint without its velocity, though, says the robot publishes none.
    const bool carries_joint =
        std::any_of(position_index.begin(), position_index.end(), [](int at) { return at >= 0; });
    if (carries_joint && !handler.velocity_channels.empty() && state.velocity.empty() && !state.position.empty())
      throw Error(where +
                  "the JointState has positions but an empty velocity field; set observations.velocities: "
                  "false to convert without velocities");
    for (size_t j = 0; j < position_index.size(); ++j) {
      const int at = position_index[j];
      if (at < 0) continue;
      if (!handler.position_channels.empty() && !state.position.empty())
        push(resampler, handler.position_channels[j], time, state.position[at]);
      if (!handler.velocity_channels.empty() && !state.velocity.empty())
        push(resampler, handler.velocity_channels[j], time, state.velocity[at]);
    }
    for (size_t j = 0; j < handler.effort_channels.size(); ++j) {
      const int at = effort_index[j];
      const double effort = at >= 0 && !state.effort.empty() ? state.effort[at] : std::nan("");
      push(resampler, handler.effort_channels[j], time,
           config_.effort_scale.empty() ? effort : effort / config_.effort_scale[j]);
    }
  }

  /// A group command is every action joint's effort at its record time (it has no header); an entry it does not
  /// carry, or carries as NaN, is missing at once, as an absent joint of a JointState.
  template <class Dimensions>
  void handleGroupCommand(TopicHandler& handler, TimeNs time, const Dimensions& dim, std::uint32_t data_offset,
                          const std::vector<double>& data, Resampler& resampler) {
    try {
      handler.group->read(dim, data_offset, data);
    } catch (const Error& e) {
      throw Error("topic '" + handler.topic + "': the Float64MultiArray recorded at " + secondsText(time) +
                  " s: " + e.what() + " (" + handler.key + ", actions.joints)");
    }
    const std::vector<double>& values = handler.group->values();
    for (size_t j = 0; j < handler.effort_channels.size(); ++j)
      push(resampler, handler.effort_channels[j], time, values[j]);
  }

  /// a JointState's value fields with their names, for messages
  static std::array<std::pair<const std::vector<double>*, const char*>, 3> jointFields(
      const sensor_msgs::JointState& state) {
    return {{{&state.position, "position"}, {&state.velocity, "velocity"}, {&state.effort, "effort"}}};
  }

  void push(Resampler& resampler, int channel, TimeNs time, double value) {
    resampler.push(channel, time, value);
    pushed_[channel] = true;
  }

  std::string whyNoRows() const {
    const TopicHandler& states = handlers_.at(config_.joint_states_topic);
    const std::vector<std::string>& names = states.position_index.names();
    for (size_t c = 0; c < layout_.roles.size(); ++c) {
      if (layout_.roles[c] != ChannelRole::Required || pushed_[c]) continue;
      const std::string what = "'" + layout_.names[c] + "' never arrived: ";
      const auto joint_of = [&](const std::vector<int>& channels) {
        const auto found = std::find(channels.begin(), channels.end(), static_cast<int>(c));
        return found == channels.end() ? std::string() : config_.joints[found - channels.begin()];
      };
      const std::string joint = joint_of(layout_.position) + joint_of(layout_.velocity);
      if (joint.empty())
        return what + "the topic has no messages in the time window; fix observations.extra_topics or window";
      if (states.messages == 0)
        return what + config_.joint_states_topic +
               " has no messages in the time window; fix observations.joint_states_topic or window";
      if (std::find(names.begin(), names.end(), joint) == names.end() && !names.empty())
        return what + config_.joint_states_topic + " does not name '" + joint + "' (its last message names " +
               joined(names) + "); list those in joints";
      return what + "its " + (joint_of(layout_.position).empty() ? "velocity" : "position") + " field is empty; set " +
             (joint_of(layout_.position).empty() ? "observations.velocities" : "observations.positions") + ": false";
    }
    return "the observations are never complete for two consecutive samples (rate " + std::to_string(config_.rate) +
           " Hz, episodes.gap " + std::to_string(config_.episode_gap) +
           " s); raise episodes.gap above the joint states' period or lower rate";
  }

  Metadata provenance(const ConversionReport& report, const TransitionAssembler& assembler, TimeNs start,
                      TimeNs end) const {
    Metadata m;
    m["source"] = "bag_to_hdf5";
    std::vector<std::string> names;
    for (const std::string& path : paths_) names.push_back(std::filesystem::path(path).filename().string());
    m["bags"] = joined(names);
    std::vector<std::string> via_view;
    for (const auto& reader : readers_)
      if (!reader->viewReason().empty())
        via_view.push_back(std::filesystem::path(reader->path()).filename().string() + " (" + reader->viewReason() +
                           ")");
    m["bags_read_via_rosbag_view"] = via_view.empty() ? "none (all streamed chunk by chunk)" : joined(via_view, "; ");
    std::vector<std::string> topics;
    for (const auto& [topic, handler] : handlers_) topics.push_back(topic + ":" + TopicHandler::typeName(handler.kind));
    m["topics"] = joined(topics);
    std::vector<std::string> counts;
    for (const auto& [topic, handler] : handlers_) counts.push_back(topic + ":" + std::to_string(handler.messages));
    m["messages_per_topic"] = joined(counts);
    m["rate"] = std::to_string(config_.rate);
    m["phase"] = std::to_string(config_.phase);
    m["joints_by_index"] = config_.joints_by_index ? "true" : "false";
    m["interpolation"] = toString(config_.interpolation);
    m["time_source"] = config_.time_source == TimeSource::Header
                           ? "header (sensor_msgs/JointState and corimp/StepOutcome header.stamp; std_msgs/Float64 "
                             "and Bool have no header and use record time)"
                           : "record";
    m["stale_after"] = std::to_string(config_.stale_after);
    m["episode_gap"] = std::to_string(config_.episode_gap);
    m["time_window"] = windowText(start, end);
    m["joints"] = joined(config_.joints);
    std::vector<std::string> columns;
    for (int channel : layout_.observation) columns.push_back(layout_.names[channel]);
    m["observation_columns"] = joined(columns);
    m["action_joints"] = joined(config_.action_joints);
    m["action_source"] = config_.action_source == ActionSource::Float64Topics
                             ? "float64: " + joined(config_.action_topics)
                         : config_.action_source == ActionSource::Float64MultiArray
                             ? "float64_multi_array: " + config_.action_array_topic
                             : "joint_state_effort: " + config_.action_joint_state_topic;
    m["reward_source"] = config_.reward_source == RewardSource::Topic      ? "topic: " + config_.reward_topic
                         : config_.reward_source == RewardSource::Function ? "function: " + config_.reward_function
                         : config_.reward_source == RewardSource::Outcome  ? "outcome: " + config_.episode_outcome_topic
                                                                           : "none";
    m["episode_ends"] = !config_.episode_end_topic.empty()       ? "end_topic: " + config_.episode_end_topic
                        : !config_.episode_outcome_topic.empty() ? "outcome_topic: " + config_.episode_outcome_topic
                                                                 : "gap and length only";
    m["messages"] = std::to_string(report.messages);
    m["rows"] = std::to_string(report.rows);
    m["episodes"] = std::to_string(report.episodes);
    m["recordings"] = std::to_string(report.recordings);
    m["dropped_samples"] = std::to_string(report.dropped_samples);
    m["stale_action_entries"] = std::to_string(report.stale_action_entries);
    std::vector<std::string> per_joint;
    for (std::int64_t count : assembler.staleEntries()) per_joint.push_back(std::to_string(count));
    m["stale_action_entries_per_joint"] = joined(per_joint);
    m["missing_rewards"] = std::to_string(report.missing_rewards);
    m["late_messages"] = std::to_string(report.late_messages);
    m["whole_episodes_only"] = config_.episode_whole_only ? "true" : "false";
    m["discarded_episodes"] = std::to_string(report.discarded_episodes);
    m["discarded_rows"] = std::to_string(report.discarded_rows);
    m["converter_config"] = config_.yaml_text;
    m["state_layout"] = layout_.state.toText();
    if (!config_.effort_limits.empty()) {
      // the bounds of the action columns: ±limit in the effort's units, which effort_scale divides
      std::vector<double> low, high;
      for (size_t j = 0; j < config_.effort_limits.size(); ++j) {
        const double bound =
            config_.effort_limits[j] / (config_.effort_scale.empty() ? 1.0 : std::abs(config_.effort_scale[j]));
        low.push_back(-bound);
        high.push_back(bound);
      }
      m["action_low"] = floatsText(low);
      m["action_high"] = floatsText(high);
    }
    for (const auto& [key, value] : config_.metadata)
      if (!m.emplace(key, value).second)
        throw Error("output.metadata: '" + key + "' is written by the converter itself" +
                    (key == "action_low" || key == "action_high" ? std::string(" from actions.effort_limits; give one")
                                                                 : std::string("; choose another key")));
    return m;
  }

  ConverterConfig config_;
  std::vector<std::string> paths_;
  ChannelLayout layout_;
  StepReward reward_;                                    ///< rewards.source function; empty otherwise
  std::vector<std::unique_ptr<MessageSource>> readers_;  ///< per storage file: ROS 1 bags, ROS 2 MCAP / sqlite3
  std::vector<int> recordingOfBag_;                      ///< per bag, its recording (time order)
  std::map<std::string, TopicHandler> handlers_;
  std::unordered_map<const BagConnection*, TopicHandler*> handlerOfConnection_;
  std::vector<bool> pushed_;
  // reused for every message
  sensor_msgs::JointState jointState_;
  std_msgs::Float64 floatMessage_;
  std_msgs::Float64MultiArray arrayMessage_;
  std_msgs::Bool boolMessage_;
  corimp::StepOutcome outcome_;
  bag2::Ros2JointState ros2JointState_;
  bag2::Ros2Float64MultiArray ros2Array_;
  bag2::Ros2StepOutcome ros2Outcome_;
};

BagConverter::BagConverter(ConverterConfig config, std::vector<std::string> bag_paths)
    : impl_(std::make_unique<Impl>(std::move(config), std::move(bag_paths))) {}

BagConverter::~BagConverter() = default;

ConversionReport BagConverter::convert(const std::string& output_path,
                                       const ProgressHooks<ConversionProgress>& progress) {
  return impl_->convert(output_path, progress);
}

}  // namespace corimp
