#pragma once
// Small text helpers for messages and metadata attributes.

#include <string>
#include <vector>

namespace corimp {

/// The items with `separator` between them: "a,b,c" for names in messages and HDF5 attributes.
inline std::string joined(const std::vector<std::string>& items, const std::string& separator = ",") {
  std::string text;
  for (const std::string& item : items) text += (text.empty() ? "" : separator) + item;
  return text;
}

}  // namespace corimp
