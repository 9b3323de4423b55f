#include "corimp/bag2/cdr_reader.h"

#include <cstring>

namespace corimp::bag2 {
namespace {

constexpr std::uint32_t kOrigin = 4;  ///< alignment counts from the end of the encapsulation header

}  // namespace

CdrReader::CdrReader(const std::uint8_t* data, std::uint32_t size) : data_(data), size_(size) {
  if (size < kOrigin) throw CdrError("shorter than the 4-byte CDR encapsulation header");
  if (data[0] != 0 || data[1] > 1)
    throw CdrError("encapsulation " + std::to_string(data[0]) + "," + std::to_string(data[1]) +
                   ", expected plain CDR (0,1 little-endian or 0,0 big-endian)");
  swap_ = data[1] == 0;
}

void CdrReader::align(std::uint32_t n) {
  const std::uint32_t pad = (n - (at_ - kOrigin) % n) % n;
  take(pad);
}

const std::uint8_t* CdrReader::take(std::uint32_t n) {
  if (n > size_ - at_) throw CdrError("ends at byte " + std::to_string(size_) + " inside a field");
  const std::uint8_t* p = data_ + at_;
  at_ += n;
  return p;
}

std::uint8_t CdrReader::u8() { return *take(1); }

std::uint32_t CdrReader::u32() {
  align(4);
  std::uint32_t value;
  std::memcpy(&value, take(4), 4);
  return swap_ ? __builtin_bswap32(value) : value;
}

double CdrReader::f64() {
  align(8);
  std::uint64_t bits;
  std::memcpy(&bits, take(8), 8);
  if (swap_) bits = __builtin_bswap64(bits);
  double value;
  std::memcpy(&value, &bits, 8);
  return value;
}

void CdrReader::string(std::string& out) {
  const std::uint32_t length = u32();
  const char* text = reinterpret_cast<const char*>(take(length));
  // the length counts the NUL; some writers put 0 for an empty string
  out.assign(text, length > 0 && text[length - 1] == '\0' ? length - 1 : length);
}

std::uint32_t CdrReader::count(std::uint32_t min_bytes) {
  const std::uint32_t n = u32();
  if (min_bytes > 0 && n > left() / min_bytes)
    throw CdrError("a sequence of " + std::to_string(n) + " elements in " + std::to_string(left()) + " bytes");
  return n;
}

void CdrReader::strings(std::vector<std::string>& out) {
  const std::uint32_t n = count(4);
  out.resize(n);
  for (std::string& text : out) string(text);
}

void CdrReader::doubles(std::vector<double>& out) {
  const std::uint32_t n = count(8);
  out.resize(n);
  for (double& value : out) value = f64();
}

}  // namespace corimp::bag2
