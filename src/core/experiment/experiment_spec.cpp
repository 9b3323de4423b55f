#include "corimp/experiment/experiment_spec.h"

#include <algorithm>
#include <fstream>
#include <optional>
#include <set>
#include <sstream>
#include <type_traits>

#include "corimp/data/error.h"
#include "corimp/data/text.h"
#include "corimp/data/yaml_reader.h"
#include "corimp/impute/context_corimp_imputer.h"
#include "corimp/impute/imputer_factory.h"
#include "corimp/impute/imputer_training.h"
#include "corimp/impute/sequence_corimp_imputer.h"
#include "corimp/missing/missing_spec.h"

namespace corimp::experiment {
namespace {

const std::vector<std::string> kQualities = {"random", "medium", "expert", "medium-expert"};
const std::vector<std::string> kPatterns = {"block", "entry", "burst"};
const std::vector<std::string> kAgents = {"td3bc", "iql"};
const std::vector<std::string> kDatasetSources = {"make_dataset", "ros", "file"};

bool contains(const std::vector<std::string>& names, const std::string& name) {
  return std::find(names.begin(), names.end(), name) != names.end();
}

/// A setting read from `key` that names one of `names` (a mode, a kind): the one check, and the one message, of
/// every such key.
void requireOneOf(const YamlReader& reader, const std::string& key, const std::string& value,
                  const std::vector<std::string>& names) {
  if (!contains(names, value)) throw reader.error(key, settingRuleBreak(SettingRule::OneOf, value, names));
}

/// A list of names, each one of `allowed`; at least one unless `may_be_empty`.
std::vector<std::string> readNames(YamlReader& reader, const std::string& key, const std::vector<std::string>& allowed,
                                   bool may_be_empty = false) {
  std::vector<std::string> names;
  reader.read(key, names);
  if (names.empty() && !may_be_empty) throw reader.error(key, "must list at least one value");
  std::set<std::string> seen;
  for (const std::string& name : names) {
    if (!contains(allowed, name))
      throw reader.error(key, "has '" + name + "', expected one of " + joined(allowed, ", "));
    if (!seen.insert(name).second) throw reader.error(key, "lists '" + name + "' twice");
  }
  return names;
}

void requirePositive(const YamlReader& reader, const std::string& key, double value) {
  if (!(value > 0)) throw reader.error(key, "must be positive");
}

template <class T>
void readPositive(YamlReader& reader, const std::string& key, T& value) {
  reader.read(key, value);
  requirePositive(reader, key, static_cast<double>(value));
}

/// `dims` entries: a count (2), a list of dims ([0, 3]) or "1..C-1" (every count an env allows). A count is
/// pinned to the dims corrupt_dataset would draw for it from `dims_seed` (the paper: chosen once, fixed for
/// every seed) unless `dims_per_seed` leaves the draw to each cell's seed.
std::map<std::string, std::vector<DimsChoice>> readDims(YamlReader& grid, const std::vector<std::string>& envs,
                                                        const EnvActionDims& action_dims, bool dims_per_seed,
                                                        unsigned dims_seed) {
  const YAML::Node node = grid.node("dims");
  if (!node || !node.IsSequence() || node.size() == 0)
    throw grid.error("dims", "must list dim counts (2), dim lists ([0, 3]) or \"1..C-1\"");
  std::map<std::string, std::vector<DimsChoice>> choices;
  for (const std::string& env : envs) {
    const int available = action_dims.at(env);
    for (const YAML::Node& entry : node) {
      std::vector<DimsChoice> expanded;
      try {
        if (entry.IsScalar() && entry.as<std::string>() == "1..C-1") {
          for (int count = 1; count < available; ++count) expanded.push_back({count, {}});
        } else if (entry.IsScalar()) {
          expanded.push_back({entry.as<int>(), {}});
        } else if (entry.IsSequence()) {
          DimsChoice choice;
          choice.list = entry.as<std::vector<int>>();
          choice.count = static_cast<int>(choice.list.size());
          expanded.push_back(choice);
        } else {
          throw grid.error("dims", "has an entry that is neither a count, a list nor \"1..C-1\"");
        }
      } catch (const YAML::Exception&) {
        throw grid.error("dims", "has an entry that is neither a count, a list nor \"1..C-1\"");
      }
      for (const DimsChoice& choice : expanded) {
        // CORIMP, MICE and KNN predict the missing dims from the observed ones: one must stay observed.
        if (choice.count < 1 || choice.count >= available)
          throw grid.error("dims", "drops " + std::to_string(choice.count) + " dims of " + env + ", which has " +
                                       std::to_string(available) + " action dims (1 to " +
                                       std::to_string(available - 1) + " may be dropped)");
        std::set<int> distinct(choice.list.begin(), choice.list.end());
        for (const int dim : choice.list)
          if (dim < 0 || dim >= available || distinct.size() != choice.list.size())
            throw grid.error(
                "dims", "lists dims that are not distinct dims 0.." + std::to_string(available - 1) + " of " + env);
        choices[env].push_back(choice);
        if (choice.list.empty() && !dims_per_seed) {
          MissingSpec draw;  // the draw of corrupt_dataset --dims C --seed dims_seed, made once here
          draw.dim_count = choice.count;
          draw.seed = dims_seed;
          choices[env].back().list = draw.chosenDims(available);
        }
      }
    }
  }
  return choices;
}

GridSpec readGrid(YamlReader grid, const EnvActionDims& action_dims, std::size_t index) {
  GridSpec spec;
  spec.name = "grid" + std::to_string(index);
  grid.read("name", spec.name);
  std::vector<std::string> env_names;
  for (const auto& [name, dims] : action_dims) env_names.push_back(name);
  spec.envs = readNames(grid, "envs", env_names);
  spec.qualities = readNames(grid, "qualities", kQualities);

  YamlReader dataset = grid.section("dataset");
  dataset.read("source", spec.dataset.kind);
  dataset.read("size", spec.dataset.size);
  dataset.read("episodes", spec.dataset.episodes);
  dataset.read("seed", spec.dataset.seed);
  dataset.read("path", spec.dataset.path);
  readPositive(dataset, "real_time_factor", spec.dataset.real_time_factor);
  dataset.rejectUnknownKeys();
  requireOneOf(dataset, "source", spec.dataset.kind, kDatasetSources);
  if ((spec.dataset.kind == "file") != !spec.dataset.path.empty())
    throw dataset.error("path", "names the dataset of source: file (and only of it)");
  if (spec.dataset.kind == "file" && spec.envs.size() != 1)
    throw grid.error("envs", "must name the one env a source: file dataset comes from");
  requirePositive(dataset, "size", spec.dataset.size);
  if (spec.dataset.kind == "ros") {
    requirePositive(dataset, "episodes", spec.dataset.episodes);
    for (const std::string& quality : spec.qualities)
      if (quality != "medium" && quality != "expert")
        throw grid.error("qualities", "has '" + quality + "': a ros dataset records one policy (medium or expert)");
  }

  grid.read("dims_per_seed", spec.dims_per_seed);
  if (spec.dims_per_seed && grid.has("dims_seed"))
    throw grid.error("dims_seed", "means nothing with dims_per_seed: true (each cell's seed draws its dims)");
  grid.read("dims_seed", spec.dims_seed);
  spec.dims = readDims(grid, spec.envs, action_dims, spec.dims_per_seed, spec.dims_seed);
  grid.read("rates", spec.rates);
  if (spec.rates.empty()) throw grid.error("rates", "must list at least one missing rate");
  for (const double rate : spec.rates)
    if (!(rate >= 0.0 && rate <= 1.0)) throw grid.error("rates", "has " + std::to_string(rate) + ", outside [0, 1]");
  spec.patterns = {"block"};
  if (grid.has("patterns")) spec.patterns = readNames(grid, "patterns", kPatterns);
  readPositive(grid, "mean_burst", spec.mean_burst);
  spec.methods = readNames(grid, "methods", knownMethods());
  spec.agents = readNames(grid, "agents", kAgents, /*may_be_empty=*/true);
  if (spec.agents.empty())
    for (const std::string& method : spec.methods)
      if (method == "oracle" || method == "discard")
        throw grid.error("methods", "has '" + method + "', which only means something with an agent (agents is empty)");
  grid.read("seeds", spec.seeds);
  if (spec.seeds.empty()) spec.seeds = {0};
  grid.rejectUnknownKeys();
  return spec;
}

/// The `imputer:` section: impute_dataset's options under their param names (one table, forEachImputerOption, for
/// the tool's flags, the node's params and this), and the context; a bad value is an error naming its key.
void readImputerSettings(YamlReader& section, ExperimentImputerSettings& settings) {
  forEachImputerOption(settings.options, [&](const ImputerOption& option, auto& field) {
    if (std::string(option.param) == "seed") return;  // each cell's own
    section.read(option.param, field);
  });
  // The seed this section does not read holds its default, which keeps its rule: a break is a key's.
  if (const std::optional<SettingBreak> broken = brokenImputerRule(settings.options))
    throw section.error(broken->param, broken->how);
  section.read("context", settings.context);
  section.rejectUnknownKeys();
  requireOneOf(section, "context", settings.context, imputationContextKinds());
}

/// The `agent:` section: train_agent's settings under their param names (one table, forEachAgentTrainingOption, for
/// the tool's flags, the node's params, this and the plan's commands); each value must keep its option's rule, the
/// one every run checks (brokenAgentRule), so a plan never writes a command train_agent refuses. A per-cell setting,
/// or one td3bc and iql do not read, is an error saying so.
void readAgentSettings(YamlReader& section, AgentTrainingSettings& settings) {
  for (const PerCellAgentSetting& cell : perCellAgentSettings())
    if (section.has(cell.param))
      throw section.error(cell.param, std::string("is set for each cell (") + cell.set_by + ")");
  forEachAgentTrainingOption(settings, [&](const AgentTrainingOption& option, auto& field) {
    if (!experimentSetsAgentOption(option)) {
      if (option.flag && section.has(option.param))
        throw section.error(option.param, "is not read by " + joined(kAgents, " or ") + ", the agents a grid may name");
      return;
    }
    section.read(option.param, field);
  });
  // The settings this section does not read hold their defaults, which keep every rule: a break is a key's.
  if (const std::optional<SettingBreak> broken = brokenAgentRule(settings))
    throw section.error(broken->param, broken->how);
  section.rejectUnknownKeys();
}

}  // namespace

const std::vector<PerCellAgentSetting>& perCellAgentSettings() {
  static const std::vector<PerCellAgentSetting> settings = {
      {"algo", "from the grid's agents"},
      {"env", "from the grid's envs"},
      {"seed", "from the grid's seeds"},
      {"data", "the file the cell trains on: complete (oracle), corrupted (discard) or repaired"},
      {"out_dir", "the run folder's runs/<training>"},
      {"resume", "always on: an interrupted training continues from its checkpoint"},
      {"drop_incomplete_actions", "on for the discard method only"},
      // every file a cell trains on but a source: file grid's own carries action_mask; how that file marks
      // missing actions would be its grid's, and corrupt_dataset does not take it either
      {"missing_as", "none: the plan's files say what is missing with their action_mask"},
  };
  return settings;
}

bool experimentSetsAgentOption(const AgentTrainingOption& option) {
  if (option.kind == AgentTrainingOption::Flag::None) return false;  // a node param: train_agent cannot take it
  for (const PerCellAgentSetting& cell : perCellAgentSettings())
    if (std::string(cell.param) == option.param) return false;
  return std::any_of(kAgents.begin(), kAgents.end(),
                     [&](const std::string& algo) { return agentOptionAppliesTo(option, algo); });
}

const std::vector<std::string>& knownMethods() {
  static const std::vector<std::string> methods = [] {
    std::vector<std::string> names = {"oracle"};  // trains on the complete data: no repair
    const std::vector<std::string> imputers = imputerMethods();
    names.insert(names.end(), imputers.begin(), imputers.end());
    names.push_back("discard");  // trains on the corrupted data without its incomplete rows
    return names;
  }();
  return methods;
}

ExperimentSpec parseExperimentSpec(const std::string& yaml_text, const std::string& source, const EnvActionDims& envs) {
  ExperimentSpec spec;
  spec.source = source;
  spec.yaml_text = yaml_text;
  YamlReader top(YamlReader::load(yaml_text, source), source, "an experiment");
  top.read("name", spec.name);
  if (spec.name.empty()) throw top.error("name", "must be given (it names the run in the results)");
  readPositive(top, "threads_per_job", spec.threads_per_job);

  YamlReader imputer = top.section("imputer");
  readImputerSettings(imputer, spec.imputer);

  YamlReader agent = top.section("agent");
  readAgentSettings(agent, spec.agent);

  YamlReader slurm = top.section("slurm");
  slurm.read("partition", spec.slurm.partition);
  readPositive(slurm, "cpus_per_task", spec.slurm.cpus_per_task);
  slurm.read("mem", spec.slurm.mem);
  slurm.read("time", spec.slurm.time);
  slurm.read("max_parallel", spec.slurm.max_parallel);
  slurm.read("retries", spec.slurm.retries);
  readPositive(slurm, "poll_seconds", spec.slurm.poll_seconds);
  slurm.read("extra_args", spec.slurm.extra_args);
  slurm.rejectUnknownKeys();
  if (spec.slurm.max_parallel < 0) throw slurm.error("max_parallel", "must be 0 (no limit) or positive");
  if (spec.slurm.retries < 0) throw slurm.error("retries", "must be 0 or positive");

  const YAML::Node grids = top.node("grids");
  if (!grids || !grids.IsSequence() || grids.size() == 0)
    throw top.error("grids", "must list at least one grid (envs, qualities, dims, rates, methods, ...)");
  std::set<std::string> names;
  for (std::size_t i = 0; i < grids.size(); ++i) {
    spec.grids.push_back(
        readGrid(YamlReader(grids[i], source, "a grid", "grids[" + std::to_string(i) + "]."), envs, i));
    if (!names.insert(spec.grids.back().name).second)
      throw top.error("grids", "has two grids named '" + spec.grids.back().name + "'");
  }
  top.rejectUnknownKeys();
  return spec;
}

void keepSeeds(ExperimentSpec& spec, const std::vector<unsigned>& seeds) {
  std::set<unsigned> held;
  for (const GridSpec& grid : spec.grids) held.insert(grid.seeds.begin(), grid.seeds.end());
  for (const unsigned seed : seeds)
    if (!held.count(seed)) {
      std::vector<std::string> names;
      for (const unsigned s : held) names.push_back(std::to_string(s));
      throw Error("--seeds: seed " + std::to_string(seed) + " is in no grid of " + spec.source +
                  " (its seeds: " + joined(names, ", ") + ")");
    }
  std::vector<GridSpec> kept;
  for (GridSpec grid : spec.grids) {
    std::vector<unsigned> shard;
    for (const unsigned seed : grid.seeds)
      if (std::find(seeds.begin(), seeds.end(), seed) != seeds.end()) shard.push_back(seed);
    if (shard.empty()) continue;
    grid.seeds = shard;
    kept.push_back(std::move(grid));
  }
  spec.grids = std::move(kept);
}

ExperimentSpec loadExperimentSpec(const std::string& path, const EnvActionDims& envs) {
  std::ifstream file(path);
  if (!file) throw Error(path + ": cannot read the experiment file");
  std::stringstream text;
  text << file.rdbuf();
  return parseExperimentSpec(text.str(), path, envs);
}

}  // namespace corimp::experiment
