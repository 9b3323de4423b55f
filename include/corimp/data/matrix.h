#pragma once
// Row-major Eigen types shared by every layer: a batch is one row per sample, as in HDF5 and PyTorch.

#include <Eigen/Core>
#include <cstdint>

namespace corimp {

using MatrixF = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using VectorF = Eigen::Matrix<float, Eigen::Dynamic, 1>;
using RowVectorF = Eigen::Matrix<float, 1, Eigen::Dynamic>;
using MatrixD = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using VectorD = Eigen::Matrix<double, Eigen::Dynamic, 1>;

/// \brief Per-entry observation mask of an action matrix: 1 = observed, 0 = missing.
using ActionMask = Eigen::Matrix<std::uint8_t, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

/// \brief Per-row flags (terminals, timeouts), stored as bool in HDF5.
using FlagVector = Eigen::Matrix<std::uint8_t, Eigen::Dynamic, 1>;

}  // namespace corimp
