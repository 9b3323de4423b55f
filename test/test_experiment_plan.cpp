// The experiment grid's missing dims: a count is pinned once per env from dims_seed (the paper's protocol) and
// reaches corrupt_dataset as --dim-list for every seed; dims_per_seed keeps each seed's own draw; --seeds keeps a
// shard of the seeds.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "corimp/data/error.h"
#include "corimp/experiment/plan.h"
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
  EXPECT_THROW(parseExperimentSpec("name: t\nimputer:\n  time_view: sideways\ngrids: []\n", "t.yaml", kEnvs), Error);
  EXPECT_THROW(parseExperimentSpec("name: t\nimputer:\n  context_batch: 0\ngrids: []\n", "t.yaml", kEnvs), Error);
}

}  // namespace
}  // namespace corimp::experiment
