#pragma once
// How a learned imputer's fit goes: each epoch as it ends (for a progress line or a topic), and the
// whole fit once it is over (for the tools' tables, JSON files and the model file).

#include <string>
#include <utility>
#include <vector>

#include "corimp/data/matrix.h"
#include "corimp/data/progress_hooks.h"

namespace corimp {

/// \brief One finished training epoch of a learned imputer (corimp, corimp_ctx).
struct EpochProgress {
  int epoch = 0;            ///< 1-based
  int max_epochs = 0;       ///< the cap; early stopping may end training sooner
  int patience = 0;         ///< early stopping ends training at best_epoch + patience
  double train_loss = 0.0;  ///< mean loss over the epoch's training batches
  double validation_loss = 0.0;
  double best_validation_loss = 0.0;  ///< of the weights kept so far
  int best_epoch = 0;
  double rows_per_second = 0.0;  ///< training rows through forward, backward and Adam this epoch
  double seconds = 0.0;          ///< since training started, validation included
};

/// What Imputer::fit reports to and polls: a stop keeps the best weights so far, as early stopping does.
using FitProgress = ProgressHooks<EpochProgress>;

/// \brief How a learned imputer's fit went; restored by load() from the model file where it keeps it.
struct FitReport {
  int epochs = 0;                     ///< epochs run
  int best_epoch = 0;                 ///< 1-based epoch whose weights were kept
  bool stopped_early = false;         ///< patience ran out before the epoch cap
  bool stop_requested = false;        ///< FitProgress::stop ended training (not kept in model files)
  bool closed_form = false;           ///< solved, not trained (corimp_seq's ridge map): no epochs
  double best_validation_loss = 0.0;  ///< loss of the kept weights on the validation split
  double test_rmse = 0.0;             ///< RMSE over the entries the model fills in the test split, kept weights
  Eigen::Index train_rows = 0;
  Eigen::Index validation_rows = 0;
  Eigen::Index test_rows = 0;
  double train_seconds = 0.0;    ///< time in training batches (forward, backward, Adam)
  double rows_per_second = 0.0;  ///< training rows processed per train_seconds
  /// The method's own numbers beyond these (corimp_ctx: its missing sets and context columns).
  std::vector<std::pair<std::string, double>> details;

  /// "closed form", "patience", "stop requested" or "epoch cap": what ended training.
  std::string stopReason() const {
    return closed_form ? "closed form" : stopped_early ? "patience" : stop_requested ? "stop requested" : "epoch cap";
  }
};

}  // namespace corimp
