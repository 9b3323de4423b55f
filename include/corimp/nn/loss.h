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

/// Masked losses: what a learned imputer is asked to predict is a subset of the entries (those a training
/// mask hid), so only the entries where `loss` is 1 count and the mean is over them.

/// Huber(delta) of d = prediction - target averaged over the entries where `loss` is 1:
///   L = (1/|M|) sum_{(i,j) in M} [ 0.5 d^2 if |d| <= delta, else delta (|d| - 0.5 delta) ];
/// writes dL/dPrediction (0 elsewhere) into `gradient` when it is non-null. `prediction` may be wider than
/// `target`: only its first columns count.
double maskedHuberLoss(const ConstMatrixRef& prediction, const ConstMatrixRef& target,
                       const Eigen::Ref<const ActionMask>& loss, float delta, MatrixRef* gradient);

/// log-variance bounds of a variance network: sigma from 4.5e-5 to 7.4 (in the targets' units), so exp() never
/// overflows; the gradient passes only inside them, as torch.clamp's does.
constexpr float kMinLogVariance = -20.0f, kMaxLogVariance = 4.0f;
inline float boundedLogVariance(float raw) {
  return raw < kMinLogVariance ? kMinLogVariance : raw > kMaxLogVariance ? kMaxLogVariance : raw;
}

/// The Gaussian negative log-likelihood of residuals r under log-variances s = boundedLogVariance(`logVariance`),
/// averaged over the entries where `loss` is 1 (the constant 0.5 log 2 pi left out):
///   L = (1/|M|) sum_{(i,j) in M} 0.5 (s + r^2 e^-s),   dL/ds = 0.5 (1 - r^2 e^-s) / |M|;
/// writes dL/dLogVariance (0 elsewhere, and outside the bounds) into `gradient` when it is non-null.
double maskedGaussianNll(const ConstMatrixRef& logVariance, const ConstMatrixRef& residual,
                         const Eigen::Ref<const ActionMask>& loss, MatrixRef* gradient);

}  // namespace corimp::nn
