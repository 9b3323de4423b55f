// The experiment grid's missing dims: a count is pinned once per env from dims_seed (the paper's protocol) and
// reaches corrupt_dataset as --dim-list for every seed; dims_per_seed keeps each seed's own draw; --seeds keeps a
// shard of the seeds. Every imputer and agent setting an experiment may set reaches its tool's command, and a
// train command reads back, through train_agent's own flags, as the settings it was made from.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

#include "agent_training_flags.h"
#include "corimp/data/error.h"
#include "corimp/data/text.h"
#include "corimp/experiment/plan.h"
#include "corimp/impute/imputer_factory.h"
#include "corimp/missing/missing_spec.h"

namespace corimp::experiment {
namespace {

const EnvActionDims kEnvs = {{"hopper", 3}, {"halfcheetah", 6}};

ExperimentSpec spec(const std::string& grid_keys) {
  return parseExperimentSpec(
      "name: t\ngrids:\n  - envs: [hopper, halfcheetah]\n    qualities: [medium]\n"
      "    rates: [0.5]\n    methods: [zero]\n    agents: []\n    seeds: [0, 1, 2]\n" +
          grid_keys,
      "test.yaml", kEnvs);
}

/// corrupt_dataset's dims flags of every corruption step, by "<env> seed <seed>"
std::map<std::string, std::vector<std::string>> dimFlags(const ExperimentSpec& experiment) {
  const Plan plan = makePlan(experiment, "/run", {"/bin", "/scripts", "/policies"});
  std::map<std::string, std::vector<std::string>> flags;
  for (const Cell& cell : plan.cells) {
    const Step& step = plan.step(cell.step_ids.at(1));
    const auto& argv = step.argv;
    std::vector<std::string> dims;
    for (auto it =
             std::find_if(argv.begin(), argv.end(), [](const std::string& a) { return a.rfind("--dim", 0) == 0; });
         it != argv.end() && *it != "--rate"; ++it)
      dims.push_back(*it);
    flags[cell.env + " seed " + std::to_string(cell.seed) + " c" + std::to_string(cell.dims.count)] = dims;
  }
  return flags;
}

std::vector<std::string> listFlags(const std::vector<int>& dims) {
  std::vector<std::string> flags = {"--dim-list"};
  for (const int dim : dims) flags.push_back(std::to_string(dim));
  return flags;
}

std::vector<int> drawn(int count, unsigned seed, int action_dim) {
  MissingSpec draw;
  draw.dim_count = count;
  draw.seed = seed;
  return draw.chosenDims(action_dim);
}

TEST(ExperimentPlan, CountIsPinnedFromDimsSeedForEverySeed) {
  for (const unsigned dims_seed : {0u, 5u}) {
    const auto flags = dimFlags(spec("    dims: [2]\n    dims_seed: " + std::to_string(dims_seed) + "\n"));
    ASSERT_EQ(flags.size(), 6u);
    for (const unsigned seed : {0u, 1u, 2u}) {
      EXPECT_EQ(flags.at("hopper seed " + std::to_string(seed) + " c2"), listFlags(drawn(2, dims_seed, 3)));
      EXPECT_EQ(flags.at("halfcheetah seed " + std::to_string(seed) + " c2"), listFlags(drawn(2, dims_seed, 6)));
    }
  }
  // seeds 0, 1, 2 of the old per-seed draw drop different dims of halfcheetah: pinning is what makes them equal
  EXPECT_NE(drawn(2, 0, 6), drawn(2, 1, 6));
}

TEST(ExperimentPlan, DimsPerSeedDrawsFromEachCellsSeed) {
  const auto flags = dimFlags(spec("    dims: [2]\n    dims_per_seed: true\n"));
  for (const auto& [cell, dims] : flags) EXPECT_EQ(dims, (std::vector<std::string>{"--dims", "2"})) << cell;
  EXPECT_THROW(spec("    dims: [2]\n    dims_per_seed: true\n    dims_seed: 3\n"), Error);
}

TEST(ExperimentPlan, ListedDimsAndEveryCountNested) {
  const auto listed = dimFlags(spec("    dims: [[0, 2]]\n"));
  for (const auto& [cell, dims] : listed) EXPECT_EQ(dims, listFlags({0, 2})) << cell;
  // "1..C-1": each count's dims are the first of the next count's draw
  const auto every = dimFlags(spec("    dims: [\"1..C-1\"]\n"));
  for (int count = 1; count < 5; ++count) {
    const std::vector<int> fewer = drawn(count, 0, 6), more = drawn(count + 1, 0, 6);
    EXPECT_TRUE(std::includes(more.begin(), more.end(), fewer.begin(), fewer.end())) << count;
    EXPECT_EQ(every.at("halfcheetah seed 1 c" + std::to_string(count)), listFlags(fewer));
  }
}

TEST(ExperimentPlan, KeepSeedsLeavesAShard) {
  ExperimentSpec shard = spec("    dims: [2]\n");
  keepSeeds(shard, {2});
  const Plan plan = makePlan(shard, "/run", {"/bin", "/scripts", "/policies"});
  ASSERT_EQ(plan.cells.size(), 2u);
  for (const Cell& cell : plan.cells) EXPECT_EQ(cell.seed, 2u);
  ExperimentSpec missing = spec("    dims: [2]\n");
  try {
    keepSeeds(missing, {1, 7});
    FAIL() << "seed 7 is in no grid";
  } catch (const Error& error) {
    EXPECT_NE(std::string(error.what()).find("seed 7 is in no grid"), std::string::npos) << error.what();
  }
}

// Every impute_dataset option can be set from an experiment, under its param name, and reaches the repair's
// command spelt as the tool takes it (forEachImputerOption: one table for the flags, the node's params and this).
TEST(ExperimentPlan, EveryImputerOptionReachesTheRepairsCommand) {
  const ExperimentSpec experiment = parseExperimentSpec(
      "name: t\nimputer:\n  context_hidden: 32\n  context_lr: 0.0005\n  mean_networks: 3\n  partial_rows: false\n"
      "  transition_deltas: false\n  time_view: past\n  action_low: -2\n  action_high: 2\n  uncertainty: none\n"
      "grids:\n  - envs: [hopper]\n    qualities: [medium]\n    rates: [0.5]\n    dims: [1]\n"
      "    methods: [corimp_ctx]\n    agents: []\n",
      "test.yaml", kEnvs);
  const Plan plan = makePlan(experiment, "/run", {"/bin", "/scripts", "/policies"});
  const std::vector<std::string>& argv = plan.step(plan.cells.at(0).step_ids.back()).argv;
  const auto value = [&](const std::string& flag) {
    const auto it = std::find(argv.begin(), argv.end(), flag);
    return it == argv.end() || it + 1 == argv.end() ? std::string("<absent>") : *(it + 1);
  };
  EXPECT_EQ(value("--context-hidden"), "32");
  EXPECT_EQ(value("--context-lr"), "0.000500000024");  // the float's exact value
  EXPECT_EQ(value("--mean-networks"), "3");
  EXPECT_EQ(value("--transition-deltas"), "false");
  EXPECT_EQ(value("--time-view"), "past");
  EXPECT_EQ(value("--action-low"), "-2");
  EXPECT_EQ(value("--uncertainty"), "none");
  EXPECT_EQ(value("--hidden"), "1024");                                  // unset: the tool's default, said out loud
  EXPECT_EQ(std::count(argv.begin(), argv.end(), "--partial-rows"), 0);  // a bare flag, off
  EXPECT_EQ(std::count(argv.begin(), argv.end(), "--seed"), 1);          // the cell's, not the table's
  EXPECT_THROW(parseExperimentSpec("name: t\nimputer:\n  context_batch: 0\ngrids: []\n", "t.yaml", kEnvs), Error);
}

/// The one line parseExperimentSpec throws for `sections` before `grids`; "" if none.
std::string specError(const std::string& sections, const std::string& grids = "grids: []\n") {
  try {
    parseExperimentSpec("name: t\n" + sections + grids, "t.yaml", kEnvs);
  } catch (const Error& error) {
    return error.what();
  }
  return "";
}

// A setting that names a mode or a kind is one of its names, checked and said the same way for every such key.
TEST(ExperimentPlan, NamedSettingIsOneOfItsNames) {
  EXPECT_EQ(specError("imputer:\n  time_view: sideways\n"),
            "t.yaml: 'imputer.time_view' is 'sideways', expected one of both, past, next_step");
  EXPECT_EQ(specError("imputer:\n  uncertainty: bayes\n"),
            "t.yaml: 'imputer.uncertainty' is 'bayes', expected one of none, gaussian, ensemble");
  EXPECT_EQ(specError("imputer:\n  context: full\n"),
            "t.yaml: 'imputer.context' is 'full', expected one of transition, state, none");
  const std::string grid =
      "grids:\n  - envs: [hopper]\n    qualities: [medium]\n    dataset: {source: web}\n    rates: [0.5]\n"
      "    dims: [1]\n    methods: [zero]\n    agents: []\n";
  EXPECT_EQ(specError("", grid), "t.yaml: 'grids[0].dataset.source' is 'web', expected one of make_dataset, ros, file");
}

// A grid's methods are every imputer impute_dataset has (an imputer added there is one here too), oracle and discard.
TEST(ExperimentPlan, GridMethodsAreEveryImputerWithOracleAndDiscard) {
  const std::string grid = "grids:\n  - envs: [hopper]\n    qualities: [medium]\n    rates: [0.5]\n    dims: [1]\n";
  std::vector<std::string> methods = {"oracle"};
  for (const std::string& method : imputerMethods()) methods.push_back(method);
  methods.push_back("discard");
  const ExperimentSpec every = parseExperimentSpec(
      "name: t\n" + grid + "    methods: [" + joined(methods, ", ") + "]\n    agents: [td3bc]\n", "t.yaml", kEnvs);
  EXPECT_EQ(every.grids.at(0).methods, methods);
  EXPECT_EQ(specError("", grid + "    methods: [magic]\n    agents: [td3bc]\n"),
            "t.yaml: 'grids[0].methods' has 'magic', expected one of " + joined(methods, ", "));
}

/// The settings train_agent reads from `argv` (argv[0] the tool), parsed with its own flags.
AgentTrainingSettings readByTrainAgent(const std::vector<std::string>& argv) {
  CLI::App app;
  AgentTrainingSettings settings;
  tools::AgentTrainingFlags flags(app, settings);
  std::vector<char*> args;
  for (const std::string& arg : argv) args.push_back(const_cast<char*>(arg.c_str()));
  app.parse(static_cast<int>(args.size()), args.data());
  flags.finishParse();
  return settings;
}

/// Every setting's value as text, by param.
std::map<std::string, std::string> settingTexts(AgentTrainingSettings settings) {
  std::map<std::string, std::string> texts;
  forEachAgentTrainingOption(
      settings, [&](const AgentTrainingOption& option, auto& field) { texts[option.param] = settingText(field); });
  return texts;
}

/// `field` moved off train_agent's default (a count stays positive, a number not negative).
template <class T>
void moveOffDefault(const AgentTrainingOption& option, T& field) {
  if constexpr (std::is_same_v<T, bool>) {
    field = !field;
  } else if constexpr (std::is_integral_v<T>) {
    field += 7;
  } else if constexpr (std::is_floating_point_v<T>) {
    field = static_cast<T>(field * 0.5 + 0.125);
  } else {
    ADD_FAILURE() << option.param << ": give this test a value other than the default for its type";
  }
}

std::string commandLine(const std::vector<std::string>& argv) { return joined(argv, " "); }

// Every agent setting an experiment takes, set off its default in the `agent:` section, reaches each train command
// of an algorithm that reads it; train_agent's own flags read the command back as the experiment's settings plus
// the cell's own. The values and keys come from the table, so a setting added to it is covered here too.
TEST(ExperimentPlan, EveryAgentSettingReachesTheTrainCommandAndReadsBack) {
  AgentTrainingSettings changed;
  std::string yaml = "name: t\nagent:\n";
  std::set<std::string> taken;
  forEachAgentTrainingOption(changed, [&](const AgentTrainingOption& option, auto& field) {
    if (!experimentSetsAgentOption(option)) return;
    taken.insert(option.param);
    moveOffDefault(option, field);
    yaml += std::string("  ") + option.param + ": " + settingText(field) + "\n";
  });
  for (const char* param : {"steps", "eval_every", "eval_episodes", "checkpoint_every", "td3bc_alpha", "td3bc_batch",
                            "iql_beta", "iql_deterministic", "iql_reward_scale", "normalize_states"})
    EXPECT_EQ(taken.count(param), 1u) << param << " is not an experiment setting";
  for (const char* param : {"algo", "env", "seed", "out_dir", "data", "resume", "warmup", "sac_tau"})
    EXPECT_EQ(taken.count(param), 0u) << param << " is per cell or online only";
  yaml +=
      "grids:\n  - envs: [hopper]\n    qualities: [medium]\n    rates: [0.5]\n    dims: [1]\n"
      "    methods: [oracle, corimp, discard]\n    agents: [td3bc, iql]\n    seeds: [3]\n";
  const Plan plan = makePlan(parseExperimentSpec(yaml, "test.yaml", kEnvs), "/run", {"/bin", "/scripts", "/policies"});
  const std::map<std::string, std::string> defaults = settingTexts({}), experiment = settingTexts(changed);
  ASSERT_EQ(plan.cells.size(), 6u);
  for (const Cell& cell : plan.cells) {
    const std::vector<std::string>& argv = plan.step(cell.step_ids.back()).argv;
    SCOPED_TRACE(commandLine(argv));
    ASSERT_EQ(argv.at(0), "/bin/train_agent");
    AgentTrainingSettings read;
    try {
      read = readByTrainAgent(argv);
    } catch (const CLI::Error& error) {
      FAIL() << "train_agent would refuse the command: " << error.what();
    }
    const std::string data = cell.method == "oracle"    ? cell.dataset_file
                             : cell.method == "discard" ? cell.corrupted_file
                                                        : cell.imputed_file;
    const std::map<std::string, std::string> own = {{"algo", cell.agent},
                                                    {"env", cell.env},
                                                    {"seed", "3"},
                                                    {"out_dir", cell.agent_dir},
                                                    {"data", data},
                                                    {"resume", "true"},
                                                    {"drop_incomplete_actions", settingText(cell.method == "discard")}};
    const std::map<std::string, std::string> got = settingTexts(read);
    forEachAgentTrainingOption(changed, [&](const AgentTrainingOption& option, auto&) {
      const std::string param = option.param;
      const bool fromExperiment = taken.count(param) && agentOptionAppliesTo(option, cell.agent);
      const std::string wanted = own.count(param) ? own.at(param) : (fromExperiment ? experiment : defaults).at(param);
      EXPECT_EQ(got.at(param), wanted) << param << " of " << cell.id;
    });
  }
}

// The train commands of the presets' run folders, flag for flag: a run folder resumes a training only while its
// command is the same (step_runner's settings.txt), so a renamed or reordered flag would retrain every one. A
// hyper-parameter set in the experiment joins the commands of the algorithms that read it, spelt as train_agent
// registers it.
TEST(ExperimentPlan, TrainCommandsSpellEachSettingAsTrainAgentTakesIt) {
  const std::string grid =
      "grids:\n  - envs: [hopper]\n    qualities: [medium]\n    rates: [0.7]\n    dims: [[1, 2]]\n"
      "    methods: [oracle, discard]\n    agents: [td3bc, iql]\n";
  const std::string quick = "name: t\nagent:\n  steps: 15000\n  eval_every: 1500\n  checkpoint_every: 5000\n";
  const auto commands = [](const std::string& yaml) {
    const Plan plan =
        makePlan(parseExperimentSpec(yaml, "test.yaml", kEnvs), "/run", {"/bin", "/scripts", "/policies"});
    std::map<std::string, std::string> byCell;
    for (const Cell& cell : plan.cells)
      byCell[cell.method + " " + cell.agent] = commandLine(plan.step(cell.step_ids.back()).argv);
    return byCell;
  };
  const std::string loop = " --steps 15000 --seed 0";
  const std::string evaluation = " --eval-every 1500 --eval-episodes 10 --checkpoint-every 5000 --resume";
  const std::string oracle =
      "/bin/train_agent --algo td3bc --data /run/cache/datasets/hopper-medium-n1000000-s0.hdf5"
      " --env hopper" +
      loop + " --out /run/runs/hopper-medium-n1000000-s0-oracle-td3bc-s0" + evaluation;
  const std::string discard =
      "/bin/train_agent --algo iql --data /run/cache/corrupted/hopper-medium-n1000000-s0-d1_2-p0.7-block-s0.hdf5"
      " --env hopper" +
      loop + " --out /run/runs/hopper-medium-n1000000-s0-d1_2-p0.7-block-s0-discard-iql" + evaluation;
  auto plain = commands(quick + grid);
  EXPECT_EQ(plain.at("oracle td3bc"), oracle);
  EXPECT_EQ(plain.at("discard iql"), discard + " --drop-incomplete-actions");

  const std::string tuned =
      "  td3bc_alpha: 5\n  iql_beta: 10\n  iql_deterministic: true\n  iql_reward_scale: false\n"
      "  normalize_states: false\n";
  auto set = commands(quick + tuned + grid);
  EXPECT_EQ(set.at("oracle td3bc"), oracle + " --td3bc-alpha 5 --no-state-normalization");
  EXPECT_EQ(set.at("discard iql"), discard +
                                       " --iql-beta 10 --iql-deterministic --iql-no-reward-scale"
                                       " --drop-incomplete-actions --no-state-normalization");
}

TEST(ExperimentPlan, BadAgentSettingIsOneLineNamingTheKey) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"  steps: 0\n", "'agent.steps' must be positive"},
      {"  td3bc_batch: -256\n", "'agent.td3bc_batch' must be positive"},
      {"  eval_every: 1.5\n", "'agent.eval_every' has the wrong type"},
      {"  iql_deterministic: maybe\n", "'agent.iql_deterministic' has the wrong type"},
      {"  td3bc_alpha: -1\n", "'agent.td3bc_alpha' must be a finite number, not negative"},
      {"  iql_beta: .nan\n", "'agent.iql_beta' must be a finite number, not negative"},
      // the rule of each setting, the one every run is checked with
      {"  iql_expectile: 1.5\n", "'agent.iql_expectile' must be a number in [0, 1]"},
      {"  td3bc_discount: -0.1\n", "'agent.td3bc_discount' must be a number in [0, 1]"},
      {"  td3bc_policy_freq: 0\n", "'agent.td3bc_policy_freq' must be positive"},
      {"  seed: 3\n", "'agent.seed' is set for each cell (from the grid's seeds)"},
      {"  data: x.hdf5\n", "'agent.data' is set for each cell"},
      {"  sac_tau: 0.01\n", "'agent.sac_tau' is not read by td3bc or iql"},
      {"  warmup: 10\n", "'agent.warmup' is not read by td3bc or iql"},
      {"  stepz: 5\n", "'agent.stepz' is not an experiment setting"},
  };
  for (const auto& [keys, expected] : cases) {
    const std::string message = specError("agent:\n" + keys);
    EXPECT_NE(message.find(expected), std::string::npos) << keys << "gave: " << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  }
}

