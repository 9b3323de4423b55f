#pragma once
// The binary array format the PyTorch cross-checks (check_nn_torch.py, check_rl_torch.py) exchange
// with their C++ halves: uint32 count, then per array: uint32 name length, name, uint32 rows,
// uint32 cols, rows*cols float32 row-major. Little-endian, as on every machine this runs on.

#include <cstdint>
#include <fstream>
#include <map>
#include <string>

#include "corimp/data/error.h"
#include "corimp/data/matrix.h"

namespace corimp::test {

using Arrays = std::map<std::string, MatrixF>;

inline std::uint32_t readWord(std::istream& in) {
  std::uint32_t word = 0;
  in.read(reinterpret_cast<char*>(&word), sizeof word);
  return word;
}

inline Arrays readArrays(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path + ": cannot open");
  Arrays arrays;
  const std::uint32_t count = readWord(in);
  for (std::uint32_t i = 0; i < count; ++i) {
    std::string name(readWord(in), '\0');
    in.read(name.data(), static_cast<std::streamsize>(name.size()));
    const std::uint32_t rows = readWord(in), cols = readWord(in);
    MatrixF values(rows, cols);
    in.read(reinterpret_cast<char*>(values.data()), static_cast<std::streamsize>(values.size() * sizeof(float)));
    arrays[name] = values;
  }
  if (!in) throw Error(path + ": truncated");
  return arrays;
}

inline void writeArrays(const std::string& path, const Arrays& arrays) {
  std::ofstream out(path, std::ios::binary);
  auto word = [&](std::uint32_t value) { out.write(reinterpret_cast<const char*>(&value), sizeof value); };
  word(static_cast<std::uint32_t>(arrays.size()));
  for (const auto& [name, values] : arrays) {
    word(static_cast<std::uint32_t>(name.size()));
    out.write(name.data(), static_cast<std::streamsize>(name.size()));
    word(static_cast<std::uint32_t>(values.rows()));
    word(static_cast<std::uint32_t>(values.cols()));
    out.write(reinterpret_cast<const char*>(values.data()),
              static_cast<std::streamsize>(values.size() * sizeof(float)));
  }
  if (!out) throw Error(path + ": cannot write");
}

}  // namespace corimp::test
