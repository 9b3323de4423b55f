#pragma once
// The tick of the live repair node without ROS: observed channels pass through, dropped ones are filled
// by the model, and a missing set the model cannot take is answered by a documented fallback.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "corimp/impute/imputer.h"

namespace corimp {

/// \brief What replaces a model value whose standard deviation exceeds StdGate::maxStd.
enum class HighStdFallback : std::uint8_t {
  Hold,  ///< the channel's last observed value, as the other fallbacks
  Zero,  ///< 0.0: no effort rather than a guess (what zero-fill and a stopped controller command)
};

/// \brief Refuses model values the model itself is unsure of (imputers whose givesStd() is true).
struct StdGate {
  double maxStd = 0.0;  ///< a filled entry with a larger standard deviation (action units) falls back; 0 = off
  HighStdFallback fallback = HighStdFallback::Hold;
};

/// \brief Why the last repair used a fallback for some channel: bits of LiveRepair::fallbackCauses().
enum FallbackCause : std::uint8_t {
  kUntrainedMissingSet = 1,  ///< a dim the model needs as input was missing (CORIMP's C_available)
  kModelFailed = 2,          ///< the model threw or gave a non-finite value or standard deviation
  kHighStd = 4,              ///< a filled entry's standard deviation exceeded StdGate::maxStd
  kNoTransition = 8,         ///< delayed context mode: no state pair (s_t, s_{t+1}) for the row (StateContextRepair)
  kStaleContext = 16,        ///< causal context mode: the latest state is too old to repair from (StateContextRepair)
};

/// "missing set outside the model's, model failed, ..." for a log line or a diagnostics message
std::string fallbackCauseText(std::uint8_t causes);

/// \brief Repairs one effort row per tick with a fitted imputer, allocation-free after construction.
///
/// Per tick, for each channel j:
/// - observed: the input value passes through bit-exact (the double that arrived, never via float);
/// - missing, and the model can fill it: the model's value (imputed = true), and its standard deviation
///   in stdDev() if the model gives one;
/// - missing, and the model needs it as an input (CORIMP's C_available — a missing set the model was
///   not trained for): hold-last-value, i.e. the last observed value, or 0.0 if none has arrived yet (what
///   ros_control's effort controller commands before its first message); it is then fed to the model as
///   if observed, so the model still fills the other missing dims; held = true and the tick is a fallback;
/// - a model error or a non-finite model output or standard deviation: hold-last-value as well, and a fallback;
/// - a standard deviation above the gate's maxStd: the gate's fallback value (hold-last or 0.0), held = true,
///   and a fallback; stdDev() keeps the model's value, which says why.
/// Nothing written to effort() or stdDev() is ever NaN or inf.
///
/// An imputer that repairs a row from the rows before it (windowRows() > 0: corimp_seq fitted with
/// --time-view past) gets a window of the last rows (observed values, mask, context) instead of the row alone.
class LiveRepair {
 public:
  /// Takes a fitted imputer for `channels` action dims and `contextDim` context columns, and runs one
  /// warm-up repair so later ticks do not allocate. Throws Error (the imputer's message) if the model
  /// does not take `channels` dims, or if `gate` is on and the model gives no standard deviations.
  LiveRepair(std::unique_ptr<Imputer> imputer, std::size_t channels, std::size_t contextDim = 0,
             const StdGate& gate = {});

  const Imputer& imputer() const { return *imputer_; }
  std::size_t channels() const { return effort_.size(); }
  std::size_t contextDim() const { return static_cast<std::size_t>(context_.size()); }

  /// \name Real-Time Safe Functions (for imputers whose realTimeRow() is true)
  ///@{
  /// Repairs one row: `values[j]` is used where `observed[j]` is 1 and ignored elsewhere.
  void repair(const std::vector<double>& values, const std::vector<std::uint8_t>& observed);
  /// repair(), the window's model also seeing the next step's inputs (`nextValues`, `nextObserved`, its context
  /// `nextContext`): for a model with windowLookahead() 1, whose rows a delayed node holds back a step. The next
  /// step is no history yet: its own repair() comes later.
  void repairWithNext(const std::vector<double>& values, const std::vector<std::uint8_t>& observed,
                      const std::vector<double>& nextValues, const std::vector<std::uint8_t>& nextObserved,
                      const Eigen::Ref<const RowVectorF>& nextContext);
  /// Repairs one row without the model: every missing channel holds its last observed value (0.0 with `zero`),
  /// and the repair is a fallback for `cause` (a FallbackCause): for a row the model cannot be given its context.
  void holdMissing(const std::vector<double>& values, const std::vector<std::uint8_t>& observed, std::uint8_t cause,
                   bool zero = false);
  /// where the caller writes the context row before repair()
  Eigen::Ref<RowVectorF> context() { return context_; }
  /// the repaired row of the last repair()
  const std::vector<double>& effort() const { return effort_; }
  /// per channel, the model's standard deviation of the last repair's value; 0 where the channel was
  /// observed, or the model gives none (models without uncertainty, held model inputs, a failed model)
  const std::vector<double>& stdDev() const { return stdDev_; }
  /// 1 where the last repair filled the value (model or fallback), i.e. the channel was missing
  const std::vector<std::uint8_t>& imputed() const { return imputed_; }
  /// 1 where the last repair used a fallback value (hold-last, or 0.0 from the gate) instead of the model's
  const std::vector<std::uint8_t>& held() const { return held_; }
  /// whether the last repair used the fallback for any channel
  bool fallback() const { return fallbackCauses_ != 0; }
  /// why (FallbackCause bits; 0 = no fallback)
  std::uint8_t fallbackCauses() const { return fallbackCauses_; }
  ///@}

 private:
  /// the model's pass over row_, with standard deviations when the model gives them; `withNext`: the window's
  /// row after the last one holds the next step (windowLookahead())
  void runModel(bool withNext = false);
  /// the next step's inputs (repairWithNext)
  struct NextStep {
    const std::vector<double>& values;
    const std::vector<std::uint8_t>& observed;
    const Eigen::Ref<const RowVectorF>& context;
  };
  /// repair() and repairWithNext(): `next`, if any, goes into the window's spare row after the row
  void repairRow(const std::vector<double>& values, const std::vector<std::uint8_t>& observed, const NextStep* next);
  /// writes `next` into the window's spare row after the last one
  void putNextRow(const NextStep& next);
  /// appends row_, modelMask_ and context_ to the window (the oldest row leaves once it is full)
  void pushWindowRow();

  std::unique_ptr<Imputer> imputer_;
  std::vector<Eigen::Index> required_;  ///< dims the model needs observed (filled by hold-last when missing)
  bool withStd_;                        ///< the model gives standard deviations
  StdGate gate_;
  RowVectorF row_;     ///< the model's input/output row
  RowVectorF rowStd_;  ///< the model's standard deviations of row_
  RowMask modelMask_;  ///< the mask the model sees (held dims count as observed)
  RowVectorF context_;
  std::vector<double> lastObserved_;  ///< hold-last-value per channel, 0.0 until the first observation
  std::vector<double> effort_;
  std::vector<double> stdDev_;
  std::vector<std::uint8_t> imputed_;
  std::vector<std::uint8_t> held_;
  std::uint8_t fallbackCauses_ = 0;
  // The recent rows of a window imputer, oldest first; windowFilled_ of them hold rows, of windowRows_ (and a
  // spare row per windowLookahead() for the next step).
  Eigen::Index windowRows_ = 0;
  MatrixF windowActions_, windowContext_;
  ActionMask windowMask_;
  Eigen::Index windowFilled_ = 0;
};

}  // namespace corimp
