#pragma once
// The one way long work in the core (an imputer's fit, an agent's training run, a dataset rollout)
// tells its caller where it is and learns that it should stop: a tool prints a line and sets a flag on
// Ctrl-C, a node publishes a message and polls ros::ok(), both through the same two functions.

#include <functional>

namespace corimp {

/// \brief Optional hooks of one long job, both may be empty: `report` is told about each unit of work
/// done (an epoch, a thousand rows, a training event); `stop` is polled where stopping is safe, and
/// true ends the job there the way the job documents (best weights kept, checkpoint written, ...).
template <class Status>
struct ProgressHooks {
  std::function<void(const Status&)> report;
  std::function<bool()> stop;

  void tell(const Status& status) const {
    if (report) report(status);
  }
  bool stopRequested() const { return stop && stop(); }
};

}  // namespace corimp
