#pragma once
// Whether an imputer's standard deviations mean what they say, over the entries that were missing:
// how many true values fall within 1 and 2 sigma, and whether the entries it is surest of are the
// ones it gets right.

#include "corimp/data/matrix.h"

namespace corimp {

/// \brief How well `std` describes the error of the imputed entries (mask 0).
struct CalibrationReport {
  long entries = 0;                 ///< missing entries measured
  double within_1std = 0.0;         ///< share with |imputed - truth| <= sigma (a calibrated Gaussian: 0.683)
  double within_2std = 0.0;         ///< share with |imputed - truth| <= 2 sigma (0.954)
  double rmse_most_certain = 0.0;   ///< RMSE of the 10% of entries with the smallest sigma
  double rmse_least_certain = 0.0;  ///< RMSE of the 10% with the largest sigma
  double mean_std = 0.0;            ///< mean sigma over the entries
};

/// Calibration of `std` for `imputed` against `truth` over the entries where `mask` is 0; all four
/// must have the same shape (throws Error otherwise). Ties in sigma are broken by position.
CalibrationReport missingCalibration(const MatrixF& imputed, const MatrixF& truth, const ActionMask& mask,
                                     const MatrixF& std);

}  // namespace corimp
