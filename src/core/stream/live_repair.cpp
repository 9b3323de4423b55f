#include "corimp/stream/live_repair.h"

#include <cmath>

#include "corimp/data/error.h"

namespace corimp {

std::string fallbackCauseText(std::uint8_t causes) {
  static const std::pair<std::uint8_t, const char*> kTexts[] = {
      {kUntrainedMissingSet, "missing set outside the model's (its missing inputs hold their last value)"},
      {kModelFailed, "model failed (held last value)"},
      {kHighStd, "standard deviation above max_std"},
      {kNoTransition, "no state transition for the row (held last value)"},
      {kStaleContext, "state context older than max_context_age (stale_context_fallback)"},
  };
  std::string text;
  for (const auto& [bit, description] : kTexts) {
    if (!(causes & bit)) continue;
    if (!text.empty()) text += "; ";
    text += description;
  }
  return text;
}

LiveRepair::LiveRepair(std::unique_ptr<Imputer> imputer, std::size_t channels, std::size_t contextDim,
                       const StdGate& gate)
    : imputer_(std::move(imputer)),
      required_(imputer_->requiredObservedDims()),
      withStd_(imputer_->givesStd()),
      gate_(gate),
      row_(RowVectorF::Zero(static_cast<Eigen::Index>(channels))),
      rowStd_(RowVectorF::Zero(static_cast<Eigen::Index>(channels))),
      modelMask_(RowMask::Ones(static_cast<Eigen::Index>(channels))),
      context_(RowVectorF::Zero(static_cast<Eigen::Index>(contextDim))),
      lastObserved_(channels, 0.0),
      effort_(channels, 0.0),
      stdDev_(channels, 0.0),
      imputed_(channels, 0),
      held_(channels, 0) {
  if (!(gate_.maxStd >= 0.0)) throw Error("max_std must not be negative (0 = off)");
  if (gate_.maxStd > 0.0 && !withStd_) {
    throw Error("max_std is set, but model '" + imputer_->name() +
                "' gives no standard deviations (fit corimp_ctx with --uncertainty gaussian, or leave max_std at 0)");
  }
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
  windowRows_ = imputer_->windowRows();
  const Eigen::Index lookahead = windowRows_ > 0 ? imputer_->windowLookahead() : 0;
  windowActions_ = MatrixF::Zero(windowRows_ + lookahead, static_cast<Eigen::Index>(channels));
  windowMask_ = ActionMask::Zero(windowRows_ + lookahead, static_cast<Eigen::Index>(channels));
  windowContext_ = MatrixF::Zero(windowRows_ + lookahead, static_cast<Eigen::Index>(contextDim));
  if (windowRows_ > 0) pushWindowRow();
  runModel();
  if (lookahead > 0) runModel(true);  // the next step's row is all zeros and missing: its passes are sized too
  windowFilled_ = 0;                  // the warm-up row is no history
}

void LiveRepair::pushWindowRow() {
  const Eigen::Index last = windowRows_ - 1;
  if (windowFilled_ == windowRows_) {  // full: every row moves up one (a few hundred floats, no allocation)
    for (Eigen::Index r = 0; r < last; ++r) {
      windowActions_.row(r) = windowActions_.row(r + 1);
      windowMask_.row(r) = windowMask_.row(r + 1);
      windowContext_.row(r) = windowContext_.row(r + 1);
    }
  } else {
    ++windowFilled_;
  }
  const Eigen::Index at = windowFilled_ - 1;
  windowActions_.row(at) = row_;
  windowMask_.row(at) = modelMask_;
  windowContext_.row(at) = context_;
}

void LiveRepair::runModel(bool withNext) {
  if (windowFilled_ > 0) {
    const Eigen::Index rows = windowFilled_ + (withNext ? 1 : 0);
    imputer_->imputeInWindow(windowActions_.topRows(rows), windowMask_.topRows(rows), windowContext_.topRows(rows),
                             windowFilled_ - 1);
    row_ = windowActions_.row(windowFilled_ - 1);
  } else if (withStd_) {
    imputer_->imputeRowWithStd(row_, modelMask_, context_, rowStd_);
  } else {
    imputer_->imputeRow(row_, modelMask_, context_);
  }
}

void LiveRepair::repair(const std::vector<double>& values, const std::vector<std::uint8_t>& observed) {
  repairRow(values, observed, nullptr);
}

void LiveRepair::repairWithNext(const std::vector<double>& values, const std::vector<std::uint8_t>& observed,
                                const std::vector<double>& nextValues, const std::vector<std::uint8_t>& nextObserved,
                                const Eigen::Ref<const RowVectorF>& nextContext) {
  if (windowActions_.rows() == windowRows_)
    throw Error(imputer_->name() + ": the model reads no step after the row (windowLookahead() is 0)");
  const NextStep next{nextValues, nextObserved, nextContext};
  repairRow(values, observed, &next);
}

void LiveRepair::putNextRow(const NextStep& next) {
  const Eigen::Index at = windowFilled_;
  for (Eigen::Index j = 0; j < windowActions_.cols(); ++j) {
    const std::size_t k = static_cast<std::size_t>(j);
    windowMask_(at, j) = next.observed[k];
    windowActions_(at, j) = next.observed[k] ? static_cast<float>(next.values[k]) : 0.0f;
  }
  windowContext_.row(at) = next.context;
}

void LiveRepair::repairRow(const std::vector<double>& values, const std::vector<std::uint8_t>& observed,
                           const NextStep* next) {
  const std::size_t n = effort_.size();
  bool anyMissing = false;
  fallbackCauses_ = 0;
  for (std::size_t j = 0; j < n; ++j) {
    held_[j] = 0;
    imputed_[j] = observed[j] ? 0 : 1;
    modelMask_[j] = observed[j];
    rowStd_[j] = 0.0f;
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
    fallbackCauses_ |= kUntrainedMissingSet;
  }
  if (windowRows_ > 0) pushWindowRow();
  if (next) putNextRow(*next);
  if (anyMissing) {
    try {
      runModel(next != nullptr);
    } catch (const std::exception&) {
      // Only a misbehaving model gets here; the failure is reported through fallback(), per tick.
      for (std::size_t j = 0; j < n; ++j) held_[j] = observed[j] ? 0 : 1;
      fallbackCauses_ |= kModelFailed;
    }
  }
  for (std::size_t j = 0; j < n; ++j) {
    stdDev_[j] = 0.0;
    if (observed[j]) {
      effort_[j] = values[j];
      continue;
    }
    const bool modelled = !held_[j];
    if (modelled && (!std::isfinite(row_[j]) || !std::isfinite(rowStd_[j]))) {
      fallbackCauses_ |= kModelFailed;
      held_[j] = 1;
    }
    if (held_[j]) {
      effort_[j] = lastObserved_[j];
      continue;
    }
    stdDev_[j] = rowStd_[j];
    if (gate_.maxStd > 0.0 && stdDev_[j] > gate_.maxStd) {
      effort_[j] = gate_.fallback == HighStdFallback::Zero ? 0.0 : lastObserved_[j];
      held_[j] = 1;
      fallbackCauses_ |= kHighStd;
    } else {
      effort_[j] = row_[j];
    }
  }
}

void LiveRepair::holdMissing(const std::vector<double>& values, const std::vector<std::uint8_t>& observed,
                             std::uint8_t cause, bool zero) {
  const std::size_t n = effort_.size();
  fallbackCauses_ = 0;
  for (std::size_t j = 0; j < n; ++j) {
    stdDev_[j] = 0.0;
    imputed_[j] = observed[j] ? 0 : 1;
    held_[j] = observed[j] ? 0 : 1;
    if (observed[j]) {
      lastObserved_[j] = values[j];
      effort_[j] = values[j];
      row_[j] = static_cast<float>(values[j]);
    } else {
      effort_[j] = zero ? 0.0 : lastObserved_[j];
      fallbackCauses_ |= cause;
    }
    modelMask_[j] = observed[j];
  }
  if (windowRows_ > 0) pushWindowRow();  // the row is history for the ticks after it
}

}  // namespace corimp
