#pragma once
// Distance correlation (Szekely, Rizzo & Bakirov 2007) between scalar variables, the paper's Fig. 5.
// Exact V-statistic, computed in O(n log n) per pair (Huo & Szekely 2016) so 1M rows take seconds.

#include "corimp/data/matrix.h"

namespace corimp {

/// R_n(x, y) in [0, 1] (the square root of dCor^2, as dcor.distance_correlation returns); 0 for a constant.
double distanceCorrelation(const VectorD& x, const VectorD& y);

/// The C x C matrix of R_n between the columns of `data` (ones on the diagonal of non-constant columns).
MatrixD distanceCorrelationMatrix(const MatrixF& data);

}  // namespace corimp
