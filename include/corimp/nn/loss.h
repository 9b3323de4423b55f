#pragma once
// Regression losses with PyTorch's default mean reduction over every entry of the batch.

#include "corimp/nn/layer.h"

namespace corimp::nn {

/// mean over entries of 0.5 d^2 if |d| <= delta else delta (|d| - 0.5 delta), d = prediction - target
/// (torch.nn.HuberLoss); writes dLoss/dPrediction into `gradient`.
float huberLoss(const ConstMatrixRef& prediction, const ConstMatrixRef& target, float delta, MatrixRef gradient);
/// The Huber loss value alone (validation).
float huberLoss(const ConstMatrixRef& prediction, const ConstMatrixRef& target, float delta);

/// mean over entries of (prediction - target)^2 (torch.nn.MSELoss); writes dLoss/dPrediction.
float mseLoss(const ConstMatrixRef& prediction, const ConstMatrixRef& target, MatrixRef gradient);
/// The MSE value alone.
float mseLoss(const ConstMatrixRef& prediction, const ConstMatrixRef& target);

}  // namespace corimp::nn
