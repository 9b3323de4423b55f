#include "corimp/stream/live_repair.h"

#include <cmath>

#include "corimp/data/error.h"

namespace corimp {

LiveRepair::LiveRepair(std::unique_ptr<Imputer> imputer, std::size_t channels, std::size_t contextDim)
    : imputer_(std::move(imputer)),
      required_(imputer_->requiredObservedDims()),
      row_(RowVectorF::Zero(static_cast<Eigen::Index>(channels))),
      modelMask_(RowMask::Ones(static_cast<Eigen::Index>(channels))),
      context_(RowVectorF::Zero(static_cast<Eigen::Index>(contextDim))),
      lastObserved_(channels, 0.0),
      effort_(channels, 0.0),
      imputed_(channels, 0),
      held_(channels, 0) {
  for (Eigen::Index d : required_) {
    if (d < 0 || d >= static_cast<Eigen::Index>(channels)) {
      throw Error(imputer_->name() + ": the model needs action dim " + std::to_string(d) + " observed, but only " +
                  std::to_string(channels) + " channels are configured");
    }
  }
  // Warm-up: every dim the model fills is missing, so its buffers reach their final size now. The
  // imputer's own dimension check (it throws on a mismatch) is what rejects a wrong channel count.
  for (Eigen::Index j = 0; j < modelMask_.size(); ++j) modelMask_[j] = 0;
  for (Eigen::Index d : required_) modelMask_[d] = 1;
  imputer_->imputeRow(row_, modelMask_, context_);
}

void LiveRepair::repair(const std::vector<double>& values, const std::vector<std::uint8_t>& observed) {
  const std::size_t n = effort_.size();
  bool anyMissing = false;
  fallback_ = false;
  for (std::size_t j = 0; j < n; ++j) {
    held_[j] = 0;
    imputed_[j] = observed[j] ? 0 : 1;
    modelMask_[j] = observed[j];
    if (observed[j]) {
      lastObserved_[j] = values[j];
      row_[j] = static_cast<float>(values[j]);
    } else {
      anyMissing = true;
    }
  }
  for (Eigen::Index d : required_) {
    if (observed[d]) continue;
    row_[d] = static_cast<float>(lastObserved_[d]);
    modelMask_[d] = 1;
    held_[d] = 1;
    fallback_ = true;
  }
  if (anyMissing) {
    try {
      imputer_->imputeRow(row_, modelMask_, context_);
    } catch (const std::exception&) {
      // Only a misbehaving model gets here; the failure is reported through fallback(), per tick.
      for (std::size_t j = 0; j < n; ++j) held_[j] = observed[j] ? 0 : 1;
      fallback_ = true;
    }
  }
  for (std::size_t j = 0; j < n; ++j) {
    if (observed[j]) {
      effort_[j] = values[j];
    } else if (held_[j] || !std::isfinite(row_[j])) {
      effort_[j] = lastObserved_[j];
      fallback_ = true;
      held_[j] = 1;
    } else {
      effort_[j] = row_[j];
    }
  }
}

}  // namespace corimp
