#pragma once
// The optimiser of every network here, with torch.optim.Adam's exact update so results compare.

#include <cstdint>
#include <string>
#include <vector>

#include "corimp/data/model_file.h"
#include "corimp/nn/parameter.h"

namespace corimp::nn {

/// \brief Adam hyper-parameters; defaults are torch.optim.Adam's.
struct AdamOptions {
  float learning_rate = 1e-3f;
  float beta1 = 0.9f;
  float beta2 = 0.999f;
  float epsilon = 1e-8f;      ///< added after the square root, as PyTorch does
  float weight_decay = 0.0f;  ///< L2 term added to the gradient (not AdamW's decoupled decay)
};

/// \brief Adam with bias correction, stepping a fixed set of parameters from their `grad`.
class Adam {
 public:
  /// The parameters must outlive the optimiser; moment buffers are allocated here, once.
  Adam(std::vector<Parameter*> parameters, AdamOptions options = {});

  /// One update from the current gradients.
  void step();

  std::int64_t steps() const { return steps_; }
  const AdamOptions& options() const { return options_; }
  void setLearningRate(float learningRate) { options_.learning_rate = learningRate; }

  /// Adds the moments ("<prefix>m<i>", "<prefix>v<i>") and the step count ("<prefix>steps"), so a
  /// resumed run continues with the same update.
  void saveState(ModelState& state, const std::string& prefix) const;
  /// Reads what saveState wrote; throws Error naming the array if absent or of another shape.
  void loadState(const ModelState& state, const std::string& prefix);

 private:
  std::vector<Parameter*> parameters_;
  std::vector<MatrixF> firstMoments_;
  std::vector<MatrixF> secondMoments_;
  AdamOptions options_;
  std::int64_t steps_ = 0;
};

}  // namespace corimp::nn
