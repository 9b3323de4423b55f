// impute_dataset IN OUT --method M: fills missing actions with an imputer and prints the RMSE table.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <type_traits>

#include "corimp/data/hdf5_dataset.h"
#include "corimp/data/text.h"
#include "corimp/impute/imputer_factory.h"
#include "corimp/impute/imputer_training.h"
#include "corimp/metrics/calibration.h"
#include "corimp/metrics/rmse.h"
#include "tool_support.h"

namespace {

double secondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

/// OUT itself for one method; "<stem>-<method><ext>" for each of several.
std::string outputPath(const std::string& out, const std::string& method, bool several) {
  if (!several) return out;
  const size_t dot = out.rfind('.');
  const size_t slash = out.rfind('/');
  const bool has_ext = dot != std::string::npos && (slash == std::string::npos || dot > slash);
  return has_ext ? out.substr(0, dot) + "-" + method + out.substr(dot) : out + "-" + method;
}

/// A learned imputer's epochs on stderr, at most one line a second (every epoch when `everyEpoch`):
/// where the fit is, how fast, and when early stopping ends it if the validation loss stops improving.
corimp::FitProgress progressPrinter(const std::string& method, bool everyEpoch) {
  auto pace = std::make_shared<corimp::tools::ProgressPace>(everyEpoch ? 0.0 : 1.0);
  corimp::FitProgress progress;
  progress.report = [method, pace](const corimp::EpochProgress& p) {
    if (!pace->due()) return;
    const double perEpoch = p.seconds / p.epoch;
    const int stopAt = std::min(p.max_epochs, p.best_epoch + p.patience);
    std::fprintf(stderr,
                 "impute_dataset: %s epoch %d/%d  train %.5f  val %.5f  best %.5f @ %d  %.0f rows/s  %.2f s/epoch  "
                 "stops at epoch %d (ETA %.0f s) unless it improves\n",
                 method.c_str(), p.epoch, p.max_epochs, p.train_loss, p.validation_loss, p.best_validation_loss,
                 p.best_epoch, p.rows_per_second, perEpoch, stopAt, std::max(0, stopAt - p.epoch) * perEpoch);
  };
  return progress;
}

/// The table's second line for a learned imputer, and the same numbers for --json.
nlohmann::json reportFit(const std::string& method, const corimp::FitReport& r) {
  std::string details;
  char number[32];
  for (const auto& [name, value] : r.details) {
    std::snprintf(number, sizeof number, "%g", value);
    details += ", " + name + " " + number;
  }
  if (r.closed_form)  // solved, not trained: no epochs to tell
    std::printf(
        "         %s: closed form, validation loss %.6f, test-split rmse %.5f, %ld/%ld/%ld train/val/test rows%s\n",
        method.c_str(), r.best_validation_loss, r.test_rmse, long(r.train_rows), long(r.validation_rows),
        long(r.test_rows), details.c_str());
  else
    std::printf(
        "         %s: %d epochs (best %d, ended by %s), validation loss %.6f, test-split rmse %.5f, "
        "%ld/%ld/%ld train/val/test rows, %.0f rows/s%s\n",
        method.c_str(), r.epochs, r.best_epoch, r.stopReason().c_str(), r.best_validation_loss, r.test_rmse,
        long(r.train_rows), long(r.validation_rows), long(r.test_rows), r.rows_per_second, details.c_str());
  nlohmann::json json = {{"epochs", r.epochs},
                         {"best_epoch", r.best_epoch},
                         {"stopped_early", r.stopped_early},
                         {"stop_reason", r.stopReason()},
                         {"best_validation_loss", r.best_validation_loss},
                         {"test_rmse", r.test_rmse},
                         {"train_rows", r.train_rows},
                         {"validation_rows", r.validation_rows},
                         {"test_rows", r.test_rows},
                         {"train_seconds", r.train_seconds},
                         {"rows_per_second", r.rows_per_second}};
  for (const auto& [name, value] : r.details) json[name] = value;
  return json;
}

/// How well the repaired file's action_std describes its errors (a line under the table, and --json).
nlohmann::json reportCalibration(const corimp::Transitions& repaired, const corimp::Transitions& truth) {
  const corimp::CalibrationReport c =
      corimp::missingCalibration(repaired.actions, truth.actions, repaired.action_mask, repaired.action_std);
  std::printf(
      "           sigma: %.1f%% of missing entries within 1 sigma, %.1f%% within 2 (a calibrated Gaussian: "
      "68.3%%, 95.4%%); rmse of the 10%% most certain %.5f, of the 10%% least certain %.5f; mean sigma %.5f\n",
      100 * c.within_1std, 100 * c.within_2std, c.rmse_most_certain, c.rmse_least_certain, c.mean_std);
  return {{"entries", c.entries},
          {"within_1std", c.within_1std},
          {"within_2std", c.within_2std},
          {"rmse_most_certain", c.rmse_most_certain},
          {"rmse_least_certain", c.rmse_least_certain},
          {"mean_std", c.mean_std}};
}

std::vector<std::string> parseMethods(const std::string& text) {
  if (text == "all") return corimp::imputerMethods();
  std::vector<std::string> methods;
  std::stringstream parts(text);
  for (std::string m; std::getline(parts, m, ',');)
    if (!m.empty()) methods.push_back(m);
  return methods;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Fill missing actions of a dataset (action_mask kept) and report RMSE against ground truth",
               "impute_dataset"};
  std::string in, out, method_text, truth_path, model_in, model_out, model_dir, json_path, missing_as;
  corimp::ImputerSettings settings = corimp::toolImputerSettings();
  std::string context_kind;
  int gzip = 0;
  app.add_option("in", in, "dataset with missing actions (.hdf5)")->required();
  app.add_option("out", out, "repaired dataset; with several methods, one file per method named OUT-<method>")
      ->required();
  app.add_option("--method", method_text, corimp::joined(corimp::imputerMethods(), ", ") + ", a comma list, or all")
      ->default_val("mean");
  app.add_option("--truth", truth_path, "complete dataset to measure RMSE over the missing entries against");
  auto* load = app.add_option("--model", model_in, "use this saved imputer instead of fitting one");
  auto* save = app.add_option("--model-out", model_out, "save the fitted imputer to this file")->excludes(load);
  app.add_option("--model-dir", model_dir, "save every fitted imputer as DIR/<method>.h5")
      ->excludes(load)
      ->excludes(save);
  corimp::forEachImputerOption(settings, [&app](const corimp::ImputerOption& option, auto& field) {
    if (!option.flag) return;
    // a switch that is off by default is a flag; one that is on takes a value (--transition-deltas false)
    if constexpr (std::is_same_v<std::decay_t<decltype(field)>, bool>) {
      if (!field) {
        app.add_flag(option.flag, field, option.help);
        return;
      }
    }
    app.add_option(option.flag, field, option.help)->capture_default_str();
  });
  app.add_option("--context", context_kind,
                 "what corimp_ctx sees besides the actions: transition (s, s'), state (s; what a live node has) "
                 "or none")
      ->check(CLI::IsMember(corimp::imputationContextKinds()))
      ->default_val("transition");
  bool quiet = false, verbose = false;
  app.add_flag("--verbose", verbose, "a progress line for every epoch of a learned imputer's fit");
  app.add_flag("--quiet", quiet, "no progress lines on stderr (by default: one a second while a model fits)")
      ->excludes("--verbose");
  app.add_option("--gzip", gzip, "gzip level of the output, 0 = none")->default_val(0)->check(CLI::Range(0, 9));
  app.add_option("--json", json_path, "also write the RMSE table as JSON to this file");
  corimp::tools::addMissingAsFlag(app, missing_as);
  return corimp::tools::runTool(app, argc, argv, [&] {
    corimp::checkImputerSettings(settings);
    const std::vector<std::string> methods =
        model_in.empty() ? parseMethods(method_text) : std::vector<std::string>{""};
    if (methods.empty()) throw corimp::Error("--method: no method given");
    if (!model_out.empty() && methods.size() > 1) throw corimp::Error("--model-out needs a single --method");
    for (const std::string& method : methods)
      if (!method.empty()) corimp::makeImputer(method, settings);  // unknown names fail before any work

    if (!model_dir.empty()) std::filesystem::create_directories(model_dir);
    const corimp::Transitions data = corimp::readDataset(in, corimp::parseMissingAs(missing_as));
    corimp::Transitions truth;
    if (!truth_path.empty()) {
      truth = corimp::readDataset(truth_path);
      if (truth.actions.rows() != data.actions.rows() || truth.actions.cols() != data.actions.cols())
        throw corimp::Error(truth_path + ": ground truth has " + std::to_string(truth.actions.rows()) + " x " +
                            std::to_string(truth.actions.cols()) + " actions, " + in + " has " +
                            std::to_string(data.actions.rows()) + " x " + std::to_string(data.actions.cols()));
    }
    const corimp::MatrixF context = corimp::imputationContext(data, context_kind);
    const corimp::Episodes episodes = corimp::episodesOf(data);
    settings.bounds = corimp::datasetActionBounds(data, settings.action_low, settings.action_high);
    const long missing = static_cast<long>((data.action_mask.array() == 0).count());
    std::printf("%s: %ld rows in %zu episodes, %ld missing action entries; action bounds %s\n", in.c_str(),
                long(data.rows()), episodes.starts.size(), missing,
                settings.bounds.known() ? settings.bounds.source.c_str() : "unknown (nothing is clamped)");
    std::printf("%-11s %10s %9s %9s  %s\n", "method", "rmse", "fit s", "impute s", "rmse per missing dim");
    nlohmann::json results = nlohmann::json::array();
    for (const std::string& method : methods) {
      auto start = std::chrono::steady_clock::now();
      std::unique_ptr<corimp::Imputer> imputer;
      if (model_in.empty()) {
        imputer = corimp::makeImputer(method, corimp::settingsForContext(settings, context_kind));
        const corimp::FitProgress progress = quiet ? corimp::FitProgress{} : progressPrinter(method, verbose);
        imputer->fit(data.actions, data.action_mask, context, episodes, progress);
      } else {
        imputer = corimp::loadImputer(model_in);
      }
      const double fit_seconds = secondsSince(start);
      start = std::chrono::steady_clock::now();
      corimp::RepairFallback fallback;
      const corimp::Transitions repaired = corimp::repairedDataset(data, *imputer, context, in, &fallback);
      const double impute_seconds = secondsSince(start);
      corimp::writeDataset(outputPath(out, imputer->name(), methods.size() > 1), repaired, {gzip, 0});
      const corimp::Metadata provenance = corimp::imputerProvenance(in, context_kind, data.metadata);
      if (!model_out.empty()) corimp::saveImputer(*imputer, model_out, provenance);
      if (!model_dir.empty()) corimp::saveImputer(*imputer, model_dir + "/" + imputer->name() + ".h5", provenance);

      nlohmann::json row = {{"method", imputer->name()},         {"fit_seconds", fit_seconds},
                            {"impute_seconds", impute_seconds},  {"missing_entries", missing},
                            {"context", context_kind},           {"fallback_rows", fallback.rows},
                            {"fallback_method", fallback.method}};
      std::string per_dim;
      if (!truth_path.empty()) {
        const corimp::RmseReport rmse =
            corimp::missingRmse(repaired.actions, truth.actions, data.action_mask, truth.action_mask);
        row["rmse"] = rmse.overall;
        row["unknown_truth_entries"] = rmse.unknown_truth;
        row["rmse_missing_per_dim"] = rmse.missing;
        row["rmse_per_dim"] = nlohmann::json::array();
        for (size_t j = 0; j < rmse.per_dim.size(); ++j) {
          row["rmse_per_dim"].push_back(std::isnan(rmse.per_dim[j]) ? nlohmann::json()
                                                                    : nlohmann::json(rmse.per_dim[j]));
          if (rmse.missing[j] > 0)
            per_dim += " " + std::to_string(j) + ":" + std::to_string(rmse.per_dim[j]).substr(0, 6);
        }
        std::printf("%-11s %10.5f %9.3f %9.3f %s\n", imputer->name().c_str(), rmse.overall, fit_seconds, impute_seconds,
                    per_dim.c_str());
        if (rmse.unknown_truth > 0)
          std::printf("            left out %ld missing entries whose truth is unknown (missing in %s too)\n",
                      rmse.unknown_truth, truth_path.c_str());
        if (repaired.action_std.size() > 0) row["calibration"] = reportCalibration(repaired, truth);
      } else {
        std::printf("%-11s %10s %9.3f %9.3f  (no --truth)\n", imputer->name().c_str(), "-", fit_seconds,
                    impute_seconds);
      }
      if (fallback.rows > 0)
        std::printf("            %s cannot fill %ld rows (an input dim missing): filled by %s\n",
                    imputer->name().c_str(), fallback.rows, fallback.method.c_str());
      if (const std::optional<corimp::FitReport> fit = imputer->fitReport())
        row[imputer->name()] = reportFit(imputer->name(), *fit);
      results.push_back(row);
      std::fflush(stdout);  // one row per method as it finishes, also when stdout is a file
    }
    if (!json_path.empty()) corimp::writeJsonFile(json_path, {{"in", in}, {"truth", truth_path}, {"results", results}});
  });
}
