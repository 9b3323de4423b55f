#include "corimp/rl/offline_dataset.h"

#include <algorithm>
#include <vector>

#include "corimp/data/error.h"

namespace corimp {
namespace {

// Rows `rows` of `data`, every column including the mask (qpos/qvel are not needed for training).
Transitions selectRows(const Transitions& data, const std::vector<Eigen::Index>& rows) {
  const auto n = static_cast<Eigen::Index>(rows.size());
  Transitions out = emptyTransitions(n, {data.stateDim(), data.actionDim()});
  for (Eigen::Index k = 0; k < n; ++k) copyTransitionRows(data, rows[static_cast<std::size_t>(k)], 1, out, k);
  out.metadata = data.metadata;
  return out;
}

}  // namespace

float episodeReturnRewardScale(const Transitions& data, const std::string& source) {
  std::vector<double> returns;
  double episodeReturn = 0.0;
  for (Eigen::Index i = 0; i < data.rows(); ++i) {
    episodeReturn += data.rewards[i];
    if (data.terminals[i] || data.timeouts[i]) {
      returns.push_back(episodeReturn);
      episodeReturn = 0.0;
    }
  }
  const bool unfinished = data.rows() > 0 && !(data.terminals[data.rows() - 1] || data.timeouts[data.rows() - 1]);
  if (returns.empty() && unfinished) returns.push_back(episodeReturn);
  const auto [low, high] = std::minmax_element(returns.begin(), returns.end());
  if (returns.empty() || !(*high - *low > 0.0)) {
    throw Error(source + ": cannot scale rewards by 1000 / (max - min episode return): " +
                std::to_string(returns.size()) + " episode(s), all with the same return");
  }
  return static_cast<float>(1000.0 / (*high - *low));
}

OfflineData prepareOfflineData(const Transitions& data, const DatasetReadReport& report, const std::string& source,
                               const std::string& envName, int observationDim, int actionDim,
                               const OfflineDataOptions& options) {
  if (data.rows() == 0) throw Error(source + ": the dataset has no rows");
  if (data.stateDim() != observationDim || data.actionDim() != actionDim) {
    throw Error(source + ": observations x actions are " + std::to_string(data.stateDim()) + " x " +
                std::to_string(data.actionDim()) + " wide, env " + envName + " has " + std::to_string(observationDim) +
                " x " + std::to_string(actionDim));
  }
  data.validate(source);

  OfflineData prepared;
  prepared.rows_read = data.rows();
  // Episode returns are a property of the rewards, which are never missing: taken before dropping.
  if (options.scale_rewards) prepared.reward_scale = episodeReturnRewardScale(data, source);

  std::vector<Eigen::Index> kept;
  kept.reserve(static_cast<std::size_t>(data.rows()));
  const Eigen::Index last = data.rows() - 1;
  for (Eigen::Index i = 0; i < data.rows(); ++i) {
    if (report.derived_next_observations && i == last && !data.terminals[i] && !data.timeouts[i]) {
      ++prepared.rows_unknown_next;  // D4RL's range(N - 1): the next state of the last row is unknown
    } else if (options.drop_incomplete_actions && (data.action_mask.row(i).array() == 0).any()) {
      ++prepared.rows_incomplete_dropped;
    } else {
      kept.push_back(i);
    }
  }
  if (kept.empty()) {
    throw Error(source + ": no rows left to train on (" + std::to_string(prepared.rows_incomplete_dropped) + " of " +
                std::to_string(data.rows()) + " have a missing action)");
  }
  prepared.transitions = selectRows(data, kept);
  Transitions& out = prepared.transitions;
  if (options.normalize_states) {
    prepared.normalizer = StateNormalizer::fit(out.observations);
    prepared.normalizer.apply(out.observations);
    prepared.normalizer.apply(out.next_observations);
  }
  out.rewards *= prepared.reward_scale;
  return prepared;
}

}  // namespace corimp
