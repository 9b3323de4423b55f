#pragma once
// The tick of the live repair node without ROS: observed channels pass through, dropped ones are filled
// by the model, and a missing set the model cannot take is answered by a documented fallback.

#include <cstdint>
#include <memory>
#include <vector>

#include "corimp/impute/imputer.h"

namespace corimp {

/// \brief Repairs one effort row per tick with a fitted imputer, allocation-free after construction.
///
/// Per tick, for each channel j:
/// - observed: the input value passes through bit-exact (the double that arrived, never via float);
/// - missing, and the model can fill it: the model's value (imputed = true);
/// - missing, and the model needs it as an input (CORIMP's C_available — a missing set the model was
///   not trained for): hold-last-value, i.e. the last observed value, or 0.0 if none has arrived yet (what
///   ros_control's effort controller commands before its first message); it is then fed to the model as
///   if observed, so the model still fills the other missing dims; held = true and the tick is a fallback;
/// - a model error or a non-finite model output: hold-last-value as well, and a fallback.
/// Nothing written to effort() is ever NaN or inf.
class LiveRepair {
 public:
  /// Takes a fitted imputer for `channels` action dims and `contextDim` context columns, and runs one
  /// warm-up repair so later ticks do not allocate. Throws Error (the imputer's message) if the model
  /// does not take `channels` dims.
  LiveRepair(std::unique_ptr<Imputer> imputer, std::size_t channels, std::size_t contextDim = 0);

  const Imputer& imputer() const { return *imputer_; }
  std::size_t channels() const { return effort_.size(); }

  /// \name Real-Time Safe Functions (for imputers whose realTimeRow() is true)
  ///@{
  /// Repairs one row: `values[j]` is used where `observed[j]` is 1 and ignored elsewhere.
  void repair(const std::vector<double>& values, const std::vector<std::uint8_t>& observed);
  /// where the caller writes the context row before repair()
  Eigen::Ref<RowVectorF> context() { return context_; }
  /// the repaired row of the last repair()
  const std::vector<double>& effort() const { return effort_; }
  /// 1 where the last repair filled the value (model or fallback), i.e. the channel was missing
  const std::vector<std::uint8_t>& imputed() const { return imputed_; }
  /// 1 where the last repair held the last observed value instead of using the model
  const std::vector<std::uint8_t>& held() const { return held_; }
  /// whether the last repair used the fallback for any channel
  bool fallback() const { return fallback_; }
  ///@}

 private:
  std::unique_ptr<Imputer> imputer_;
  std::vector<Eigen::Index> required_;  ///< dims the model needs observed (filled by hold-last when missing)
  RowVectorF row_;                      ///< the model's input/output row
  RowMask modelMask_;                   ///< the mask the model sees (held dims count as observed)
  RowVectorF context_;
  std::vector<double> lastObserved_;    ///< hold-last-value per channel, 0.0 until the first observation
  std::vector<double> effort_;
  std::vector<std::uint8_t> imputed_;
  std::vector<std::uint8_t> held_;
  bool fallback_ = false;
};

}  // namespace corimp
