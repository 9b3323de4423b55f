#pragma once
// What fitting an imputer on a dataset means outside the imputer itself, shared by impute_dataset and
// train_imputer_node: the per-row context it sees, the provenance its model file records, and the
// repaired copy of the dataset.

#include <string>
#include <vector>

#include "corimp/data/transitions.h"
#include "corimp/impute/imputer.h"

namespace corimp {

/// The context kinds imputationContext accepts.
const std::vector<std::string>& imputationContextKinds();

/// Per-row context for imputers that use it: "transition" (s, s'), "state" (s; what a live node has)
/// or "none" (zero columns). Throws Error naming `kind` otherwise.
MatrixF imputationContext(const Transitions& data, const std::string& kind);

/// The attributes saveImputer records with a model fitted on `source` with context `kind`.
Metadata imputerProvenance(const std::string& source, const std::string& kind);

/// `data` with its missing actions filled by `imputer` (fitted, given `context`); the mask is kept,
/// since it still says which entries were measured, and metadata records the imputer and `source`.
Transitions repairedDataset(const Transitions& data, const Imputer& imputer, const MatrixF& context,
                            const std::string& source);

}  // namespace corimp
