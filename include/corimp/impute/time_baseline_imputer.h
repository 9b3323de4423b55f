#pragma once
// The baselines an engineer tries first on a real robot's log, where efforts are smooth at the
// robot's rate: hold each dropped channel's last observed value, or interpolate it linearly in time.

#include "corimp/impute/imputer.h"

namespace corimp {

/// \brief hold_last: the channel's last observed value in the episode (the next one for a leading gap);
/// interpolate: linear in time between the observed neighbours in the episode (offline: it needs the
/// next one). An entry whose channel is never observed in its episode gets the column's mean over the
/// fit data. Rows are steps in time order; without episodes, all rows are one episode.
class TimeBaselineImputer : public Imputer {
 public:
  enum class Kind { HoldLast, Interpolate };
  explicit TimeBaselineImputer(Kind kind) : kind_(kind) {}

  std::string name() const override { return kind_ == Kind::HoldLast ? "hold_last" : "interpolate"; }
  MatrixF impute(const MatrixF& actions, const ActionMask& mask, const MatrixF& context) const override;
  MatrixF imputeEpisodes(const MatrixF& actions, const ActionMask& mask, const MatrixF& context,
                         const Episodes& episodes) const override;
  ModelState save() const override;
  void load(const ModelState& state) override;

  bool usesTime() const override { return true; }
  /// hold_last live: the last observed value among a window of recent rows; interpolate has no live path.
  Eigen::Index windowRows() const override { return kind_ == Kind::HoldLast ? kWindowRows : 0; }
  bool realTimeRow() const override { return windowRows() > 0; }
  void imputeInWindow(Eigen::Ref<MatrixF> actions, const Eigen::Ref<const ActionMask>& mask,
                      const Eigen::Ref<const MatrixF>& context, Eigen::Index row) const override;
  /// rows a live hold_last looks back: 64 steps; an older value falls back to the mean
  static constexpr Eigen::Index kWindowRows = 64;

 private:
  void learn(const MatrixF& actions, const ActionMask& mask, const MatrixF& context, const FitProgress&) override;
  Kind kind_;
  RowVectorF means_;  ///< fallback of a channel never observed in an episode
};

}  // namespace corimp
