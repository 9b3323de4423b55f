#pragma once
// How a reader settles the action mask, shared by the D4RL and Minari readers so that both formats
// read a file's missing entries the same way.

#include <string>

#include "corimp/data/hdf5_dataset.h"
#include "corimp/data/transitions.h"

namespace corimp {

/// With `had_mask` (data.action_mask read from the file): masked actions become 0.0 unless the data
/// was repaired (holdsImputedValues). Without: `missing_as` builds the mask from the actions' values;
/// a NaN action with MissingAs::None is an Error naming `path` that says which flag to pass.
void settleActionMask(Transitions& data, bool had_mask, MissingAs missing_as, const std::string& path);

}  // namespace corimp
