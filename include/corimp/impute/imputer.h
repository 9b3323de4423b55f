#pragma once
// The one interface every action imputer implements, from Zero-fill to CORIMP.

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "corimp/data/matrix.h"
#include "corimp/data/model_file.h"
#include "corimp/impute/episodes.h"
#include "corimp/impute/fit_report.h"

namespace corimp {

/// \brief One action row's observation mask (1 = observed), as the live repair path passes it.
using RowMask = Eigen::Matrix<std::uint8_t, 1, Eigen::Dynamic>;

/// \brief Fills missing action entries (mask 0) from the observed ones, after learning from a dataset.
///
/// `context` carries per-row information an imputer may use (e.g. observations); it may have zero
/// columns. Observed entries always pass through bit-exact; the output never contains NaN.
class Imputer {
 public:
  virtual ~Imputer() = default;

  /// Method name as given on the command line: "zero", "mean", "mice", "knn", "corimp", ...
  virtual std::string name() const = 0;

  /// Learn from `actions` where `mask` is 1; missing entries of `actions` are ignored. Imputers that
  /// train in epochs (corimp, corimp_ctx) tell `progress` about every epoch and, when its stop says so,
  /// end there with the best weights so far; the others fit in one pass and ignore it.
  void fit(const MatrixF& actions, const ActionMask& mask, const MatrixF& context, const FitProgress& progress = {}) {
    learnEpisodes(actions, mask, context, Episodes{}, progress);
  }
  /// fit() on rows in time order, split into `episodes` (imputers that ignore time ignore them).
  void fit(const MatrixF& actions, const ActionMask& mask, const MatrixF& context, const Episodes& episodes,
           const FitProgress& progress = {}) {
    learnEpisodes(actions, mask, context, episodes, progress);
  }

  /// Return `actions` with every entry where `mask` is 0 filled in.
  virtual MatrixF impute(const MatrixF& actions, const ActionMask& mask, const MatrixF& context) const = 0;
  /// impute() on rows in time order, split into `episodes`; imputers that ignore time call impute().
  virtual MatrixF imputeEpisodes(const MatrixF& actions, const ActionMask& mask, const MatrixF& context,
                                 const Episodes&) const {
    return impute(actions, mask, context);
  }

  /// Whether impute() can fill a row observed where `observed` is 1. CORIMP cannot
  /// fill a row that misses one of its input dims; a caller leaves such rows to a fallback (fillableRows).
  virtual bool fillsRow(const Eigen::Ref<const RowMask>& observed) const {
    (void)observed;
    return true;
  }

  /// The fitted parameters, with attribute "method" = name(), to be written by writeModelFile.
  virtual ModelState save() const = 0;

  /// Restore parameters written by save(); throws Error if they do not fit this imputer.
  virtual void load(const ModelState& state) = 0;

  /// \name Real-Time Safe Functions (when realTimeRow() is true)
  ///@{
  /// impute() for one row, in place: fills the entries of `row` where `observed` is 0. Same errors as
  /// impute(). This default goes through impute() and allocates; imputers that override it allocate
  /// nothing after their first call, so a live node calls it once at start-up to warm up.
  virtual void imputeRow(Eigen::Ref<RowVectorF> row, const Eigen::Ref<const RowMask>& observed,
                         const Eigen::Ref<const RowVectorF>& context) const;
  ///@}

  /// Whether imputeRow (or imputeInWindow, for imputers with windowRows()) allocates nothing after its first call.
  virtual bool realTimeRow() const { return false; }

  /// \name Imputers that use time (hold_last, interpolate, corimp_seq)
  ///@{
  /// Whether entries are filled from their neighbours in time: such an imputer needs rows in time order
  /// (imputeEpisodes, or a live window), and imputeRow alone is an Error.
  virtual bool usesTime() const { return false; }
  /// Rows of recent history imputeInWindow reads; a live repair keeps that many and calls it instead of
  /// imputeRow. 0: no live path for an imputer that uses time (interpolate needs the future), none needed for
  /// the others.
  virtual Eigen::Index windowRows() const { return 0; }
  /// Rows after the repaired one that imputeInWindow also reads: a live repair holds each row back that many
  /// steps (context_mode delayed). 0: the past only.
  virtual Eigen::Index windowLookahead() const { return 0; }
  /// Why an imputer that uses time has no window, for the error a live repair gives (e.g. what to fit instead).
  virtual std::string noWindowReason() const { return "it has no live path"; }
  /// Fills the missing entries of row `row` of a window of recent rows (oldest first, one episode) from it and
  /// the rows before it (and the windowLookahead() rows after it, when the window has them). Real-time safe like
  /// imputeRow when realTimeRow() is true. This default throws Error.
  virtual void imputeInWindow(Eigen::Ref<MatrixF> actions, const Eigen::Ref<const ActionMask>& mask,
                              const Eigen::Ref<const MatrixF>& context, Eigen::Index row) const;
  ///@}

  /// \name Uncertainty (when givesStd() is true)
  ///@{
  /// Whether the imputer gives every filled entry a standard deviation (corimp_ctx fitted with
  /// uncertainty); imputers that do not throw Error from the two functions below.
  virtual bool givesStd() const { return false; }
  /// impute(), and in `std` (resized to actions' shape) each filled entry's standard deviation, in
  /// action units; 0 where `mask` is 1.
  virtual MatrixF imputeWithStd(const MatrixF& actions, const ActionMask& mask, const MatrixF& context,
                                MatrixF& std) const;
  /// imputeRow(), and in `std` (row's size) each filled entry's standard deviation, 0 where observed.
  /// Real-time safe like imputeRow when realTimeRow() is true.
  virtual void imputeRowWithStd(Eigen::Ref<RowVectorF> row, const Eigen::Ref<const RowMask>& observed,
                                const Eigen::Ref<const RowVectorF>& context, Eigen::Ref<RowVectorF> std) const;
  ///@}

  /// Action dims that must be observed for impute()/imputeRow to work (CORIMP: C_available, the
  /// network's inputs); a live caller fills them itself first when they drop. Empty for most imputers.
  virtual std::vector<Eigen::Index> requiredObservedDims() const { return {}; }

  /// How the last fit, or the loaded model's, went (epochs, best validation loss, why it stopped,
  /// time), for tools and nodes to print; empty for imputers that fit in one pass (zero, mean, mice, knn).
  virtual std::optional<FitReport> fitReport() const { return std::nullopt; }

 private:
  /// What fit() does (fit itself is not virtual, so its default progress argument is stated once).
  virtual void learn(const MatrixF& actions, const ActionMask& mask, const MatrixF& context,
                     const FitProgress& progress) = 0;
  /// What fit() with episodes does; imputers that use time override it, the others learn() alone.
  virtual void learnEpisodes(const MatrixF& actions, const ActionMask& mask, const MatrixF& context, const Episodes&,
                             const FitProgress& progress) {
    learn(actions, mask, context, progress);
  }
};

}  // namespace corimp
