#pragma once
// Builds imputers by method name and restores saved ones, so tools and nodes never name a class.

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "corimp/data/transitions.h"
#include "corimp/impute/imputer.h"

namespace corimp {

/// \brief One finished training epoch of a learned imputer (corimp, corimp_ctx).
struct EpochProgress {
  int epoch = 0;                      ///< 1-based
  int max_epochs = 0;                 ///< the cap; early stopping may end training sooner
  double train_loss = 0.0;            ///< mean Huber loss over the epoch's training batches
  double validation_loss = 0.0;
  double best_validation_loss = 0.0;  ///< of the weights kept so far
  int best_epoch = 0;
};

/// \brief Settings of every imputer; each method reads the fields it needs. Defaults are the paper's.
struct ImputerOptions {
  std::uint64_t seed = 0;
  float action_low = -1.0f;   ///< lower bound of every action dim (outputs are clamped to it)
  float action_high = 1.0f;   ///< upper bound of every action dim
  bool verbose = false;       ///< progress lines on stderr while fitting

  int knn_neighbors = 5;      ///< KNN: k

  int mice_max_iter = 10;     ///< MICE: rounds
  double mice_tol = 1e-3;     ///< MICE: scikit-learn's tol (scaled by max |observed|)

  int corimp_hidden = 1024;   ///< CORIMP: width of each of the two hidden layers
  float corimp_dropout = 0.1f;
  float corimp_lr = 1e-4f;
  int corimp_batch = 1024;
  float corimp_huber_delta = 1.0f;
  int corimp_patience = 35;   ///< epochs without validation improvement before stopping
  int corimp_max_epochs = 1000;

  int context_hidden = 256;   ///< CORIMP with context (corimp_ctx): hidden width; batch, Huber,
  float context_lr = 1e-3f;   ///< patience and epoch cap are CORIMP's

  /// Optional: learned imputers call it after every epoch (progress for a node or a bar); returning
  /// false ends training there, as early stopping does (best weights kept). Not saved with a model.
  std::function<bool(const EpochProgress&)> on_epoch;
};

/// The method names makeImputer accepts, in the order the RMSE table prints them.
std::vector<std::string> imputerMethods();

/// A new, unfitted imputer; throws Error listing the valid names if `method` is unknown.
std::unique_ptr<Imputer> makeImputer(const std::string& method, const ImputerOptions& options = {});

/// Writes a fitted imputer to `path` (atomic), with `extra` attributes (provenance) added.
void saveImputer(const Imputer& imputer, const std::string& path, const Metadata& extra = {});

/// Reads a file written by saveImputer and returns the fitted imputer it holds.
std::unique_ptr<Imputer> loadImputer(const std::string& path);

}  // namespace corimp
