#include "corimp/nn/loss.h"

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

}  // namespace corimp::nn
