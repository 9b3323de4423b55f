#include "corimp/rl/state_normalizer.h"

#include "corimp/data/error.h"

namespace corimp {

StateNormalizer StateNormalizer::fit(const MatrixF& states, float epsilon) {
  if (states.rows() == 0) throw Error("StateNormalizer::fit: no states");
  StateNormalizer normalizer;
  const Eigen::RowVectorXd mean = states.cast<double>().colwise().mean();
  const Eigen::RowVectorXd variance =
      (states.cast<double>().rowwise() - mean).array().square().colwise().mean().matrix();
  normalizer.mean = mean.cast<float>();
  normalizer.std = (variance.array().sqrt() + epsilon).matrix().cast<float>();
  return normalizer;
}

void StateNormalizer::apply(Eigen::Ref<MatrixF> states) const {
  if (empty()) return;
  states = ((states.rowwise() - mean).array().rowwise() / std.array()).matrix();
}

void StateNormalizer::apply(const VectorF& state, VectorF& out) const {
  if (empty()) {
    out = state;
    return;
  }
  out = ((state.transpose() - mean).array() / std.array()).matrix().transpose();
}

void StateNormalizer::save(ModelState& state) const {
  if (empty()) return;
  state.arrays["state_mean"] = mean;
  state.arrays["state_std"] = std;
}

StateNormalizer StateNormalizer::load(const ModelState& state) {
  StateNormalizer normalizer;
  if (state.arrays.count("state_mean") == 0) return normalizer;
  normalizer.mean = state.array("state_mean");
  normalizer.std = state.array("state_std");
  if (normalizer.mean.size() != normalizer.std.size()) {
    throw Error("model: 'state_mean' and 'state_std' differ in size");
  }
  return normalizer;
}

}  // namespace corimp
