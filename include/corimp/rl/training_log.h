#pragma once
// The learning curve of a training run (CSV for plots, JSON for scripts) and a progress line on
// stderr with steps/s and ETA.

#include <chrono>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace corimp {

/// \brief Rows of named numbers keyed by step, rewritten to disk after every record().
class TrainingLog {
 public:
  /// Writes `csvPath` and `jsonPath`. With `resume`, rows already in `csvPath` are kept, with the full
  /// precision of `jsonPath` where it has them (rows at or beyond `resumeStep` are dropped: they belong to
  /// work the resumed run will redo).
  TrainingLog(std::string csvPath, std::string jsonPath, std::string label, std::int64_t totalSteps,
              bool resume = false, std::int64_t resumeStep = 0);

  /// Appends one row (replacing the last if it is of the same step); the first row fixes the columns (a
  /// later missing column is written as NaN).
  void record(std::int64_t step, const std::vector<std::pair<std::string, double>>& values);

  /// Prints "<label> step k/N (p%)  r steps/s  ETA ...  <extra>" if `intervalSeconds` have passed
  /// since the last line (always when `force`); returns whether a line was due (printed unless quiet).
  bool progress(std::int64_t step, const std::string& extra, double intervalSeconds = 10.0, bool force = false);
  /// Whether progress() prints its lines (default) or only paces them.
  void setPrinting(bool print) { print_ = print; }

  /// steps per second since construction (or resume)
  double stepsPerSecond(std::int64_t step) const;

 private:
  void write() const;

  std::string csvPath_, jsonPath_, label_;
  std::int64_t totalSteps_;
  std::vector<std::string> columns_;  ///< "step" first
  std::vector<std::vector<double>> rows_;
  std::chrono::steady_clock::time_point start_, lastProgress_;
  std::int64_t startStep_ = 0;
  bool startStepSet_ = false;
  bool print_ = true;
};

}  // namespace corimp
