#include "corimp/nn/loss.h"

#include <cmath>

#include "corimp/data/error.h"

namespace corimp::nn {
namespace {

void checkSameShape(const char* loss, const ConstMatrixRef& prediction, const ConstMatrixRef& other,
                    const char* otherName) {
  if (prediction.rows() != other.rows() || prediction.cols() != other.cols()) {
    throw Error(std::string(loss) + ": prediction is " + std::to_string(prediction.rows()) + "x" +
                std::to_string(prediction.cols()) + " but " + otherName + " is " + std::to_string(other.rows()) + "x" +
                std::to_string(other.cols()));
  }
}

float meanOf(double sum, Eigen::Index count) { return count == 0 ? 0.0f : static_cast<float>(sum / count); }

long entriesIn(const Eigen::Ref<const ActionMask>& loss, Eigen::Index cols) {
  long count = 0;
  for (Eigen::Index i = 0; i < loss.rows(); ++i)
    for (Eigen::Index j = 0; j < cols; ++j) count += loss(i, j) != 0;
  return count;
}

}  // namespace

float huberLoss(const ConstMatrixRef& prediction, const ConstMatrixRef& target, float delta) {
  checkSameShape("huberLoss", prediction, target, "target");
  const auto difference = (prediction - target).array();
  const auto size = difference.abs();
  const auto perEntry = (size <= delta).select(0.5f * difference.square(), delta * (size - 0.5f * delta));
  return meanOf(perEntry.cast<double>().sum(), prediction.size());
}

float huberLoss(const ConstMatrixRef& prediction, const ConstMatrixRef& target, float delta, MatrixRef gradient) {
  checkSameShape("huberLoss", prediction, gradient, "gradient");
  const float scale = 1.0f / static_cast<float>(prediction.size());
  gradient = ((prediction - target).array().cwiseMax(-delta).cwiseMin(delta) * scale).matrix();
  return huberLoss(prediction, target, delta);
}

float mseLoss(const ConstMatrixRef& prediction, const ConstMatrixRef& target) {
  checkSameShape("mseLoss", prediction, target, "target");
  return meanOf((prediction - target).array().square().cast<double>().sum(), prediction.size());
}

float mseLoss(const ConstMatrixRef& prediction, const ConstMatrixRef& target, MatrixRef gradient) {
  checkSameShape("mseLoss", prediction, gradient, "gradient");
  const float scale = 2.0f / static_cast<float>(prediction.size());
  gradient = (prediction - target) * scale;
  return mseLoss(prediction, target);
}

double maskedHuberLoss(const ConstMatrixRef& prediction, const ConstMatrixRef& target,
                       const Eigen::Ref<const ActionMask>& loss, float delta, MatrixRef* gradient) {
  const Eigen::Index cols = target.cols();
  const long counted = entriesIn(loss, cols);
  const float scale = counted > 0 ? 1.0f / static_cast<float>(counted) : 0.0f;
  double sum = 0;
  for (Eigen::Index i = 0; i < target.rows(); ++i)
    for (Eigen::Index j = 0; j < cols; ++j) {
      float g = 0.0f;
      if (loss(i, j)) {
        const float d = prediction(i, j) - target(i, j);
        const float a = std::abs(d);
        sum += a <= delta ? 0.5 * d * d : delta * (a - 0.5 * delta);
        g = (a <= delta ? d : (d > 0 ? delta : -delta)) * scale;
      }
      if (gradient) (*gradient)(i, j) = g;
    }
  return counted > 0 ? sum / counted : 0.0;
}

double maskedGaussianNll(const ConstMatrixRef& logVariance, const ConstMatrixRef& residual,
                         const Eigen::Ref<const ActionMask>& loss, MatrixRef* gradient) {
  const Eigen::Index cols = residual.cols();
  const long counted = entriesIn(loss, cols);
  const float scale = counted > 0 ? 1.0f / static_cast<float>(counted) : 0.0f;
  double sum = 0;
  for (Eigen::Index i = 0; i < residual.rows(); ++i)
    for (Eigen::Index j = 0; j < cols; ++j) {
      float g = 0.0f;
      if (loss(i, j)) {
        const float raw = logVariance(i, j);
        const float s = boundedLogVariance(raw);
        const float standardisedSquare = residual(i, j) * residual(i, j) * std::exp(-s);
        sum += 0.5 * (s + standardisedSquare);
        if (raw == s) g = 0.5f * (1.0f - standardisedSquare) * scale;
      }
      if (gradient) (*gradient)(i, j) = g;
    }
  return counted > 0 ? sum / counted : 0.0;
}

}  // namespace corimp::nn
