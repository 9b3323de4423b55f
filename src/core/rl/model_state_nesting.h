#pragma once
// Private to rl/: one model's state stored under a prefix inside another (a checkpoint holds the
// actor's policy-file state under "actor/").

#include <string>

#include "corimp/data/model_file.h"

namespace corimp {

/// Copies every array and attribute of `part` into `into` with `prefix` prepended to the name.
inline void nestState(ModelState& into, const ModelState& part, const std::string& prefix) {
  for (const auto& [name, array] : part.arrays) into.arrays[prefix + name] = array;
  for (const auto& [name, value] : part.attributes) into.attributes[prefix + name] = value;
}

/// The arrays and attributes of `state` whose names start with `prefix`, with the prefix removed.
inline ModelState extractState(const ModelState& state, const std::string& prefix) {
  ModelState part;
  for (const auto& [name, array] : state.arrays) {
    if (name.compare(0, prefix.size(), prefix) == 0) part.arrays[name.substr(prefix.size())] = array;
  }
  for (const auto& [name, value] : state.attributes) {
    if (name.compare(0, prefix.size(), prefix) == 0) part.attributes[name.substr(prefix.size())] = value;
  }
  return part;
}

}  // namespace corimp
