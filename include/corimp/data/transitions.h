#pragma once
// A D4RL-style dataset held in memory: one row per environment step.

#include <map>
#include <string>

#include "corimp/data/matrix.h"

namespace corimp {

/// \brief Provenance written as HDF5 attributes of the `metadata` group (env, policy, seed, missing spec...).
using Metadata = std::map<std::string, std::string>;

/// \brief The columns of a D4RL file plus corimp's action mask; all row counts are equal.
struct Transitions {
  MatrixF observations;       ///< N x S
  MatrixF actions;            ///< N x A; missing entries hold 0.0, the mask is the truth
  VectorF rewards;            ///< N
  FlagVector terminals;       ///< N, true termination of the episode at this step
  FlagVector timeouts;        ///< N, episode cut by the time limit at this step
  MatrixF next_observations;  ///< N x S
  ActionMask action_mask;     ///< N x A, 1 = observed; all ones when the data is complete
  MatrixF qpos;               ///< N x nq or empty (`infos/qpos`)
  MatrixF qvel;               ///< N x nv or empty (`infos/qvel`)
  /// N x A or empty: a repaired entry's standard deviation as the imputer estimates it (imputers with
  /// uncertainty), 0 where the action was observed.
  MatrixF action_std;
  Metadata metadata;

  Eigen::Index rows() const { return observations.rows(); }
  Eigen::Index stateDim() const { return observations.cols(); }
  Eigen::Index actionDim() const { return actions.cols(); }

  /// Throws Error naming `source` if the columns disagree in rows or widths, or hold NaN/inf.
  void validate(const std::string& source) const;
};

/// \brief The column widths of a Transitions block (qpos / qvel 0: no `infos/*`).
struct TransitionsShape {
  Eigen::Index state_dim = 0;
  Eigen::Index action_dim = 0;
  Eigen::Index qpos_dim = 0;
  Eigen::Index qvel_dim = 0;
  bool action_std = false;  ///< has an `action_std` column (action_dim wide)
};

/// `rows` rows of `shape`, values uninitialised (a block to fill row by row); qpos / qvel have no rows
/// where their width is 0, as a file without `infos/*` reads, and action_std none unless shape asks.
Transitions emptyTransitions(Eigen::Index rows, const TransitionsShape& shape);

/// Copies rows [begin, begin + count) of every column of `from` into `to` from row `at` on; `to` must have
/// the rows and the widths (its qpos / qvel / action_std are copied only if it has them).
void copyTransitionRows(const Transitions& from, Eigen::Index begin, Eigen::Index count, Transitions& to,
                        Eigen::Index at = 0);

}  // namespace corimp
