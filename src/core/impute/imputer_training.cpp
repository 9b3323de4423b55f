#include "corimp/impute/imputer_training.h"

#include <cmath>
#include <type_traits>

#include "corimp/data/error.h"
#include "corimp/data/text.h"
#include "corimp/impute/time_baseline_imputer.h"

namespace corimp {

const std::vector<std::string>& imputationContextKinds() {
  static const std::vector<std::string> kinds = {"transition", "state", "none"};
  return kinds;
}

MatrixF imputationContext(const Transitions& data, const std::string& kind) {
  if (kind == "none") return MatrixF(data.rows(), 0);
  if (kind == "state") return data.observations;
  if (kind != "transition") throw Error("context '" + kind + "': expected transition, state or none");
  MatrixF transition(data.rows(), 2 * data.stateDim());
  transition << data.observations, data.next_observations;
  return transition;
}

std::optional<SettingBreak> brokenImputerRule(const ImputerSettings& settings) {
  return firstBrokenRule(settings, [](ImputerSettings& values, auto&& visit) { forEachImputerOption(values, visit); });
}

void checkImputerSettings(const ImputerSettings& settings) {
  if (const std::optional<SettingBreak> broken = brokenImputerRule(settings)) throw Error(broken->line());
}

ImputerSettings toolImputerSettings() {
  ImputerSettings settings;
  settings.transition_deltas = true;
  return settings;
}

std::vector<std::string> imputerFlags(const ImputerSettings& settings) {
  ImputerSettings tool = toolImputerSettings(), wanted = settings;
  std::vector<std::string> defaults, argv;
  forEachImputerOption(tool, [&](const ImputerOption&, auto& field) { defaults.push_back(settingText(field)); });
  std::size_t k = 0;
  forEachImputerOption(wanted, [&](const ImputerOption& option, auto& field) {
    const std::string& fallback = defaults[k++];
    using T = std::decay_t<decltype(field)>;
    if (!option.flag || std::string(option.param) == "seed") return;
    if constexpr (std::is_floating_point_v<T>)
      if (std::isnan(field)) return;
    if constexpr (std::is_same_v<T, bool>)
      if (fallback == "false") {  // a bare flag (impute_dataset's registration)
        if (field) argv.push_back(option.flag);
        return;
      }
    argv.insert(argv.end(), {option.flag, settingText(field)});
  });
  return argv;
}

ImputerSettings experimentImputerSettings() {
  ImputerSettings settings = toolImputerSettings();
  settings.uncertainty = "gaussian";
  settings.partial_rows = true;
  return settings;
}

ImputerSettings settingsForContext(ImputerSettings settings, const std::string& kind) {
  settings.transition_deltas = settings.transition_deltas && kind == "transition";
  return settings;
}

Metadata imputerProvenance(const std::string& source, const std::string& kind, const Metadata& data) {
  Metadata provenance = {{"trained_on", source}, {"context", kind}};
  const auto layout = data.find("state_layout");
  if (kind != "none" && layout != data.end()) provenance["state_layout"] = layout->second;
  return provenance;
}

Transitions repairedDataset(const Transitions& data, const Imputer& imputer, const MatrixF& context,
                            const std::string& source, RepairFallback* fallback) {
  const Episodes episodes = episodesOf(data);
  // The rows the imputer cannot fill are shown to it as complete, and filled by the fallback instead.
  ActionMask mask = data.action_mask;
  std::vector<Eigen::Index> leftOver;
  for (Eigen::Index i = 0; i < data.rows(); ++i)
    if ((mask.row(i).array() == 0).any() && !imputer.fillsRow(mask.row(i))) {
      leftOver.push_back(i);
      mask.row(i).setOnes();
    }
  Transitions repaired = data;
  // A new repair's sigma replaces an earlier one's; without uncertainty, none describes the new values.
  repaired.action_std.resize(0, 0);
  if (imputer.givesStd())
    repaired.actions = imputer.imputeWithStd(data.actions, mask, context, repaired.action_std);
  else
    repaired.actions = imputer.imputeEpisodes(data.actions, mask, context, episodes);
  TimeBaselineImputer interpolation(TimeBaselineImputer::Kind::Interpolate);
  if (!leftOver.empty()) {
    interpolation.fit(data.actions, data.action_mask, context, episodes);
    const MatrixF filled = interpolation.imputeEpisodes(data.actions, data.action_mask, context, episodes);
    for (Eigen::Index i : leftOver) repaired.actions.row(i) = filled.row(i);
    repaired.metadata["imputed_fallback"] =
        std::to_string(leftOver.size()) + " rows " + imputer.name() + " cannot fill, by " + interpolation.name();
  }
  if (fallback) *fallback = {interpolation.name(), static_cast<long>(leftOver.size())};
  repaired.metadata["imputed_by"] = imputer.name();
  repaired.metadata["imputed_from"] = source;
  return repaired;
}

}  // namespace corimp
