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

/// The uncompressed size a zstd frame's header gives; throws Error if it gives none or is no frame.
std::uint64_t zstdContentSize(const std::uint8_t* data, std::uint64_t size);

/// Decompresses the zstd file `from` (one or more frames) into `to`, streaming; throws Error naming `from`.
void decompressZstdFile(const std::string& from, const std::string& to);

}  // namespace corimp::bag2
