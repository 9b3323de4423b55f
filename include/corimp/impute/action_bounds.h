#pragma once
// The bounds a learned imputer may clamp its outputs to. Real robots log efforts in their own units
// (a Franka's joint 2 holds about -48 Nm), so a bound is applied only where it is known: the env's
// action space for our own datasets, effort limits from the converter or the command line — never a
// default that the data contradicts.

#include <string>
#include <vector>

#include "corimp/data/matrix.h"
#include "corimp/data/model_file.h"
#include "corimp/data/transitions.h"

namespace corimp {

/// \brief Per-dim lower and upper bounds of the actions; empty = unknown, nothing is clamped.
struct ActionBounds {
  std::vector<float> low, high;  ///< empty, one value for every dim, or one per dim
  std::string source;            ///< where they came from, for messages ("--action-low/--action-high", ...)

  bool known() const { return !low.empty(); }
  float lowOf(Eigen::Index dim) const { return low.size() == 1 ? low[0] : low[static_cast<std::size_t>(dim)]; }
  float highOf(Eigen::Index dim) const { return high.size() == 1 ? high[0] : high[static_cast<std::size_t>(dim)]; }
  /// Throws Error naming `owner` unless the bounds are empty, one pair or `dims` pairs with low <= high.
  void requireDims(Eigen::Index dims, const std::string& owner) const;
  /// `value` of action dim `dim` clamped to the bounds (unchanged when they are unknown).
  float clamp(Eigen::Index dim, float value) const {
    if (!known()) return value;
    const float lo = lowOf(dim), hi = highOf(dim);
    return value < lo ? lo : value > hi ? hi : value;
  }
};

/// The bounds of `data`'s actions as far as they are known, the first of: `low` / `high` when both are
/// finite (flags or params, every dim); the metadata attributes `action_low` / `action_high` (comma
/// lists, one per dim or one for all: bag_to_hdf5's effort limits); [-1, 1] for a dataset of one of our
/// envs (metadata `env`: halfcheetah, hopper, walker2d — their action space); otherwise unknown.
/// Throws Error when only one of `low` / `high` is given or a list does not parse.
ActionBounds datasetActionBounds(const Transitions& data, float low, float high);

/// Throws Error naming `owner` and the first observed entry of `actions` outside `bounds` (a bound the
/// data contradicts would silently clamp the repair), with what to do about it.
void requireObservedWithin(const ActionBounds& bounds, const MatrixF& actions, const ActionMask& mask,
                           const std::string& owner);

/// Writes `bounds` as the model attributes action_low / action_high (comma lists; absent when unknown).
void saveBounds(ModelState& state, const ActionBounds& bounds);
/// Reads what saveBounds wrote (unknown if absent); throws Error naming `owner` on a bad list.
ActionBounds loadBounds(const ModelState& state, const std::string& owner);

}  // namespace corimp
