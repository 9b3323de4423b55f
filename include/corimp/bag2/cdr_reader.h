#pragma once
// Reads OMG CDR (XCDR1, what ROS 2's rmw serialises as "cdr"): a 4-byte encapsulation header (0x00 0x01
// little-endian, 0x00 0x00 big-endian, then two option bytes), then every primitive aligned to its own
// size (at most 8) counted from the end of that header; strings and sequences carry a uint32 length.
// Every length is checked against the bytes left before it sizes anything, so a corrupted one cannot
// allocate gigabytes.

#include <cstdint>
#include <string>
#include <vector>

#include "corimp/data/error.h"

namespace corimp::bag2 {

/// \brief A CDR payload that is not what its type says (too short, a bad length or header).
struct CdrError : Error {
  using Error::Error;
};

/// \brief Reads primitives, strings and sequences from one CDR payload, front to back.
class CdrReader {
 public:
  /// Checks the encapsulation header; throws CdrError unless it is plain CDR (either byte order).
  CdrReader(const std::uint8_t* data, std::uint32_t size);

  std::uint8_t u8();
  std::uint32_t u32();
  std::int32_t i32() { return static_cast<std::int32_t>(u32()); }
  double f64();
  /// a string: uint32 length counting the terminating NUL, then the bytes and the NUL
  void string(std::string& out);
  void strings(std::vector<std::string>& out);
  void doubles(std::vector<double>& out);
  /// bytes not read yet
  std::uint32_t left() const { return size_ - at_; }

 private:
  void align(std::uint32_t n);
  const std::uint8_t* take(std::uint32_t n);
  /// a sequence's element count, checked against the bytes left at `min_bytes` per element
  std::uint32_t count(std::uint32_t min_bytes);

  const std::uint8_t* data_;
  std::uint32_t size_;
  std::uint32_t at_ = 4;
  bool swap_ = false;  ///< the payload is big-endian
};

}  // namespace corimp::bag2
