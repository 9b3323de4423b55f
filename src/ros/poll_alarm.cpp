#include "corimp/ros/poll_alarm.h"

#include <poll.h>
#include <ros/callback_queue.h>
#include <ros/init.h>
#include <ros/poll_manager.h>
#include <sys/timerfd.h>
#include <unistd.h>

#include <atomic>
#include <boost/enable_shared_from_this.hpp>
#include <boost/make_shared.hpp>
#include <cerrno>
#include <cstring>
#include <limits>
#include <mutex>

#include "corimp/data/error.h"

namespace corimp {

/// The timerfd and the ring, shared with roscpp. Its poll thread copies a socket's callback before calling
/// it, so a call can come after delSocket(): the fd stays open until the last copy is gone (a closed fd
/// could be reused and read by mistake) and the ring is emptied, under the mutex, when the alarm goes.
struct PollAlarm::Shared : ros::CallbackInterface, boost::enable_shared_from_this<PollAlarm::Shared> {
  int fd = -1;
  ros::CallbackQueueInterface* queue = nullptr;
  std::mutex mutex;
  std::function<void()> ring;       ///< empty once the alarm is destroyed
  std::atomic<bool> queued{false};  ///< one ring waits in the queue at most
  bool simTime = false;
  /// armAt's time (never, until armed); under simulated time the poll compares against it
  std::atomic<std::int64_t> dueNs{std::numeric_limits<std::int64_t>::max()};

  ~Shared() override {
    if (fd >= 0) close(fd);
  }

  // roscpp's network thread: the timerfd expired
  void onReadable() {
    std::uint64_t expirations = 0;
    if (read(fd, &expirations, sizeof expirations) != sizeof expirations) return;  // spurious wake-up
    if (simTime && static_cast<std::int64_t>(ros::Time::now().toNSec()) < dueNs.load()) return;
    if (!queued.exchange(true)) queue->addCallback(shared_from_this(), reinterpret_cast<std::uint64_t>(this));
  }

  // the spinner
  CallResult call() override {
    queued = false;
    std::lock_guard<std::mutex> lock(mutex);
    if (ring) ring();
    return Success;
  }
};

PollAlarm::PollAlarm(std::function<void()> ring, ros::CallbackQueueInterface* queue)
    : shared_(boost::make_shared<Shared>()), simTime_(!ros::Time::isSystemTime()) {
  // CLOCK_REALTIME is ros::Time::now()'s clock, so armAt can set absolute deadlines.
  shared_->fd = timerfd_create(simTime_ ? CLOCK_MONOTONIC : CLOCK_REALTIME, TFD_NONBLOCK | TFD_CLOEXEC);
  if (shared_->fd < 0) throw Error(std::string("timerfd_create: ") + std::strerror(errno));
  shared_->queue = queue ? queue : ros::getGlobalCallbackQueue();
  shared_->ring = std::move(ring);
  shared_->simTime = simTime_;
  if (simTime_) {
    const itimerspec everyMillisecond{{0, 1000000}, {0, 1000000}};
    timerfd_settime(shared_->fd, 0, &everyMillisecond, nullptr);
  }
  ros::PollSet& pollSet = ros::PollManager::instance()->getPollSet();
  pollSet.addSocket(shared_->fd, [shared = shared_](int) { shared->onReadable(); });
  pollSet.addEvents(shared_->fd, POLLIN);
}

PollAlarm::~PollAlarm() {
  {
    // waits for a ring in progress, and none starts after
    std::lock_guard<std::mutex> lock(shared_->mutex);
    shared_->ring = nullptr;
  }
  ros::PollManager::instance()->getPollSet().delSocket(shared_->fd);
  shared_->queue->removeByID(reinterpret_cast<std::uint64_t>(shared_.get()));
}

void PollAlarm::armAt(ros::Time when) {
  shared_->dueNs = static_cast<std::int64_t>(when.toNSec());
  if (simTime_) return;  // the millisecond poll compares against dueNs
  itimerspec at{};
  at.it_value.tv_sec = when.sec;
  at.it_value.tv_nsec = when.nsec;
  if (when.isZero()) at.it_value.tv_nsec = 1;  // zero would disarm; any past time rings at once
  timerfd_settime(shared_->fd, TFD_TIMER_ABSTIME, &at, nullptr);
}

}  // namespace corimp
