#pragma once
// Private to impute/: what corimp_ctx is asked to predict in training. Each time a training row is seen
// it gets an input mask (the entries the network is shown) and a loss mask (the entries it must
// predict, always entries that were observed: a missing entry's stored value is never read).

#include <cstdint>
#include <random>
#include <vector>

#include "corimp/data/matrix.h"

namespace corimp {

/// \brief The missing sets of the data's incomplete rows with their frequencies, to draw training masks
/// from: the model learns the drop-outs this data has.
class MaskSampler {
 public:
  explicit MaskSampler(const ActionMask& mask);

  bool empty() const { return patterns_.empty(); }
  int size() const { return static_cast<int>(patterns_.size()); }
  /// a missing set, 1 = observed, drawn with its frequency in the data
  const std::uint8_t* draw(std::mt19937_64& rng) const;

 private:
  std::vector<std::vector<std::uint8_t>> patterns_;
  std::vector<double> cumulative_;
};

/// \brief Draws a training row's input and loss masks.
///
/// Complete rows only (the paper's way): the input mask is a missing set drawn from the data, the loss
/// covers the entries it hides. Partial rows: the row's own mask is ANDed with the draw, which is the
/// data's missing set half of the time and a random half of the dims the other half (so one model
/// serves missing sets the data does not have); the loss covers the observed entries the draw hid.
/// Validation and test rows draw the data's missing sets only, so that early stopping and the sigma
/// calibration measure the task the model will be given.
class TrainingMasks {
 public:
  TrainingMasks(const MaskSampler& sampler, bool partialRows, Eigen::Index actionDim)
      : sampler_(sampler), partialRows_(partialRows), actionDim_(actionDim) {}

  /// Writes row `observed`'s masks into `input` and `loss` (actionDim each); `heldOut` for validation
  /// and test rows.
  void draw(const std::uint8_t* observed, std::mt19937_64& rng, std::uint8_t* input, std::uint8_t* loss,
            bool heldOut) const;

 private:
  const MaskSampler& sampler_;
  bool partialRows_;
  Eigen::Index actionDim_;
};

}  // namespace corimp
