#pragma once
// The results table of a run: one row per cell with every setting, the repair's RMSE and the agent's
// score, read from the files the steps left (corruption / imputation JSON, the agent's summary.json).

#include <nlohmann/json.hpp>
#include <string>

#include "corimp/experiment/plan.h"

namespace corimp::experiment {

/// results.csv's columns, in order (scripts/experiment_report.py reads them by name).
const std::vector<std::string>& resultColumns();

/// One JSON object per cell (keys: resultColumns(); dims and rmse_per_dim as lists, numbers or null).
nlohmann::json collectResults(const Plan& plan, const nlohmann::json& run_info);

/// Writes DIR/results.csv and DIR/results.json (`run_info` — experiment, commit, versions, times — is
/// copied into the JSON) atomically.
void writeResults(const Plan& plan, const nlohmann::json& run_info);

}  // namespace corimp::experiment
