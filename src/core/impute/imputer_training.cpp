#include "corimp/impute/imputer_training.h"

#include "corimp/data/error.h"

namespace corimp {

const std::vector<std::string>& imputationContextKinds() {
  static const std::vector<std::string> kinds = {"transition", "state", "none"};
  return kinds;
}

MatrixF imputationContext(const Transitions& data, const std::string& kind) {
  if (kind == "none") return MatrixF(data.rows(), 0);
  if (kind == "state") return data.observations;
  if (kind != "transition") throw Error("context '" + kind + "': expected transition, state or none");
  MatrixF transition(data.rows(), 2 * data.stateDim());
  transition << data.observations, data.next_observations;
  return transition;
}

ImputerSettings toolImputerSettings() {
  ImputerSettings settings;
  settings.transition_deltas = true;
  return settings;
}

ImputerSettings settingsForContext(ImputerSettings settings, const std::string& kind) {
  settings.transition_deltas = settings.transition_deltas && kind == "transition";
  return settings;
}

Metadata imputerProvenance(const std::string& source, const std::string& kind) {
  return {{"trained_on", source}, {"context", kind}};
}

Transitions repairedDataset(const Transitions& data, const Imputer& imputer, const MatrixF& context,
                            const std::string& source) {
  Transitions repaired = data;
  // A new repair's sigma replaces an earlier one's; without uncertainty, none describes the new values.
  repaired.action_std.resize(0, 0);
  if (imputer.givesStd())
    repaired.actions = imputer.imputeWithStd(data.actions, data.action_mask, context, repaired.action_std);
  else
    repaired.actions = imputer.impute(data.actions, data.action_mask, context);
  repaired.metadata["imputed_by"] = imputer.name();
  repaired.metadata["imputed_from"] = source;
  return repaired;
}

}  // namespace corimp
