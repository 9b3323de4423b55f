#include "corimp/ros/poll_alarm.h"

#include <poll.h>
#include <ros/callback_queue.h>
#include <ros/init.h>
#include <ros/poll_manager.h>
#include <sys/timerfd.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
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
  int steadyFd = -1;  ///< armAfter's, on CLOCK_MONOTONIC whatever ROS time is
  ros::CallbackQueueInterface* queue = nullptr;
  std::mutex mutex;
  std::function<void()> ring;       ///< empty once the alarm is destroyed
  std::atomic<bool> queued{false};  ///< one ring waits in the queue at most
  bool simTime = false;
  /// armAt's time (never, until armed); under simulated time the poll compares against it
  std::atomic<std::int64_t> dueNs{std::numeric_limits<std::int64_t>::max()};
  /// simulated time when armAt was called: a clock now before it went back, and the callee must hear of it
  std::atomic<std::int64_t> armedNs{0};

  ~Shared() override {
    if (fd >= 0) close(fd);
    if (steadyFd >= 0) close(steadyFd);
  }

  // roscpp's network thread: a timerfd expired
  void onReadable(int which) {
    std::uint64_t expirations = 0;
    if (read(which, &expirations, sizeof expirations) != sizeof expirations) return;  // spurious wake-up
    if (simTime && which == fd) {
      const auto now = static_cast<std::int64_t>(ros::Time::now().toNSec());
      if (now < dueNs.load() && now >= armedNs.load()) return;
    }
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
  shared_->steadyFd = timerfd_create(CLOCK_MONOTONIC, TFD_NONBLOCK | TFD_CLOEXEC);
  if (shared_->fd < 0 || shared_->steadyFd < 0) throw Error(std::string("timerfd_create: ") + std::strerror(errno));
  shared_->queue = queue ? queue : ros::getGlobalCallbackQueue();
  shared_->ring = std::move(ring);
  shared_->simTime = simTime_;
  if (simTime_) {
    const itimerspec everyMillisecond{{0, 1000000}, {0, 1000000}};
    timerfd_settime(shared_->fd, 0, &everyMillisecond, nullptr);
  }
  ros::PollSet& pollSet = ros::PollManager::instance()->getPollSet();
  for (int fd : {shared_->fd, shared_->steadyFd}) {
    pollSet.addSocket(fd, [shared = shared_, fd](int) { shared->onReadable(fd); });
    pollSet.addEvents(fd, POLLIN);
  }
}

PollAlarm::~PollAlarm() {
  {
    // waits for a ring in progress, and none starts after
    std::lock_guard<std::mutex> lock(shared_->mutex);
    shared_->ring = nullptr;
  }
  ros::PollManager::instance()->getPollSet().delSocket(shared_->fd);
  ros::PollManager::instance()->getPollSet().delSocket(shared_->steadyFd);
  shared_->queue->removeByID(reinterpret_cast<std::uint64_t>(shared_.get()));
}

void PollAlarm::armAt(ros::Time when) {
  shared_->dueNs = static_cast<std::int64_t>(when.toNSec());
  if (simTime_) {
    shared_->armedNs = static_cast<std::int64_t>(ros::Time::now().toNSec());
    return;  // the millisecond poll compares against dueNs
  }
  itimerspec at{};
  at.it_value.tv_sec = when.sec;
  at.it_value.tv_nsec = when.nsec;
  if (when.isZero()) at.it_value.tv_nsec = 1;  // zero would disarm; any past time rings at once
  timerfd_settime(shared_->fd, TFD_TIMER_ABSTIME, &at, nullptr);
}

void PollAlarm::armAfter(ros::WallDuration delay) {
  timespec now{};
  clock_gettime(CLOCK_MONOTONIC, &now);
  const std::int64_t at =
      static_cast<std::int64_t>(now.tv_sec) * 1000000000 + now.tv_nsec + std::max<std::int64_t>(1, delay.toNSec());
  itimerspec when{};
  when.it_value.tv_sec = static_cast<time_t>(at / 1000000000);
  when.it_value.tv_nsec = static_cast<long>(at % 1000000000);
  timerfd_settime(shared_->steadyFd, TFD_TIMER_ABSTIME, &when, nullptr);
}

}  // namespace corimp
