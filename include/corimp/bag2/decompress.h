#pragma once
// The chunk compressions of MCAP (its registry's well-known formats): zstd and lz4, both as frames.

#include <cstdint>
#include <string>
#include <vector>

namespace corimp::bag2 {

/// Decompresses `size` bytes compressed with `compression` ("zstd" or "lz4") into `out`, which must
/// then hold exactly `expected` bytes; throws Error (without a file name: the caller adds it) otherwise.
void decompress(const std::string& compression, const std::uint8_t* data, std::uint64_t size, std::uint64_t expected,
                std::vector<std::uint8_t>& out);

}  // namespace corimp::bag2
