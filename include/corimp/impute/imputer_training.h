#pragma once
// What fitting an imputer on a dataset means outside the imputer itself, shared by impute_dataset and
// train_imputer_node: the imputer settings both take (as flags and as params), the per-row context it
// sees, the provenance its model file records, and the repaired copy of the dataset.

#include <optional>
#include <string>
#include <vector>

#include "corimp/data/setting_rule.h"
#include "corimp/data/transitions.h"
#include "corimp/impute/imputer.h"
#include "corimp/impute/imputer_factory.h"

namespace corimp {

/// \brief How impute_dataset (a flag) and train_imputer_node (a private param) name one ImputerSettings field.
struct ImputerOption {
  const char* param;  ///< train_imputer_node's private param (config/train.yaml)
  const char* flag;   ///< impute_dataset's flag, its default shown in --help; null = a param of the node only
  const char* help;   ///< what impute_dataset --help says of the flag
  SettingRule rule = SettingRule::Unchecked;             ///< what a valid value is (checkImputerSettings)
  const std::vector<std::string>& (*names)() = nullptr;  ///< SettingRule::OneOf: the valid names

  /// the names a OneOf setting takes (none for another rule)
  std::vector<std::string> validNames() const { return names ? names() : std::vector<std::string>{}; }
};

/// Calls `visit(option, field)` for every ImputerSettings field, `field` being the member of `settings`
/// it sets, in impute_dataset's --help order. The tool's flags and the node's params are both made
/// from this one list.
template <class Visit>
void forEachImputerOption(ImputerSettings& settings, Visit&& visit) {
  using O = ImputerOption;
  using R = SettingRule;
  ImputerSettings& s = settings;
  visit(O{"seed", "--seed", "seed of every random choice (splits, init, shuffles)", R::AnyInteger}, s.seed);
  visit(O{"action_low", "--action-low",
          "lower bound of every action dim, learned imputers clamp to it (default nan: the dataset's own, from its "
          "metadata action_low / action_high or its env's action space; none for a log without them)",
          R::AnyNumber},
        s.action_low);
  visit(O{"action_high", "--action-high", "upper bound of every action dim (default nan: the dataset's own)",
          R::AnyNumber},
        s.action_high);
  visit(O{"knn_neighbors", "--knn-neighbors",
          "KNN: k; a donor sharing no observed dim with the row never counts (scikit-learn >= 1.6; "
          "1.2 averages such donors in when fewer than k others exist)",
          R::Count},
        s.knn_neighbors);
  visit(O{"mice_rounds", "--mice-rounds", "MICE: maximum rounds", R::Count}, s.mice_rounds);
  visit(O{"max_epochs", "--max-epochs",
          "CORIMP and corimp_ctx: epoch cap besides early stopping (ours; the paper stops on its patience of 35 only)",
          R::Count},
        s.max_epochs);
  visit(O{"patience", "--patience", "CORIMP and corimp_ctx: early-stopping patience in epochs", R::Count}, s.patience);
  visit(O{"hidden", "--hidden", "CORIMP: hidden layer width", R::Count}, s.hidden);
  visit(O{"lr", "--lr", "CORIMP: Adam learning rate", R::NonNegative}, s.lr);
  visit(O{"batch", "--batch", "CORIMP: minibatch rows", R::Count}, s.batch);
  visit(O{"context_hidden", "--context-hidden", "corimp_ctx: hidden layer width", R::Count}, s.context_hidden);
  visit(O{"context_lr", "--context-lr", "corimp_ctx: Adam learning rate", R::NonNegative}, s.context_lr);
  visit(O{"context_batch", "--context-batch", "corimp_ctx: minibatch rows", R::Count}, s.context_batch);
  visit(O{"uncertainty", "--uncertainty",
          "corimp_ctx: none, gaussian (a variance head: each filled entry's sigma, written as action_std) or "
          "ensemble (--ensemble-members such networks)",
          R::OneOf, uncertaintyNames},
        s.uncertainty);
  visit(O{"ensemble_members", "--ensemble-members", "corimp_ctx: networks of --uncertainty ensemble", R::Count},
        s.ensemble_members);
  visit(O{"mean_networks", "--mean-networks",
          "corimp_ctx (not --uncertainty ensemble): mean networks from different seeds whose mean fills the entries; "
          "with --uncertainty gaussian the variance network learns that mean's errors",
          R::Count},
        s.mean_networks);
  visit(O{"partial_rows", "--partial-rows",
          "corimp_ctx: train on the observed entries of every row, not only on the complete rows"},
        s.partial_rows);
  visit(O{"transition_deltas", "--transition-deltas",
          "corimp_ctx with --context transition: the network also sees s' - s (true or false)"},
        s.transition_deltas);
  visit(O{"time_view", "--time-view",
          "corimp_seq: the neighbours in time it reads: both (offline), past (for a live node in causal mode) or "
          "next_step (delayed mode)",
          R::OneOf, timeViewNames},
        s.time_view);
  visit(O{"sequence_model", "--sequence-model",
          "corimp_seq: mlp (corimp_ctx's network) or ridge (a linear map per action dim, its penalty picked on the "
          "validation entries; the one that carries to a real arm's bag it never saw)",
          R::OneOf, sequenceModelNames},
        s.sequence_model);
}

/// The impute_dataset flags that give `settings` (every option that has a flag, but the seed; a NaN bound is the
/// tool's default, "the data's own", and left out), spelt as the tool takes them: a switch off by default in
/// toolImputerSettings is a bare flag, any other option takes its value. The experiment's plan builds each
/// repair's command from it, so a renamed or added flag reaches every plan.
std::vector<std::string> imputerFlags(const ImputerSettings& settings);

/// The first setting whose value breaks its rule (firstBrokenRule of the table); none if all keep theirs.
std::optional<SettingBreak> brokenImputerRule(const ImputerSettings& settings);

/// Throws Error on the first setting brokenImputerRule finds, naming its param, its flag, the rule and the value:
/// what impute_dataset and train_imputer_node refuse, before any work (an experiment's `imputer:` section refuses
/// the same at its key).
void checkImputerSettings(const ImputerSettings& settings);

/// The context kinds imputationContext accepts.
const std::vector<std::string>& imputationContextKinds();

/// Per-row context for imputers that use it: "transition" (s, s'), "state" (s; what a live node has)
/// or "none" (zero columns). Throws Error naming `kind` otherwise.
MatrixF imputationContext(const Transitions& data, const std::string& kind);

/// What impute_dataset and train_imputer_node start from: ImputerSettings' defaults (the paper's for
/// CORIMP) with corimp_ctx's transition deltas on.
ImputerSettings toolImputerSettings();

/// What an experiment's repairs start from: toolImputerSettings with corimp_ctx's sigma (gaussian) and its
/// training on partial rows, as the presets use them.
ImputerSettings experimentImputerSettings();

/// `settings` for an imputer fitted on context `kind`: transition deltas only where there is a transition.
ImputerSettings settingsForContext(ImputerSettings settings, const std::string& kind);

/// The attributes saveImputer records with a model fitted on `source` with context `kind`; a model that sees
/// the states also keeps their layout (`data`'s metadata state_layout), which a live node checks its own against.
Metadata imputerProvenance(const std::string& source, const std::string& kind, const Metadata& data);

/// \brief What repairedDataset left to its fallback.
struct RepairFallback {
  std::string method;  ///< the fallback's name ("interpolate")
  long rows = 0;       ///< incomplete rows the imputer cannot fill (Imputer::fillsRow), filled by the fallback
};

/// `data` with its missing actions filled by `imputer` (fitted, given `context`, on rows in time order split
/// into `data`'s episodes); the mask is kept, since it still says which entries were measured, and metadata
/// records the imputer and `source`. An imputer with uncertainty also gives action_std; any other leaves none.
/// Rows the imputer cannot fill (CORIMP's, where one of its input dims is missing, as in a log's own gaps) are
/// filled by linear interpolation in time, counted in `fallback` and in the metadata (imputed_fallback).
Transitions repairedDataset(const Transitions& data, const Imputer& imputer, const MatrixF& context,
                            const std::string& source, RepairFallback* fallback = nullptr);

}  // namespace corimp
