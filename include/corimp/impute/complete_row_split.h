#pragma once
// The paper's training data for learned imputers: the complete rows, split at random 70/15/15 (or, for
// corimp_ctx trained on partial rows, every row with an observed entry).

#include <random>
#include <string>
#include <vector>

#include "corimp/data/matrix.h"

namespace corimp {

/// \brief Row indices of the complete rows (every action dim observed), split train/validation/test.
struct CompleteRowSplit {
  std::vector<Eigen::Index> train, validation, test;
};

/// Shuffles the complete rows of `mask` with `rng` and splits them 70/15/15 like
/// torch.utils.data.random_split (floors, remainder dealt round-robin). Throws Error naming `method`
/// if there are fewer than 7 complete rows (the validation and test splits would be empty).
CompleteRowSplit splitCompleteRows(const std::string& method, const ActionMask& mask, std::mt19937_64& rng);

/// The same split of every row with at least one observed entry (partial rows train too).
CompleteRowSplit splitObservedRows(const std::string& method, const ActionMask& mask, std::mt19937_64& rng);

}  // namespace corimp
