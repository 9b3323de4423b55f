#pragma once
// Times in the stream layer: integer nanoseconds since the epoch (ros::Time::toNSec), so grid
// arithmetic, staleness and the tests are exact.

#include <cmath>
#include <cstdint>

namespace corimp {

/// nanoseconds since the epoch (ros::Time::toNSec)
using TimeNs = std::int64_t;

/// `seconds` rounded to whole nanoseconds
inline TimeNs nanoseconds(double seconds) { return static_cast<TimeNs>(std::llround(seconds * 1e9)); }

}  // namespace corimp
