#pragma once
// Turns a MissingSpec into an ActionMask, deterministically from the spec's seed.

#include "corimp/data/matrix.h"
#include "corimp/data/transitions.h"
#include "corimp/missing/missing_spec.h"

namespace corimp {

/// A rows x action_dim mask (1 = observed) drawn from `spec`; the same spec gives the same mask.
ActionMask generateMask(const MissingSpec& spec, Eigen::Index rows, int action_dim);

/// Drops the entries `spec` selects from `data` (on top of any already missing), writes 0.0 there,
/// and records the spec in `data.metadata["missing_spec"]`.
void applyMissing(Transitions& data, const MissingSpec& spec);

}  // namespace corimp
