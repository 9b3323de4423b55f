#pragma once
// What `dataset_info` reports: sizes, episodes and their returns, and missing actions per dimension.

#include <nlohmann/json.hpp>
#include <vector>

#include "corimp/data/transitions.h"

namespace corimp {

/// \brief Statistics of one dataset; episodes end at a terminal or a timeout (D4RL's sequence_dataset).
struct DatasetSummary {
  Eigen::Index rows = 0, state_dim = 0, action_dim = 0;
  long episodes = 0;  ///< finished episodes (the rows after the last end are not counted)
  long terminals = 0, timeouts = 0;
  double return_mean = 0, return_std = 0, return_min = 0, return_max = 0;  ///< over finished episodes
  std::vector<double> episode_returns;
  std::vector<long> missing_per_dim;
  std::vector<double> missing_fraction_per_dim;
  long complete_rows = 0;  ///< rows with every action dim observed

  nlohmann::json toJson() const;
};

DatasetSummary summarize(const Transitions& data);

}  // namespace corimp
