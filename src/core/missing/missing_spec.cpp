#include "corimp/missing/missing_spec.h"

#include <algorithm>
#include <nlohmann/json.hpp>
#include <random>
#include <set>

#include "corimp/data/error.h"

namespace corimp {

MissingPattern parseMissingPattern(const std::string& text) {
  if (text == "block") return MissingPattern::Block;
  if (text == "entry") return MissingPattern::Entry;
  if (text == "burst") return MissingPattern::Burst;
  throw Error("--pattern: '" + text + "' is not one of block, entry, burst");
}

std::string toString(MissingPattern pattern) {
  switch (pattern) {
    case MissingPattern::Block:
      return "block";
    case MissingPattern::Entry:
      return "entry";
    case MissingPattern::Burst:
      return "burst";
  }
  return "unknown";
}

void MissingSpec::validate(int action_dim) const {
  if (!(rate >= 0.0 && rate <= 1.0)) throw Error("missing rate " + std::to_string(rate) + " is not in [0, 1]");
  if (dim_list.empty()) {
    if (dim_count < 1 || dim_count > action_dim)
      throw Error("missing dims: asked for " + std::to_string(dim_count) + " of " + std::to_string(action_dim) +
                  " action dims; give 1.." + std::to_string(action_dim) + " or a dim list");
  } else {
    std::set<int> seen;
    for (int dim : dim_list) {
      if (dim < 0 || dim >= action_dim)
        throw Error("missing dim " + std::to_string(dim) + " is out of range 0.." + std::to_string(action_dim - 1));
      if (!seen.insert(dim).second) throw Error("missing dim " + std::to_string(dim) + " is listed twice");
    }
  }
  if (pattern == MissingPattern::Burst && !(mean_burst >= 1.0))
    throw Error("mean burst length " + std::to_string(mean_burst) + " must be at least 1 row");
  // A drop-out of mean length L recurring `rate` of the time needs observed runs of at least one row.
  if (pattern == MissingPattern::Burst && rate < 1.0 && rate / (mean_burst * (1.0 - rate)) > 1.0)
    throw Error("burst: a missing rate of " + std::to_string(rate) + " needs a mean burst of at least " +
                std::to_string(rate / (1.0 - rate)) + " rows");
}

std::vector<int> MissingSpec::chosenDims(int action_dim) const {
  validate(action_dim);
  std::vector<int> dims = dim_list;
  if (dims.empty()) {
    // Partial Fisher-Yates: the first c of a seeded shuffle. A stream separate from the mask's.
    std::mt19937_64 rng(seed ^ 0x9e3779b97f4a7c15ull);
    std::vector<int> all(action_dim);
    for (int j = 0; j < action_dim; ++j) all[j] = j;
    for (int k = 0; k < dim_count; ++k) {
      const int pick = k + static_cast<int>(rng() % static_cast<std::uint64_t>(action_dim - k));
      std::swap(all[k], all[pick]);
    }
    dims.assign(all.begin(), all.begin() + dim_count);
  }
  std::sort(dims.begin(), dims.end());
  return dims;
}

std::string MissingSpec::toJson(int action_dim) const {
  nlohmann::json json = {
      {"pattern", toString(pattern)}, {"dims", chosenDims(action_dim)}, {"rate", rate}, {"seed", seed}};
  if (dim_list.empty()) json["dim_count"] = dim_count;
  if (pattern == MissingPattern::Burst) json["mean_burst"] = mean_burst;
  return json.dump();
}

}  // namespace corimp
