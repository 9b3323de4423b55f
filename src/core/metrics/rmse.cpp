#include "corimp/metrics/rmse.h"

#include <cmath>
#include <limits>

#include "corimp/data/error.h"

namespace corimp {

RmseReport missingRmse(const MatrixF& imputed, const MatrixF& truth, const ActionMask& mask,
                       const ActionMask& truthObserved) {
  if (imputed.rows() != truth.rows() || imputed.cols() != truth.cols())
    throw Error("rmse: imputed actions are " + std::to_string(imputed.rows()) + " x " + std::to_string(imputed.cols()) +
                ", ground truth is " + std::to_string(truth.rows()) + " x " + std::to_string(truth.cols()));
  if (mask.rows() != imputed.rows() || mask.cols() != imputed.cols())
    throw Error("rmse: mask shape does not match the actions");
  const bool allKnown = truthObserved.size() == 0;
  if (!allKnown && (truthObserved.rows() != truth.rows() || truthObserved.cols() != truth.cols()))
    throw Error("rmse: the truth's mask shape does not match its actions");
  const Eigen::Index dims = imputed.cols();
  std::vector<double> squared(dims, 0.0);
  RmseReport report;
  report.missing.assign(dims, 0);
  for (Eigen::Index i = 0; i < imputed.rows(); ++i)
    for (Eigen::Index j = 0; j < dims; ++j)
      if (!mask(i, j)) {
        if (!allKnown && !truthObserved(i, j)) {
          ++report.unknown_truth;
          continue;
        }
        const double error = static_cast<double>(imputed(i, j)) - truth(i, j);
        squared[j] += error * error;
        ++report.missing[j];
      }
  double total = 0.0;
  long count = 0;
  report.per_dim.resize(dims);
  for (Eigen::Index j = 0; j < dims; ++j) {
    report.per_dim[j] =
        report.missing[j] > 0 ? std::sqrt(squared[j] / report.missing[j]) : std::numeric_limits<double>::quiet_NaN();
    total += squared[j];
    count += report.missing[j];
  }
  report.overall = count > 0 ? std::sqrt(total / count) : 0.0;
  return report;
}

}  // namespace corimp