// Every numeric agent setting an experiment takes is refused, at its key, by its option's rule: the one every run
// is checked with (brokenAgentRule), so a plan cannot write a train command train_agent would refuse.
TEST(ExperimentPlan, AgentSettingsKeepTheRuleEveryRunIsCheckedWith) {
  using Rule = AgentTrainingOption::Rule;
  AgentTrainingSettings settings;
  std::size_t checked = 0;
  forEachAgentTrainingOption(settings, [&](const AgentTrainingOption& option, auto& field) {
    using T = std::decay_t<decltype(field)>;
    if constexpr (std::is_arithmetic_v<T> && !std::is_same_v<T, bool>) {
      if (!experimentSetsAgentOption(option)) return;
      const T kept = field;
      field = option.rule == Rule::Fraction ? T(2) : T(-1);  // outside a count's, a finite number's and [0, 1]
      const std::optional<SettingBreak> broken = brokenAgentRule(settings);
      ASSERT_TRUE(broken) << option.param << " takes " << settingText(field);
      const std::string key = option.param;
      EXPECT_EQ(specError("agent:\n  " + key + ": " + settingText(field) + "\n"),
                "t.yaml: 'agent." + key + "' " + broken->how);
      field = kept;
      ++checked;
    }
  });
  EXPECT_GE(checked, 21u) << "the loop's four counts, TD3+BC's nine settings and IQL's eight";
}

// The per-cell settings are settings of the table, and config/experiment_paper.yaml (which documents every key of
// an experiment) names every agent setting an experiment takes.
TEST(ExperimentPlan, AgentSettingsOfAnExperimentAreTheTablesAndDocumented) {
  std::ifstream file(std::string(CORIMP_TEST_DIR) + "/../config/experiment_paper.yaml");
  ASSERT_TRUE(file) << "config/experiment_paper.yaml";
  std::stringstream paper;
  paper << file.rdbuf();
  AgentTrainingSettings settings;
  std::set<std::string> params;
  forEachAgentTrainingOption(settings, [&](const AgentTrainingOption& option, auto&) {
    params.insert(option.param);
    if (!experimentSetsAgentOption(option)) return;
    EXPECT_NE(paper.str().find(option.param), std::string::npos) << option.param << " is not in experiment_paper.yaml";
  });
  for (const PerCellAgentSetting& cell : perCellAgentSettings())
    EXPECT_EQ(params.count(cell.param), 1u) << cell.param << " is no setting of forEachAgentTrainingOption";
}

}  // namespace
}  // namespace corimp::experiment
