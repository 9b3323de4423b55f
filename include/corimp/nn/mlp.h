#pragma once
// A sequential network with its own preallocated activation and gradient buffers, so a training
// step allocates nothing once the largest batch has been seen.

#include <cstdint>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "corimp/data/model_file.h"
#include "corimp/nn/layer.h"
#include "corimp/nn/linear.h"

namespace corimp::nn {

/// \brief Which gradients Mlp::backward computes.
enum class Gradients { Parameters, Input, ParametersAndInput };

/// \brief Layers applied in order, built fluently: Mlp(4, seed).linear(64).relu().linear(2).
///
/// A ReLU/Tanh added directly after a Linear is fused into it, and so is a dropout after a Linear+ReLU. Buffers grow to
/// the largest batch seen and are reused, so forward/backward do not allocate afterwards; gradient buffers exist only
/// once backward is used. Not thread-safe.
class Mlp {
 public:
  /// An empty network taking `inputDim` columns; `seed` drives weight init and dropout masks.
  Mlp(Eigen::Index inputDim, std::uint64_t seed);
  Mlp(Mlp&&) = default;
  Mlp& operator=(Mlp&&) = default;

  Mlp& linear(Eigen::Index outputDim);
  Mlp& relu();
  Mlp& tanh();
  Mlp& dropout(float probability);
  Mlp& clamp(float low, float high);

  Eigen::Index inputDim() const { return inputDim_; }
  Eigen::Index outputDim() const { return widths_.back(); }
  /// e.g. "Linear(4, 1024)+ReLU+Dropout(0.1) -> ... -> Clamp(-1, 1)"
  std::string describe() const;
  /// multiply-adds of one forward pass per row (the GEMM work)
  double multiplyAddsPerRow() const;

  /// Runs the batch (one row per sample); the result stays valid until the next forward.
  Eigen::Map<const MatrixF> forward(const ConstMatrixRef& input, Mode mode);

  /// Where the caller writes dLoss/dOutput for the last forward's batch before backward().
  Eigen::Map<MatrixF> outputGradient();
  /// Backpropagates outputGradient() (which it consumes as scratch).
  void backward(Gradients what = Gradients::Parameters);
  /// Copies `gradOutput` into outputGradient(), then backward(what).
  void backward(const ConstMatrixRef& gradOutput, Gradients what = Gradients::Parameters);
  /// dLoss/dInput of the last backward that asked for Gradients::Input or ParametersAndInput.
  Eigen::Map<const MatrixF> inputGradient() const;

  /// Every trainable parameter, layer by layer (weight, then bias).
  const std::vector<Parameter*>& parameters() const { return parameters_; }
  /// this <- source; throws Error if the parameter shapes differ.
  void copyParametersFrom(const Mlp& source);
  /// Polyak averaging: this <- tau * source + (1 - tau) * this; throws Error if the shapes differ.
  void softUpdateFrom(const Mlp& source, float tau);

  /// Adds "<prefix>layer<k>/weight" (out x in) and "<prefix>layer<k>/bias" (1 x out), k counting
  /// the layers that have parameters.
  void saveParameters(ModelState& state, const std::string& prefix = "") const;
  /// Reads what saveParameters wrote; throws Error naming the array if absent or of another shape.
  void loadParameters(const ModelState& state, const std::string& prefix = "");

 private:
  Mlp& add(std::unique_ptr<Layer> layer);
  Mlp& activation(Activation activation);
  void ensureCapacity(Eigen::Index rows);
  void ensureGradientCapacity(Eigen::Index rows);
  void checkSameShape(const Mlp& other, const char* operation) const;

  Eigen::Index inputDim_;
  std::mt19937_64 rng_;
  std::vector<std::unique_ptr<Layer>> layers_;
  std::vector<Eigen::Index> widths_;  ///< widths_[0] = input, widths_[i + 1] = output of layer i
  std::vector<Parameter*> parameters_;
  std::vector<Layer*> parameterLayers_;  ///< layers with parameters, in the order named layer<k>

  Eigen::Index rows_ = 0;              ///< batch size of the last forward
  Eigen::Index capacity_ = 0;          ///< rows input_ and outputs_ can hold
  Eigen::Index gradientCapacity_ = 0;  ///< rows gradients_ and inputGradient_ can hold
  MatrixF input_;                      ///< copy of the last forward's input (backward needs it)
  std::vector<MatrixF> outputs_;       ///< outputs_[i] = output of layer i
  std::vector<MatrixF> gradients_;     ///< gradients_[i] = dLoss/d(output of layer i)
  MatrixF inputGradient_;
  Eigen::Index inputGradientRows_ = 0;  ///< rows of inputGradient_ the last backward filled (0 = none)
};

}  // namespace corimp::nn
