#include "corimp/missing/mask_generator.h"

#include <random>

namespace corimp {

namespace {

/// Uniform [0, 1) from 53 random bits: the same numbers on every platform, unlike std distributions.
double uniform(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

}  // namespace

ActionMask generateMask(const MissingSpec& spec, Eigen::Index rows, int action_dim) {
  const std::vector<int> dims = spec.chosenDims(action_dim);
  ActionMask mask = ActionMask::Ones(rows, action_dim);
  std::mt19937_64 rng(spec.seed);
  switch (spec.pattern) {
    case MissingPattern::Block:
      for (Eigen::Index i = 0; i < rows; ++i)
        if (uniform(rng) < spec.rate)
          for (int dim : dims) mask(i, dim) = 0;
      break;
    case MissingPattern::Entry:
      for (Eigen::Index i = 0; i < rows; ++i)
        for (int dim : dims)
          if (uniform(rng) < spec.rate) mask(i, dim) = 0;
      break;
    case MissingPattern::Burst: {
      // Two-state (Gilbert) channel per dim: a drop-out ends with probability 1/L per row, and one starts
      // with probability q chosen so the long-run missing fraction is `rate`; start in the stationary state.
      const double end = 1.0 / spec.mean_burst;
      const double start = spec.rate >= 1.0 ? 1.0 : spec.rate * end / (1.0 - spec.rate);
      for (int dim : dims) {
        bool missing = uniform(rng) < spec.rate;
        for (Eigen::Index i = 0; i < rows; ++i) {
          if (missing) mask(i, dim) = 0;
          missing = missing ? uniform(rng) >= end || spec.rate >= 1.0 : uniform(rng) < start;
        }
      }
      break;
    }
  }
  return mask;
}

void applyMissing(Transitions& data, const MissingSpec& spec) {
  const int action_dim = static_cast<int>(data.actionDim());
  const ActionMask dropped = generateMask(spec, data.rows(), action_dim);
  data.action_mask = data.action_mask.cwiseMin(dropped);
  data.actions = (data.action_mask.array() == 0).select(0.0f, data.actions);
  data.metadata.erase("imputed_by");  // every missing entry is 0.0 again, estimates included
  data.metadata["missing_spec"] = spec.toJson(action_dim);
}

}  // namespace corimp
