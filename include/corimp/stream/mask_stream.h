#pragma once
// A MissingSpec's mask handed out one step at a time, for fault injection on live topics.

#include <cstdint>

#include "corimp/data/matrix.h"
#include "corimp/missing/missing_spec.h"

namespace corimp {

/// \brief Rows of generateMask(spec, horizon, dims), so live drops are exactly those of a dataset of `horizon` rows
/// (a burst mask draws one dim's rows after the other's: another horizon gives the later dims other drops).
///
/// The mask is drawn once at construction for `horizon` steps (the same call corrupt_dataset makes,
/// hence identical block / entry / burst semantics and values for a given seed); step k uses row
/// k mod horizon, so a run longer than the horizon repeats the pattern.
class MaskStream {
 public:
  /// Throws Error if `spec` is not valid for `dims` channels or `horizon` < 1.
  MaskStream(const MissingSpec& spec, int dims, Eigen::Index horizon);

  /// \name Real-Time Safe Functions
  ///@{
  /// whether `channel` is kept (1) or dropped (0) at `step`
  bool kept(std::uint64_t step, int channel) const {
    return mask_(static_cast<Eigen::Index>(step % static_cast<std::uint64_t>(mask_.rows())), channel) != 0;
  }
  ///@}

  Eigen::Index horizon() const { return mask_.rows(); }

 private:
  ActionMask mask_;
};

}  // namespace corimp
