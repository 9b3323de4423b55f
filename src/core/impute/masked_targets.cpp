#include "masked_targets.h"

#include <algorithm>
#include <cmath>
#include <map>

namespace corimp {
namespace {

using Index = Eigen::Index;

double uniform(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

}  // namespace

MaskSampler::MaskSampler(const ActionMask& mask) {
  std::map<std::vector<std::uint8_t>, long> counts;
  for (Index i = 0; i < mask.rows(); ++i) {
    if ((mask.row(i).array() != 0).all()) continue;
    ++counts[std::vector<std::uint8_t>(mask.row(i).data(), mask.row(i).data() + mask.cols())];
  }
  double total = 0;
  for (const auto& [pattern, count] : counts) {
    patterns_.push_back(pattern);
    cumulative_.push_back(total += static_cast<double>(count));
  }
  for (double& c : cumulative_) c /= total;
}

const std::uint8_t* MaskSampler::draw(std::mt19937_64& rng) const {
  const double u = uniform(rng);
  const auto it = std::upper_bound(cumulative_.begin(), cumulative_.end(), u);
  return patterns_[std::min<std::size_t>(it - cumulative_.begin(), patterns_.size() - 1)].data();
}

void TrainingMasks::draw(const std::uint8_t* observed, std::mt19937_64& rng, std::uint8_t* input, std::uint8_t* loss,
                         bool heldOut) const {
  if (!partialRows_) {  // a complete row: the drawn missing set is both what is hidden and what is asked
    const std::uint8_t* m = sampler_.draw(rng);
    for (Index j = 0; j < actionDim_; ++j) {
      input[j] = m[j];
      loss[j] = m[j] ? 0 : 1;
    }
    return;
  }
  const bool dataPattern = heldOut || (rng() >> 63) != 0;
  const std::uint8_t* m = dataPattern ? sampler_.draw(rng) : nullptr;
  for (Index j = 0; j < actionDim_; ++j) {
    const bool shown = dataPattern ? m[j] != 0 : (rng() >> 63) != 0;
    input[j] = observed[j] && shown ? 1 : 0;
    loss[j] = observed[j] && !shown ? 1 : 0;
  }
}

}  // namespace corimp
