#include "corimp/impute/early_stopping.h"

#include <algorithm>
#include <chrono>
#include <limits>
#include <numeric>
#include <vector>

#include "corimp/data/error.h"
#include "corimp/nn/adam.h"

namespace corimp {
namespace {

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

}  // namespace

FitReport trainWithEarlyStopping(const std::string& method, const EarlyStoppingConfig& config,
                                 const EarlyStoppingTask& task, nn::Mlp& net, nn::Mlp& scratch, std::mt19937_64& rng,
                                 const FitProgress& progress) {
  if (config.batch < 1 || config.max_epochs < 1) throw Error(method + ": batch and max_epochs must be positive");
  nn::AdamOptions adamOptions;
  adamOptions.learning_rate = config.learning_rate;
  nn::Adam adam(net.parameters(), adamOptions);
  nn::Mlp& best = scratch;

  FitReport report;
  report.train_rows = task.train_rows;
  report.best_validation_loss = std::numeric_limits<double>::infinity();
  const Eigen::Index batch = config.batch;
  // Positions into the imputer's training rows; the shuffles build on each other, epoch after epoch.
  std::vector<Eigen::Index> order(static_cast<std::size_t>(task.train_rows));
  std::iota(order.begin(), order.end(), 0);
  const auto start = Clock::now();
  double validationLoss = 0.0;
  for (int epoch = 1; epoch <= config.max_epochs; ++epoch) {
    std::shuffle(order.begin(), order.end(), rng);
    const auto epochStart = Clock::now();
    double lossSum = 0.0;
    for (Eigen::Index first = 0; first < task.train_rows; first += batch) {
      const Eigen::Index rows = std::min(batch, task.train_rows - first);
      lossSum += rows * task.train_batch(order.data() + first, rows);
      net.backward();
      adam.step();
    }
    const double epochSeconds = secondsSince(epochStart);
    report.train_seconds += epochSeconds;
    report.epochs = epoch;
    validationLoss = task.validation_loss();
    if (validationLoss < report.best_validation_loss) {
      report.best_validation_loss = validationLoss;
      report.best_epoch = epoch;
      best.copyParametersFrom(net);
    }
    EpochProgress status;
    status.epoch = epoch;
    status.max_epochs = config.max_epochs;
    status.patience = config.patience;
    status.train_loss = lossSum / static_cast<double>(task.train_rows);
    status.validation_loss = validationLoss;
    status.best_validation_loss = report.best_validation_loss;
    status.best_epoch = report.best_epoch;
    status.rows_per_second = epochSeconds > 0.0 ? static_cast<double>(task.train_rows) / epochSeconds : 0.0;
    status.seconds = secondsSince(start);
    progress.tell(status);
    if (epoch - report.best_epoch >= config.patience) {
      report.stopped_early = epoch < config.max_epochs;
      break;
    }
    if (progress.stopRequested()) {
      report.stop_requested = true;
      break;
    }
  }
  if (report.best_epoch == 0)
    throw Error(method + ": the validation loss was never finite in " + std::to_string(report.epochs) +
                " epochs (last: " + std::to_string(validationLoss) + "), so there are no trained weights to keep; " +
                "check the actions for huge or infinite values, or lower the learning rate");
  net.copyParametersFrom(best);
  report.rows_per_second =
      report.train_seconds > 0.0 ? static_cast<double>(report.epochs) * task.train_rows / report.train_seconds : 0.0;
  return report;
}

}  // namespace corimp
