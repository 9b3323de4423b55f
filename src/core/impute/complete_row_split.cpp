#include "corimp/impute/complete_row_split.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "corimp/data/error.h"

namespace corimp {

namespace {

/// Shuffles `rows` and splits them 70/15/15 like torch.utils.data.random_split.
/// `none` and `few` say what the rows are, for the errors when there are none or too few.
CompleteRowSplit splitRows(const std::string& method, const char* none, const char* few, std::vector<Eigen::Index> rows,
                           std::mt19937_64& rng) {
  if (rows.empty()) throw Error(method + ": the data has no " + none + " to train on");
  if (rows.size() < 7)
    throw Error(method + ": " + std::to_string(rows.size()) + " " + few +
                " are too few for a 70/15/15 split (need at least 7)");
  const std::array<double, 3> fractions = {0.70, 0.15, 0.15};
  std::array<std::size_t, 3> sizes{};
  std::size_t assigned = 0;
  for (int k = 0; k < 3; ++k) assigned += sizes[k] = static_cast<std::size_t>(std::floor(rows.size() * fractions[k]));
  for (std::size_t k = 0; assigned < rows.size(); ++k, ++assigned) ++sizes[k % 3];
  std::shuffle(rows.begin(), rows.end(), rng);
  CompleteRowSplit split;
  const auto first = rows.begin();
  split.train.assign(first, first + sizes[0]);
  split.validation.assign(first + sizes[0], first + sizes[0] + sizes[1]);
  split.test.assign(first + sizes[0] + sizes[1], rows.end());
  return split;
}

}  // namespace

CompleteRowSplit splitCompleteRows(const std::string& method, const ActionMask& mask, std::mt19937_64& rng) {
  std::vector<Eigen::Index> complete;
  for (Eigen::Index i = 0; i < mask.rows(); ++i)
    if ((mask.row(i).array() != 0).all()) complete.push_back(i);
  return splitRows(method, "complete row (every dim observed)", "complete rows", std::move(complete), rng);
}

CompleteRowSplit splitObservedRows(const std::string& method, const ActionMask& mask, std::mt19937_64& rng) {
  std::vector<Eigen::Index> observed;
  for (Eigen::Index i = 0; i < mask.rows(); ++i)
    if ((mask.row(i).array() != 0).any()) observed.push_back(i);
  return splitRows(method, "row with an observed entry", "rows with an observed entry", std::move(observed), rng);
}

}  // namespace corimp
