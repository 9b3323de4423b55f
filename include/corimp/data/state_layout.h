#pragma once
// How a robot's joint states become a dataset's observation row, written once: the simulator's observation,
// the bag converter's columns, the live node's context and the fault driver's states all follow it, and a
// dataset (metadata `state_layout`) and every model fitted on its states (attribute `state_layout`) record it,
// so a live node can refuse a model whose states were laid out otherwise.

#include <limits>
#include <string>
#include <vector>

#include "corimp/data/matrix.h"

namespace corimp {

/// \brief The observation columns: the positions of `joints` less `excluded_positions`, then the velocities of
/// every joint clipped to ±velocity_clip, then `extra` columns (the converter's extra topics), in that order.
struct StateLayout {
  std::vector<std::string> joints;
  std::vector<std::string> excluded_positions;                     ///< e.g. a free root's x, which Gym leaves out
  double velocity_clip = std::numeric_limits<double>::infinity();  ///< Gym's Hopper and Walker2d: 10
  bool positions = true, velocities = true;                        ///< the converter may leave either out
  std::vector<std::string> extra;

  /// Per joint, its position's column, or -1 where excluded (or positions are off).
  std::vector<int> positionColumns() const;
  /// Per joint, its velocity's column, or -1 (velocities off).
  std::vector<int> velocityColumns() const;
  Eigen::Index width() const;
  /// "position:<joint>", "velocity:<joint>", then the extra columns' names.
  std::vector<std::string> columnNames() const;
  /// Column `c`'s bound: values are clipped to ±it (infinity: not clipped).
  double columnLimit(Eigen::Index c) const;
  /// Writes the joint columns of `row` (width() floats; the extra ones untouched) from `position[j]` and
  /// `velocity[j]`, joint j in `joints` order, the velocities clipped.
  void encode(const double* position, const double* velocity, float* row) const;
  /// One line of JSON, {"columns": [...], "velocity_clip": x or null}: what metadata and model files keep.
  std::string toText() const;
};

/// A layout of `joints`; throws Error naming `what` if an excluded position is not one of them, or the clip
/// is not positive.
StateLayout makeStateLayout(std::vector<std::string> joints, std::vector<std::string> excluded_positions,
                            double velocity_clip, const std::string& what);

/// Reads StateLayout::toText(); throws Error naming `source` if it is not one.
StateLayout parseStateLayout(const std::string& text, const std::string& source);

/// "" when `a` and `b` lay their columns out alike; otherwise what differs first, naming the column, e.g.
/// "column 3 is 'velocity:rootx' in the model, 'position:foot' here".
std::string firstDifference(const StateLayout& a, const std::string& a_name, const StateLayout& b,
                            const std::string& b_name);

}  // namespace corimp
