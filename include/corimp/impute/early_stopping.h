#pragma once
// The one training loop of the learned imputers (CORIMP, corimp_ctx), the paper's: Adam on minibatches
// of a fresh shuffle of the training rows every epoch (PyTorch's DataLoader(shuffle=True,
// drop_last=False)), the validation loss after every epoch, the best epoch's weights kept, and early
// stopping once the validation loss has not improved for `patience` epochs. What a batch holds and how
// its loss is taken are the imputer's, passed in as EarlyStoppingTask.

#include <functional>
#include <random>
#include <string>

#include "corimp/impute/fit_report.h"
#include "corimp/nn/mlp.h"

namespace corimp {

/// \brief How a learned imputer's network is trained; the defaults are the paper's (section 4).
struct EarlyStoppingConfig {
  float learning_rate = 1e-4f;  ///< Adam's (first, so `EarlyStoppingConfig{1e-3f}` changes only it)
  int batch = 1024;             ///< minibatch rows; an epoch's last batch may be shorter
  float huber_delta = 1.0f;
  int patience = 35;      ///< epochs without validation improvement before stopping
  int max_epochs = 1000;  ///< ours, not the paper's (which stops on its patience only)
};

/// \brief The imputer's side of training: its batches and its validation loss.
struct EarlyStoppingTask {
  Eigen::Index train_rows = 0;
  /// One batch: the training rows at positions `order[0..rows)` (0-based indices into the imputer's
  /// training rows) through net.forward(Mode::Train), dLoss/dOutput written to net.outputGradient();
  /// returns the batch's mean loss. The trainer then runs backward and the Adam step.
  std::function<double(const Eigen::Index* order, Eigen::Index rows)> train_batch;
  /// The loss of the current weights on the validation split.
  std::function<double()> validation_loss;
};

/// Trains `net` on `task` until early stopping, config.max_epochs or `progress`'s stop (polled after
/// every epoch, once the epoch was reported), `rng` shuffling the training order; `net` ends with the
/// best epoch's weights, `scratch` (a network of the same shape) is overwritten. Returns the training
/// fields of FitReport (epochs, best epoch and loss, why it stopped, time); throws Error naming
/// `method` if the configuration is unusable or no epoch had a finite validation loss (the "best"
/// weights would then be untrained).
FitReport trainWithEarlyStopping(const std::string& method, const EarlyStoppingConfig& config,
                                 const EarlyStoppingTask& task, nn::Mlp& net, nn::Mlp& scratch, std::mt19937_64& rng,
                                 const FitProgress& progress);

}  // namespace corimp
