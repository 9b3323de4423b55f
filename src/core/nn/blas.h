#pragma once
// Private to nn/: the OpenBLAS GEMM on Eigen row-major blocks, and growable scratch buffers.

#include <cblas.h>

#include "corimp/nn/layer.h"

namespace corimp::nn {

/// c = op(a) * op(b) + beta * c, where op transposes when asked; all operands row-major with
/// contiguous rows (Eigen::Ref of a MatrixF, a Map or a block of whole rows).
inline void gemm(const ConstMatrixRef& a, bool transposeA, const ConstMatrixRef& b, bool transposeB, MatrixRef c,
                 float beta = 0.0f) {
  const auto k = static_cast<blasint>(transposeA ? a.rows() : a.cols());
  cblas_sgemm(CblasRowMajor, transposeA ? CblasTrans : CblasNoTrans, transposeB ? CblasTrans : CblasNoTrans,
              static_cast<blasint>(c.rows()), static_cast<blasint>(c.cols()), k, 1.0f, a.data(),
              static_cast<blasint>(a.outerStride()), b.data(), static_cast<blasint>(b.outerStride()), beta, c.data(),
              static_cast<blasint>(c.outerStride()));
}

/// The first rows x cols entries of `buffer` as a matrix, growing `buffer` only when it is too small,
/// so that batches of varying size reuse one allocation.
inline Eigen::Map<MatrixF> scratch(MatrixF& buffer, Eigen::Index rows, Eigen::Index cols) {
  if (buffer.size() < rows * cols) buffer.resize(rows, cols);
  return Eigen::Map<MatrixF>(buffer.data(), rows, cols);
}

}  // namespace corimp::nn
