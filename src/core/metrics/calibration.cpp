#include "corimp/metrics/calibration.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "corimp/data/error.h"

namespace corimp {
namespace {

double rmseOf(const std::vector<std::pair<float, double>>& entries, std::size_t begin, std::size_t end) {
  double sum = 0;
  for (std::size_t k = begin; k < end; ++k) sum += entries[k].second * entries[k].second;
  return end > begin ? std::sqrt(sum / static_cast<double>(end - begin)) : 0.0;
}

}  // namespace

CalibrationReport missingCalibration(const MatrixF& imputed, const MatrixF& truth, const ActionMask& mask,
                                     const MatrixF& std) {
  const auto sameShape = [&](Eigen::Index rows, Eigen::Index cols) {
    return rows == imputed.rows() && cols == imputed.cols();
  };
  if (!sameShape(truth.rows(), truth.cols()) || !sameShape(mask.rows(), mask.cols()) ||
      !sameShape(std.rows(), std.cols()))
    throw Error("calibration: imputed, truth, mask and std must have the same shape");
  std::vector<std::pair<float, double>> entries;  // (sigma, error)
  CalibrationReport report;
  long within1 = 0, within2 = 0;
  double stdSum = 0;
  for (Eigen::Index i = 0; i < imputed.rows(); ++i)
    for (Eigen::Index j = 0; j < imputed.cols(); ++j) {
      if (mask(i, j)) continue;
      const double error = static_cast<double>(imputed(i, j)) - truth(i, j);
      const double sigma = std(i, j);
      within1 += std::abs(error) <= sigma;
      within2 += std::abs(error) <= 2 * sigma;
      stdSum += sigma;
      entries.emplace_back(std(i, j), error);
    }
  report.entries = static_cast<long>(entries.size());
  if (entries.empty()) return report;
  const double n = static_cast<double>(entries.size());
  report.within_1std = within1 / n;
  report.within_2std = within2 / n;
  report.mean_std = stdSum / n;
  std::stable_sort(entries.begin(), entries.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  const std::size_t tenth = std::max<std::size_t>(1, entries.size() / 10);
  report.rmse_most_certain = rmseOf(entries, 0, tenth);
  report.rmse_least_certain = rmseOf(entries, entries.size() - tenth, entries.size());
  return report;
}

}  // namespace corimp
