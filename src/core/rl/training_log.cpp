#include "corimp/rl/training_log.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>

#include <nlohmann/json.hpp>

#include "corimp/data/atomic_file.h"
#include "corimp/data/error.h"
#include "corimp/data/json_file.h"

namespace corimp {
namespace {

std::vector<std::string> splitCsv(const std::string& line) {
  std::vector<std::string> fields;
  std::stringstream stream(line);
  for (std::string field; std::getline(stream, field, ',');) fields.push_back(field);
  return fields;
}

std::string duration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "?";
  const long total = static_cast<long>(seconds);
  char text[32];
  std::snprintf(text, sizeof text, "%ldh%02ldm%02lds", total / 3600, total / 60 % 60, total % 60);
  return text;
}

}  // namespace

TrainingLog::TrainingLog(std::string csvPath, std::string jsonPath, std::string label, std::int64_t totalSteps,
                         bool resume, std::int64_t resumeStep)
    : csvPath_(std::move(csvPath)),
      jsonPath_(std::move(jsonPath)),
      label_(std::move(label)),
      totalSteps_(totalSteps),
      start_(std::chrono::steady_clock::now()),
      lastProgress_(start_) {
  if (!resume) return;
  std::ifstream in(csvPath_);
  std::string line;
  if (!in || !std::getline(in, line)) return;
  columns_ = splitCsv(line);
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    const std::vector<std::string> fields = splitCsv(line);
    if (fields.size() != columns_.size())
      throw Error(csvPath_ + ": row with " + std::to_string(fields.size()) + " fields, header has " +
                  std::to_string(columns_.size()));
    std::vector<double> row;
    for (const std::string& field : fields) row.push_back(std::stod(field));
    rows.push_back(row);
  }
  // The CSV holds 6 digits; the JSON every bit, so the resumed curve is the uninterrupted one's. Its rows are
  // taken where their step matches (a kill between the two writes leaves the JSON a row behind).
  const nlohmann::json saved = nlohmann::json::parse(std::ifstream(jsonPath_), nullptr, false);
  if (saved.is_object() && saved.contains("rows") && saved["rows"].is_array()) {
    const nlohmann::json& jsonRows = saved["rows"];
    for (std::size_t r = 0; r < rows.size() && r < jsonRows.size(); ++r) {
      const nlohmann::json& entry = jsonRows[r];
      if (!entry.is_object() || entry.value("step", -1.0) != rows[r][0]) continue;
      for (std::size_t c = 1; c < columns_.size(); ++c) {
        const auto value = entry.find(columns_[c]);
        if (value != entry.end()) rows[r][c] = value->is_number() ? value->get<double>() : NAN;
      }
    }
  }
  for (const auto& row : rows) {
    if (row[0] < static_cast<double>(resumeStep) - 0.5) rows_.push_back(row);
  }
}

void TrainingLog::record(std::int64_t step, const std::vector<std::pair<std::string, double>>& values) {
  if (columns_.empty()) {
    columns_.push_back("step");
    for (const auto& [name, value] : values) columns_.push_back(name);
  }
  std::vector<double> row(columns_.size(), std::numeric_limits<double>::quiet_NaN());
  row[0] = static_cast<double>(step);
  for (const auto& [name, value] : values) {
    for (std::size_t c = 1; c < columns_.size(); ++c) {
      if (columns_[c] == name) row[c] = value;
    }
  }
  // A run resumed from its last step evaluates that step again: the row is replaced, not repeated.
  if (!rows_.empty() && rows_.back()[0] == row[0]) rows_.pop_back();
  rows_.push_back(std::move(row));
  write();
}

void TrainingLog::write() const {
  std::ostringstream csv;
  for (std::size_t c = 0; c < columns_.size(); ++c) csv << (c ? "," : "") << columns_[c];
  csv << "\n";
  char number[32];
  for (const auto& row : rows_) {
    for (std::size_t c = 0; c < row.size(); ++c) {
      std::snprintf(number, sizeof number, c == 0 ? "%.0f" : "%.6g", row[c]);
      csv << (c ? "," : "") << number;
    }
    csv << "\n";
  }
  writeFileAtomically(csvPath_, csv.str());
  nlohmann::json json = nlohmann::json::array();
  for (const auto& row : rows_) {
    nlohmann::json entry;
    for (std::size_t c = 0; c < row.size(); ++c)
      entry[columns_[c]] = std::isfinite(row[c]) ? nlohmann::json(row[c]) : nlohmann::json();
    json.push_back(entry);
  }
  writeJsonFile(jsonPath_, {{"label", label_}, {"total_steps", totalSteps_}, {"rows", json}}, 1);
}

double TrainingLog::stepsPerSecond(std::int64_t step) const {
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  return seconds > 0 ? static_cast<double>(step - startStep_) / seconds : 0.0;
}

bool TrainingLog::progress(std::int64_t step, const std::string& extra, double intervalSeconds, bool force) {
  if (!startStepSet_) {
    startStep_ = step;
    startStepSet_ = true;
    start_ = std::chrono::steady_clock::now();
  }
  const auto now = std::chrono::steady_clock::now();
  if (!force && std::chrono::duration<double>(now - lastProgress_).count() < intervalSeconds) return false;
  lastProgress_ = now;
  if (!print_) return true;
  const double rate = stepsPerSecond(step);
  const double eta = rate > 0 ? static_cast<double>(totalSteps_ - step) / rate : INFINITY;
  std::fprintf(stderr, "%s step %ld/%ld (%.1f%%)  %.0f steps/s  ETA %s  %s\n", label_.c_str(), long(step),
               long(totalSteps_), 100.0 * static_cast<double>(step) / static_cast<double>(totalSteps_), rate,
               duration(eta).c_str(), extra.c_str());
  return true;
}

}  // namespace corimp
