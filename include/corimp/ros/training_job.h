#pragma once
// What train_agent_node and train_imputer_node share: the progress topic (corimp/TrainingProgress),
// the stop request of a Ctrl-C, and waiting for an input file that another node of the same launch
// is still writing (roslaunch starts all nodes at once; train.launch chains imputer -> agent).

#include <ros/ros.h>

#include <string>

#include "corimp/TrainingProgress.h"
#include "corimp/ros/param_reader.h"

namespace corimp {

/// \brief A training node's job: its progress publisher, final message and stop request.
class TrainingJob {
 public:
  /// `task` is "agent" or "imputer" (TrainingProgress.task).
  TrainingJob(ros::NodeHandle nh, std::string task);

  /// Reads job_name, progress_topic, wait_for_data and wait_for_node with `params`; advertises the topic.
  void start(ParamReader& params);

  /// the message publish() sends; its fields persist between calls
  TrainingProgress& message() { return msg_; }
  /// Stamps message() with `event` and publishes it.
  void publish(const std::string& event);
  /// Publishes the last message (done, `event`, `text`) and gives subscribers time to receive it.
  void finish(const std::string& event, const std::string& text);
  /// One ROS_FATAL line "<ns>: <text>", then finish("failed", text) if the topic is up. Returns false.
  bool fail(const std::string& text);

  /// True once `path` exists; with wait_for_data > 0 it waits that long (wall clock) for a writer that
  /// creates it atomically. With wait_for_node set, the wait ends early when that node (the writer)
  /// leaves the ROS graph, or never joins it, without the file. False after fail() if the file does
  /// not come, or after a stop request.
  bool waitForFile(const std::string& param, const std::string& path);

  /// Replaces roscpp's SIGINT handler (ros::init with NoSigintHandler): SIGINT and SIGTERM only set the
  /// stop request, so training ends between two steps with its outputs consistent. A second signal kills.
  static void installStopHandlers();
  /// a stop signal arrived, or ROS is shutting down (rosnode kill, master gone)
  static bool stopRequested();

 private:
  ros::NodeHandle nh_;
  std::string ns_;
  double waitForData_ = 0.0;
  std::string waitForNode_;
  ros::Publisher publisher_;
  TrainingProgress msg_;
};

}  // namespace corimp
