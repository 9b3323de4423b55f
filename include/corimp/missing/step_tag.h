#pragma once
// Which control step a value belongs to, carried in the value itself: Float64 commands have no header,
// and imputer_node passes observed values through bit-exact, so the step survives into its output.

#include <cstdint>
#include <cstring>

namespace corimp {

/// low mantissa bits that carry the step: 16.7 M steps (4.6 h at 1 kHz), a change below 4e-9 relative
constexpr int kStepTagBits = 24;
constexpr std::uint64_t kStepTagMask = (std::uint64_t{1} << kStepTagBits) - 1;

/// `value` with its kStepTagBits low mantissa bits replaced by `step` (mod 2^24); finite stays finite
inline double withStepTag(double value, std::int64_t step) {
  std::uint64_t bits = 0;
  std::memcpy(&bits, &value, sizeof bits);
  bits = (bits & ~kStepTagMask) | (static_cast<std::uint64_t>(step) & kStepTagMask);
  std::memcpy(&value, &bits, sizeof bits);
  return value;
}

/// the step withStepTag() put into `value`
inline std::int64_t stepTagOf(double value) {
  std::uint64_t bits = 0;
  std::memcpy(&bits, &value, sizeof bits);
  return static_cast<std::int64_t>(bits & kStepTagMask);
}

}  // namespace corimp
