#include "corimp/experiment/results_table.h"

#include <fstream>
#include <iomanip>
#include <map>
#include <sstream>

#include "corimp/data/atomic_file.h"
#include "corimp/data/error.h"
#include "corimp/data/json_file.h"
#include "corimp/data/text.h"
#include "corimp/experiment/step_runner.h"

namespace corimp::experiment {
namespace {

nlohmann::json readJsonOrNull(const std::string& path) {
  if (path.empty()) return nullptr;
  std::ifstream file(path);
  if (!file) return nullptr;
  try {
    return nlohmann::json::parse(file);
  } catch (const nlohmann::json::exception&) {
    return nullptr;
  }
}

/// Each step with its status, read once per table: steps are shared by many cells.
using StepStatuses = std::map<std::string, std::pair<const Step*, StepStatus>>;

/// Where the cell stands: done, failed (with the first failing step's line) or pending.
void addStatus(const StepStatuses& statuses, const Cell& cell, nlohmann::json& row) {
  row["status"] = "done";
  row["error"] = "";
  for (const std::string& id : cell.step_ids) {
    const auto& [step, status] = statuses.at(id);
    if (status.state == StepState::Done) continue;
    row["status"] = status.state == StepState::Failed ? "failed" : "pending";
    if (status.state == StepState::Failed) row["error"] = step->kind + " step " + step->id + ": " + status.error;
    return;
  }
}

void addRepair(const Cell& cell, nlohmann::json& row) {
  const nlohmann::json corruption = readJsonOrNull(cell.corrupt_json);
  row["dims"] = cell.dims.list;
  if (corruption.is_object()) row["dims"] = corruption["spec"].value("dims", std::vector<int>{});
  for (const char* key : {"rmse", "rmse_per_dim", "missing_entries", "impute_seconds"}) row[key] = nullptr;
  const nlohmann::json repair = readJsonOrNull(cell.impute_json);
  if (!repair.is_object() || !repair.contains("results") || repair["results"].empty()) return;
  const nlohmann::json& result = repair["results"][0];
  row["rmse"] = result.value("rmse", nlohmann::json());
  nlohmann::json per_dim = nlohmann::json::array();
  for (const int dim : row["dims"]) {
    const nlohmann::json& value = result["rmse_per_dim"].at(static_cast<std::size_t>(dim));
    per_dim.push_back(value);
  }
  row["rmse_per_dim"] = per_dim;
  row["missing_entries"] = result.value("missing_entries", nlohmann::json());
  row["impute_seconds"] = result.value("fit_seconds", 0.0) + result.value("impute_seconds", 0.0);
}

void addAgent(const Cell& cell, nlohmann::json& row) {
  for (const char* key : {"final_score", "best_score", "train_hours"}) row[key] = nullptr;
  if (cell.agent.empty()) return;
  const nlohmann::json summary = readJsonOrNull(cell.agent_dir + "/summary.json");
  if (!summary.is_object()) return;
  row["final_score"] = summary.value("final_score", nlohmann::json());
  row["best_score"] = summary.value("best_score", nlohmann::json());
  row["train_hours"] = summary.value("wall_seconds", 0.0) / 3600.0;
}

std::string csvField(const nlohmann::json& value) {
  std::string text;
  if (value.is_null()) return "";
  if (value.is_string()) {
    text = value.get<std::string>();
  } else if (value.is_array()) {
    std::vector<std::string> items;
    for (const nlohmann::json& item : value) items.push_back(csvField(item));
    text = joined(items, ";");
  } else if (value.is_number_float()) {
    std::ostringstream stream;
    stream << std::setprecision(8) << value.get<double>();
    text = stream.str();
  } else {
    text = value.dump();
  }
  if (text.find_first_of(",\"\n") == std::string::npos) return text;
  std::string quoted = "\"";
  for (const char c : text) quoted += c == '"' ? std::string("\"\"") : std::string(1, c == '\n' ? ' ' : c);
  return quoted + "\"";
}

}  // namespace

const std::vector<std::string>& resultColumns() {
  static const std::vector<std::string> columns = {
      "cell",       "grid",        "env",          "quality",        "dataset",         "dataset_size",   "dim_count",
      "dims",       "rate",        "pattern",      "method",         "agent",           "seed",           "steps",
      "status",     "error",       "rmse",         "rmse_per_dim",   "missing_entries", "impute_seconds", "final_score",
      "best_score", "train_hours", "dataset_file", "corrupted_file", "imputed_file",    "agent_dir",      "commit",
      "version"};
  return columns;
}

nlohmann::json collectResults(const Plan& plan, const nlohmann::json& run_info) {
  StepStatuses statuses;
  for (const Step& step : plan.steps) statuses[step.id] = {&step, readStepStatus(plan, step)};
  nlohmann::json rows = nlohmann::json::array();
  for (const Cell& cell : plan.cells) {
    nlohmann::json row = {{"cell", cell.id},
                          {"grid", cell.grid},
                          {"env", cell.env},
                          {"quality", cell.quality},
                          {"dataset", cell.dataset_kind == "ros" ? "rosbag" : cell.dataset_kind},
                          {"dataset_size", cell.dataset_size},
                          {"dim_count", cell.dims.count},
                          {"rate", cell.rate},
                          {"pattern", cell.pattern},
                          {"method", cell.method},
                          {"agent", cell.agent},
                          {"seed", cell.seed},
                          {"steps", cell.steps},
                          {"dataset_file", cell.dataset_file},
                          {"corrupted_file", cell.corrupted_file},
                          {"imputed_file", cell.imputed_file},
                          {"agent_dir", cell.agent_dir},
                          {"commit", run_info.value("commit", "")},
                          {"version", run_info.value("version", "")}};
    addStatus(statuses, cell, row);
    addRepair(cell, row);
    addAgent(cell, row);
    rows.push_back(std::move(row));
  }
  return rows;
}

void writeResults(const Plan& plan, const nlohmann::json& run_info) {
  const nlohmann::json rows = collectResults(plan, run_info);
  std::ostringstream csv;
  csv << joined(resultColumns()) << "\n";
  for (const nlohmann::json& row : rows) {
    std::vector<std::string> fields;
    for (const std::string& column : resultColumns()) fields.push_back(csvField(row.value(column, nlohmann::json())));
    csv << joined(fields) << "\n";
  }
  writeFileAtomically(plan.out_dir + "/results.csv", csv.str());
  nlohmann::json json = run_info;
  json["cells"] = rows;
  writeJsonFile(plan.out_dir + "/results.json", json, 1);
}

}  // namespace corimp::experiment
