#pragma once
// Builds imputers by method name and restores saved ones, so tools and nodes never name a class.

#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "corimp/data/transitions.h"
#include "corimp/impute/action_bounds.h"
#include "corimp/impute/context_corimp_imputer.h"
#include "corimp/impute/corimp_imputer.h"
#include "corimp/impute/imputer.h"
#include "corimp/impute/sequence_corimp_imputer.h"

namespace corimp {

/// \brief What impute_dataset's flags and train_imputer_node's params set (one field each, see
/// forEachImputerOption); makeImputer builds each method's own settings from them. Defaults are the
/// methods' own (the paper's).
struct ImputerSettings {
  std::uint64_t seed = 0;
  /// lower / upper bound of every action dim, learned imputers clamp to them; NaN = the dataset's own
  /// (datasetActionBounds: its metadata, or its env's action space; none for a robot log without limits)
  float action_low = std::numeric_limits<float>::quiet_NaN();
  float action_high = std::numeric_limits<float>::quiet_NaN();
  /// the bounds resolved for the data at hand (datasetActionBounds); when unknown, action_low / action_high
  /// for every dim if they are finite
  ActionBounds bounds;
  int knn_neighbors = 5;  ///< KNN: k
  int mice_rounds = 10;   ///< MICE: maximum rounds
  // CORIMP and corimp_ctx train alike: these two serve both.
  int max_epochs = EarlyStoppingConfig{}.max_epochs;
  int patience = EarlyStoppingConfig{}.patience;
  int hidden = CorimpConfig{}.hidden;                               ///< CORIMP's hidden width
  float lr = CorimpConfig{}.training.learning_rate;                 ///< CORIMP's Adam learning rate
  int batch = CorimpConfig{}.training.batch;                        ///< CORIMP's minibatch rows
  int context_hidden = ContextCorimpConfig{}.hidden;                ///< corimp_ctx's hidden width
  float context_lr = ContextCorimpConfig{}.training.learning_rate;  ///< corimp_ctx's learning rate
  int context_batch = ContextCorimpConfig{}.training.batch;         ///< corimp_ctx's minibatch rows
  std::string uncertainty = "none";                                 ///< corimp_ctx: none, gaussian or ensemble
  int ensemble_members = ContextCorimpConfig{}.ensemble_members;    ///< corimp_ctx: networks of an ensemble
  int mean_networks = ContextCorimpConfig{}.mean_networks;          ///< corimp_ctx: mean networks averaged
  bool partial_rows = ContextCorimpConfig{}.partial_rows;           ///< corimp_ctx: train on partial rows too
  /// corimp_ctx: the context is a transition (s, s'), and the network also sees s' - s (on in the tools, which
  /// turn it off for other contexts: toolImputerSettings, settingsForContext)
  bool transition_deltas = ContextCorimpConfig{}.transition_deltas;
  /// corimp_seq: the neighbours in time it may read: both (offline), past (a live causal node) or next_step
  /// (a live delayed node)
  std::string time_view = "both";
  /// corimp_seq: what maps its inputs to a filled entry: mlp or ridge (per dim, closed form)
  std::string sequence_model = "mlp";
};

/// CORIMP's settings from `settings` (its dropout and Huber delta stay the paper's).
CorimpConfig corimpConfig(const ImputerSettings& settings);
/// corimp_ctx's settings from `settings`.
ContextCorimpConfig contextCorimpConfig(const ImputerSettings& settings);
/// corimp_seq's settings from `settings` (corimp_ctx's width, learning rate and batch).
SequenceCorimpConfig sequenceCorimpConfig(const ImputerSettings& settings);

/// The method names makeImputer accepts, in the order the RMSE table prints them.
std::vector<std::string> imputerMethods();

/// A new, unfitted imputer; throws Error listing the valid names if `method` is unknown.
std::unique_ptr<Imputer> makeImputer(const std::string& method, const ImputerSettings& settings = {});

/// Writes a fitted imputer to `path` (atomic), with `extra` attributes (provenance) added.
void saveImputer(const Imputer& imputer, const std::string& path, const Metadata& extra = {});

/// Reads a file written by saveImputer and returns the fitted imputer it holds.
std::unique_ptr<Imputer> loadImputer(const std::string& path);
/// The fitted imputer `state` (readModelFile of `path`) holds; errors name `path`.
std::unique_ptr<Imputer> loadImputer(const ModelState& state, const std::string& path);

}  // namespace corimp
