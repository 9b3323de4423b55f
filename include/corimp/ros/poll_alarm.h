#pragma once
// A deadline without ros::Timer: a timerfd in roscpp's poll set that, when due, queues one callback.

#include <ros/callback_queue_interface.h>
#include <ros/time.h>

#include <boost/shared_ptr.hpp>
#include <functional>

namespace corimp {

/// \brief Runs `ring` on a callback queue (the node's spinner) once ros::Time::now() reaches the time given
/// to armAt() (under simulated time, /use_sim_time, within a millisecond: the sim clock is polled, as
/// roscpp's own timers do; it also rings if the sim clock went back past the time armAt() was called, which
/// would otherwise put the deadline out of reach). The callee checks what is due.
///
/// Why not a ros::Timer: moving one costs an allocation and wakes roscpp's timer thread, which then queues
/// a callback for the spinner, every time. Here armAt() is one syscall that wakes nobody; only a deadline
/// that is actually reached costs a wake-up of roscpp's network thread and one queued callback (no
/// allocation). Queueing the ring behind the messages that arrived before it keeps their order: a
/// deadline never overtakes an input the spinner has not processed yet. Construct after ros::init.
class PollAlarm {
 public:
  /// Throws Error if the timerfd cannot be created.
  explicit PollAlarm(std::function<void()> ring, ros::CallbackQueueInterface* queue = nullptr);
  ~PollAlarm();
  PollAlarm(const PollAlarm&) = delete;
  PollAlarm& operator=(const PollAlarm&) = delete;

  /// \name Real-Time Safe Functions
  ///@{
  /// ring at `when` (replacing the previous setting); a time already past rings at once
  void armAt(ros::Time when);
  /// also ring once `delay` of the steady clock has passed (replacing the previous armAfter), whatever ROS
  /// time does: for waits on the transport, which sim time neither speeds nor slows
  void armAfter(ros::WallDuration delay);
  ///@}

 private:
  struct Shared;
  boost::shared_ptr<Shared> shared_;  ///< also held by the poll set and the queue, which may outlive this object
  bool simTime_;
};

}  // namespace corimp
