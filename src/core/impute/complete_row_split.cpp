#include "corimp/impute/complete_row_split.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "corimp/data/error.h"

namespace corimp {

CompleteRowSplit splitCompleteRows(const std::string& method, const ActionMask& mask, std::mt19937_64& rng) {
  std::vector<Eigen::Index> complete;
  for (Eigen::Index i = 0; i < mask.rows(); ++i)
    if ((mask.row(i).array() != 0).all()) complete.push_back(i);
  if (complete.empty()) throw Error(method + ": the data has no complete row (every dim observed) to train on");
  if (complete.size() < 7)
    throw Error(method + ": " + std::to_string(complete.size()) +
                " complete rows are too few for a 70/15/15 split (need at least 7)");
  const std::array<double, 3> fractions = {0.70, 0.15, 0.15};
  std::array<std::size_t, 3> sizes{};
  std::size_t assigned = 0;
  for (int k = 0; k < 3; ++k) assigned += sizes[k] = static_cast<std::size_t>(std::floor(complete.size() * fractions[k]));
  for (std::size_t k = 0; assigned < complete.size(); ++k, ++assigned) ++sizes[k % 3];
  std::shuffle(complete.begin(), complete.end(), rng);
  CompleteRowSplit split;
  const auto first = complete.begin();
  split.train.assign(first, first + sizes[0]);
  split.validation.assign(first + sizes[0], first + sizes[0] + sizes[1]);
  split.test.assign(first + sizes[0] + sizes[1], complete.end());
  return split;
}

}  // namespace corimp
