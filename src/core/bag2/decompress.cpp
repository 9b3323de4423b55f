#include "corimp/bag2/decompress.h"

#include <lz4frame.h>
#include <zstd.h>

#include <fstream>
#include <memory>

#include "corimp/data/error.h"

namespace corimp::bag2 {
namespace {

// Neither format expands beyond these ratios (zstd's densest block: 128 KiB from a 3-byte RLE block
// header; lz4: 255 bytes per byte), so a larger claimed size is a corrupted header, not a buffer to allocate.
constexpr std::uint64_t kMaxZstdRatio = 1u << 16;
constexpr std::uint64_t kMaxLz4Ratio = 255;

void zstd(const std::uint8_t* data, std::uint64_t size, std::uint64_t expected, std::vector<std::uint8_t>& out) {
  const unsigned long long content = ZSTD_getFrameContentSize(data, size);
  if (content == ZSTD_CONTENTSIZE_ERROR) throw Error("not a zstd frame");
  if (content != ZSTD_CONTENTSIZE_UNKNOWN && content != expected)
    throw Error("zstd frame of " + std::to_string(content) + " bytes, the chunk says " + std::to_string(expected));
  if (expected > kMaxZstdRatio * size + 65536) throw Error("claims an impossible uncompressed size");
  out.resize(expected);
  const size_t got = ZSTD_decompress(out.data(), expected, data, size);
  if (ZSTD_isError(got)) throw Error(std::string("zstd: ") + ZSTD_getErrorName(got));
  if (got != expected) throw Error("zstd gave " + std::to_string(got) + " bytes, expected " + std::to_string(expected));
}

void lz4(const std::uint8_t* data, std::uint64_t size, std::uint64_t expected, std::vector<std::uint8_t>& out) {
  if (expected > kMaxLz4Ratio * size + 65536) throw Error("claims an impossible uncompressed size");
  LZ4F_dctx* raw = nullptr;
  if (LZ4F_isError(LZ4F_createDecompressionContext(&raw, LZ4F_VERSION))) throw Error("lz4: no decompression context");
  const std::unique_ptr<LZ4F_dctx, decltype(&LZ4F_freeDecompressionContext)> context(raw,
                                                                                     LZ4F_freeDecompressionContext);
  out.resize(expected);
  std::uint64_t in_at = 0, out_at = 0;
  size_t hint = 1;
  while (in_at < size && hint != 0) {
    size_t in_size = size - in_at, out_size = expected - out_at;
    hint = LZ4F_decompress(context.get(), out.data() + out_at, &out_size, data + in_at, &in_size, nullptr);
    if (LZ4F_isError(hint)) throw Error(std::string("lz4: ") + LZ4F_getErrorName(hint));
    in_at += in_size;
    out_at += out_size;
    if (in_size == 0 && out_size == 0) break;  // output full, yet the frame goes on
  }
  if (hint != 0 || out_at != expected)
    throw Error("lz4 frame gave " + std::to_string(out_at) + " bytes, expected " + std::to_string(expected));
}

}  // namespace

std::uint64_t zstdContentSize(const std::uint8_t* data, std::uint64_t size) {
  const unsigned long long content = ZSTD_getFrameContentSize(data, size);
  if (content == ZSTD_CONTENTSIZE_ERROR) throw Error("not a zstd frame");
  if (content == ZSTD_CONTENTSIZE_UNKNOWN) throw Error("a zstd frame that does not say its size");
  return content;
}

void decompressZstdFile(const std::string& from, const std::string& to) {
  std::ifstream in(from, std::ios::binary);
  std::ofstream out(to, std::ios::binary | std::ios::trunc);
  if (!in) throw Error(from + ": cannot read");
  if (!out) throw Error(to + ": cannot write the decompressed copy of " + from);
  const std::unique_ptr<ZSTD_DStream, decltype(&ZSTD_freeDStream)> stream(ZSTD_createDStream(), ZSTD_freeDStream);
  std::vector<char> input(ZSTD_DStreamInSize()), output(ZSTD_DStreamOutSize());
  size_t pending = 0;  // 0 once a frame is complete
  bool any = false;
  while (in.read(input.data(), static_cast<std::streamsize>(input.size())) || in.gcount() > 0) {
    ZSTD_inBuffer chunk{input.data(), static_cast<size_t>(in.gcount()), 0};
    any = true;
    while (chunk.pos < chunk.size) {
      ZSTD_outBuffer buffer{output.data(), output.size(), 0};
      pending = ZSTD_decompressStream(stream.get(), &buffer, &chunk);
      if (ZSTD_isError(pending)) throw Error(from + ": zstd: " + ZSTD_getErrorName(pending));
      out.write(output.data(), static_cast<std::streamsize>(buffer.pos));
    }
  }
  if (!any || pending != 0) throw Error(from + ": the zstd file ends inside a frame (truncated?)");
  if (!out.flush()) throw Error(to + ": cannot write the decompressed copy of " + from);
}

void decompress(const std::string& compression, const std::uint8_t* data, std::uint64_t size, std::uint64_t expected,
                std::vector<std::uint8_t>& out) {
  if (compression == "zstd") return zstd(data, size, expected, out);
  if (compression == "lz4") return lz4(data, size, expected, out);
  throw Error("compression '" + compression + "', expected zstd, lz4 or none");
}

}  // namespace corimp::bag2
