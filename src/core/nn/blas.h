#pragma once
// Private to nn/: GEMM on Eigen row-major blocks, and growable scratch buffers.

#include "corimp/nn/layer.h"
#include "corimp/nn/sgemm.h"

namespace corimp::nn {

/// c = op(a) * op(b) + beta * c, where op transposes when asked; all operands row-major with
/// contiguous rows (Eigen::Ref of a MatrixF, a Map or a block of whole rows).
inline void gemm(const ConstMatrixRef& a, bool transposeA, const ConstMatrixRef& b, bool transposeB, MatrixRef c,
                 float beta = 0.0f) {
  sgemm(transposeA, transposeB, c.rows(), c.cols(), transposeA ? a.rows() : a.cols(), a.data(), a.outerStride(),
        b.data(), b.outerStride(), beta, c.data(), c.outerStride());
}

/// The first rows x cols entries of `buffer` as a matrix, growing `buffer` only when it is too small,
/// so that batches of varying size reuse one allocation.
inline Eigen::Map<MatrixF> scratch(MatrixF& buffer, Eigen::Index rows, Eigen::Index cols) {
  if (buffer.size() < rows * cols) buffer.resize(rows, cols);
  return Eigen::Map<MatrixF>(buffer.data(), rows, cols);
}

}  // namespace corimp::nn
