#include "corimp/data/dataset_summary.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace corimp {

DatasetSummary summarize(const Transitions& data) {
  DatasetSummary s;
  s.rows = data.rows();
  s.state_dim = data.stateDim();
  s.action_dim = data.actionDim();
  double running = 0.0;
  for (Eigen::Index i = 0; i < s.rows; ++i) {
    running += data.rewards[i];
    s.terminals += data.terminals[i] != 0;
    s.timeouts += data.timeouts[i] != 0;
    if (data.terminals[i] || data.timeouts[i]) {
      s.episode_returns.push_back(running);
      running = 0.0;
    }
  }
  s.episodes = static_cast<long>(s.episode_returns.size());
  if (s.episodes > 0) {
    const auto& r = s.episode_returns;
    s.return_mean = std::accumulate(r.begin(), r.end(), 0.0) / s.episodes;
    double squares = 0.0;
    for (double value : r) squares += (value - s.return_mean) * (value - s.return_mean);
    s.return_std = std::sqrt(squares / s.episodes);
    s.return_min = *std::min_element(r.begin(), r.end());
    s.return_max = *std::max_element(r.begin(), r.end());
  }
  for (Eigen::Index j = 0; j < s.action_dim; ++j) {
    const long missing = static_cast<long>((data.action_mask.col(j).array() == 0).count());
    s.missing_per_dim.push_back(missing);
    s.missing_fraction_per_dim.push_back(s.rows > 0 ? static_cast<double>(missing) / s.rows : 0.0);
  }
  s.complete_rows = static_cast<long>((data.action_mask.rowwise().minCoeff().array() == 1).count());
  return s;
}

nlohmann::json DatasetSummary::toJson() const {
  return {{"rows", rows},
          {"state_dim", state_dim},
          {"action_dim", action_dim},
          {"episodes", episodes},
          {"terminals", terminals},
          {"timeouts", timeouts},
          {"return_mean", return_mean},
          {"return_std", return_std},
          {"return_min", return_min},
          {"return_max", return_max},
          {"missing_per_dim", missing_per_dim},
          {"missing_fraction_per_dim", missing_fraction_per_dim},
          {"complete_rows", complete_rows}};
}

}  // namespace corimp
