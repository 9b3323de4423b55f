#include "corimp/experiment/plan.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <nlohmann/json.hpp>

#include "corimp/data/error.h"
#include "corimp/data/json_file.h"
#include "corimp/data/text.h"
#include "corimp/impute/imputer_training.h"
#include "corimp/rl/agent_training.h"

namespace corimp::experiment {
namespace {

/// Builds the steps, each once however many cells need it.
class PlanBuilder {
 public:
  PlanBuilder(const ExperimentSpec& spec, std::string out_dir, ToolPaths tools)
      : spec_(spec), out_(std::move(out_dir)), tools_(std::move(tools)) {
    plan_.name = spec.name;
    plan_.out_dir = out_;
  }

  void addCell(const GridSpec& grid, Cell cell) {
    cell.dataset_name = datasetName(cell, grid.dataset);
    if (!cellIds_.insert(cellId(cell)).second) return;  // the same cell from an earlier grid
    cell.id = cellId(cell);
    cell.grid = grid.name;
    cell.steps = cell.agent.empty() ? 0 : spec_.agent.loop.total_steps;
    const std::string dataset = datasetStep(grid, cell);
    cell.step_ids.push_back(dataset);
    std::string training_data = cell.dataset_file;
    if (cell.method != "oracle") {
      cell.step_ids.push_back(corruptStep(cell, dataset));
      training_data = cell.corrupted_file;
      if (cell.method != "discard") {
        cell.step_ids.push_back(imputeStep(cell));
        training_data = cell.imputed_file;
      }
    }
    if (!cell.agent.empty()) cell.step_ids.push_back(trainStep(cell, training_data));
    plan_.cells.push_back(std::move(cell));
  }

  Plan take() { return std::move(plan_); }

 private:
  static std::string dimsTag(const DimsChoice& dims) {
    if (dims.list.empty()) return "c" + std::to_string(dims.count);
    std::vector<std::string> items;
    for (const int dim : dims.list) items.push_back(std::to_string(dim));
    return "d" + joined(items, "_");
  }

  static std::string datasetName(const Cell& cell, const DatasetSource& source) {
    const std::string base = cell.env + "-" + cell.quality;
    if (source.kind == "file") return base + "-file-" + std::filesystem::path(source.path).stem().string();
    if (source.kind == "ros")
      return base + "-ros-e" + std::to_string(source.episodes) + "-s" + std::to_string(source.seed);
    return base + "-n" + std::to_string(source.size) + "-s" + std::to_string(source.seed);
  }

  std::string corruptionName(const Cell& cell) const {
    std::string name = cell.dataset_name + "-" + dimsTag(cell.dims) + "-p" + formatRate(cell.rate) + "-" + cell.pattern;
    if (cell.pattern == "burst") name += "-b" + formatRate(cell.mean_burst);
    return name + "-s" + std::to_string(cell.seed);
  }

  static std::string cellId(const Cell& cell) {
    const std::string dims = cell.dims.list.empty() ? "c" + std::to_string(cell.dims.count) : dimsTag(cell.dims);
    return cell.dataset_name + "-" + dims + "-p" + formatRate(cell.rate) + "-" + cell.pattern + "-" + cell.method +
           "-" + (cell.agent.empty() ? "rmse" : cell.agent) + "-s" + std::to_string(cell.seed);
  }

  std::string datasetStep(const GridSpec& grid, Cell& cell) {
    const std::string& name = cell.dataset_name;
    cell.dataset_file = out_ + "/cache/datasets/" + name + ".hdf5";
    Step step;
    step.id = "dataset-" + name;
    step.kind = "dataset";
    if (grid.dataset.kind == "file") {
      // The user's file: the step only checks that it reads as a dataset, so a bad path fails its cells.
      cell.dataset_file = std::filesystem::absolute(grid.dataset.path).lexically_normal().string();
      step.argv = {tools_.bin_dir + "/dataset_info", cell.dataset_file};
    } else if (grid.dataset.kind == "ros") {
      // sim_node -> rosbag record -> bag_to_hdf5, with the build's nodes (BUILD_DIR: the bin folder's parent)
      step.argv = {"/usr/bin/env",
                   "BUILD_DIR=" + std::filesystem::path(tools_.bin_dir).parent_path().string(),
                   "/usr/bin/python3",
                   tools_.scripts_dir + "/record_sim_dataset.py",
                   "--env",
                   cell.env,
                   "--policy",
                   tools_.policies_dir + "/" + cell.env + "-" + cell.quality + ".h5",
                   "--episodes",
                   std::to_string(grid.dataset.episodes),
                   "--seed",
                   std::to_string(grid.dataset.seed),
                   "--real-time-factor",
                   formatRate(grid.dataset.real_time_factor),
                   "--out",
                   cell.dataset_file};
    } else {
      step.argv = {tools_.bin_dir + "/make_dataset",
                   "--env",
                   cell.env,
                   "--quality",
                   cell.quality,
                   "--size",
                   std::to_string(grid.dataset.size),
                   "--seed",
                   std::to_string(grid.dataset.seed),
                   cell.dataset_file};
    }
    step.outputs = {cell.dataset_file};
    step.priority = 4;  // datasets and corruptions first: every longer step waits on them
    return add(std::move(step), cell);
  }

  std::string corruptStep(Cell& cell, const std::string& dataset_step) {
    const std::string name = corruptionName(cell);
    cell.corrupted_file = out_ + "/cache/corrupted/" + name + ".hdf5";
    cell.corrupt_json = out_ + "/cache/corrupted/" + name + ".json";
    Step step;
    step.id = "corrupt-" + name;
    step.kind = "corrupt";
    step.argv = {tools_.bin_dir + "/corrupt_dataset", cell.dataset_file, cell.corrupted_file};
    if (cell.dims.list.empty()) {
      step.argv.insert(step.argv.end(), {"--dims", std::to_string(cell.dims.count)});
    } else {
      step.argv.push_back("--dim-list");
      for (const int dim : cell.dims.list) step.argv.push_back(std::to_string(dim));
    }
    step.argv.insert(step.argv.end(), {"--rate", formatRate(cell.rate), "--pattern", cell.pattern, "--seed",
                                       std::to_string(cell.seed), "--json", cell.corrupt_json});
    if (cell.pattern == "burst") step.argv.insert(step.argv.end(), {"--mean-burst", formatRate(cell.mean_burst)});
    step.outputs = {cell.corrupted_file, cell.corrupt_json};
    step.deps = {dataset_step};
    step.priority = 4;
    return add(std::move(step), cell);
  }

  std::string imputeStep(Cell& cell) {
    const std::string name = corruptionName(cell) + "-" + cell.method;
    cell.imputed_file = out_ + "/cache/imputed/" + name + ".hdf5";
    cell.impute_json = out_ + "/cache/imputed/" + name + ".json";
    Step step;
    step.id = "impute-" + name;
    step.kind = "impute";
    step.method = cell.method;
    step.argv = {tools_.bin_dir + "/impute_dataset",
                 cell.corrupted_file,
                 cell.imputed_file,
                 "--method",
                 cell.method,
                 "--truth",
                 cell.dataset_file,
                 "--seed",
                 std::to_string(cell.seed),
                 "--json",
                 cell.impute_json,
                 "--quiet",
                 "--context",
                 spec_.imputer.context};
    const std::vector<std::string> options =
        imputerFlags(spec_.imputer.options);  // every option, as the tool spells it
    step.argv.insert(step.argv.end(), options.begin(), options.end());
    step.outputs = {cell.imputed_file, cell.impute_json};
    step.deps = {"corrupt-" + corruptionName(cell)};
    step.priority = cell.agent.empty() ? 1 : 2;  // repairs that trainings wait for first
    return add(std::move(step), cell);
  }

  std::string trainStep(Cell& cell, const std::string& data) {
    // The oracle trains on the complete dataset: one run serves every missing setting of the grid.
    const std::string name = cell.method == "oracle"
                                 ? cell.dataset_name + "-oracle-" + cell.agent + "-s" + std::to_string(cell.seed)
                                 : corruptionName(cell) + "-" + cell.method + "-" + cell.agent;
    cell.agent_dir = out_ + "/runs/" + name;
    // the experiment's settings, then the cell's own (perCellAgentSettings says which, and from what)
    AgentTrainingSettings run = spec_.agent;
    run.algo = cell.agent;
    run.data = data;
    run.loop.env_name = cell.env;
    run.loop.seed = cell.seed;
    run.loop.out_dir = cell.agent_dir;
    run.loop.resume = true;  // an interrupted training continues from its checkpoint
    run.drop_incomplete_actions = cell.method == "discard";
    Step step;
    step.id = "train-" + name;
    step.kind = "train";
    step.method = cell.method;
    step.argv = {tools_.bin_dir + "/train_agent"};
    const std::vector<std::string> flags = agentFlags(run);  // every setting, as the tool spells it
    step.argv.insert(step.argv.end(), flags.begin(), flags.end());
    step.outputs = {cell.agent_dir + "/summary.json"};
    step.deps = {cell.step_ids.back()};
    step.priority = 3;
    return add(std::move(step), cell);
  }

  std::string add(Step step, const Cell& cell) {
    step.cost_class = step.kind + "/" + step.method + "/" + cell.dataset_name;
    const std::string id = step.id;
    if (!stepIndex_.count(id)) {
      stepIndex_[id] = plan_.steps.size();
      plan_.steps.push_back(std::move(step));
    }
    return id;
  }

  const ExperimentSpec& spec_;
  std::string out_;
  ToolPaths tools_;
  Plan plan_;
  std::map<std::string, std::size_t> stepIndex_;
  std::set<std::string> cellIds_;
};

}  // namespace

// plan.json: every field of a step and a cell, by its name
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(DimsChoice, count, list)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(Step, id, kind, method, cost_class, argv, outputs, deps, priority)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(Cell, id, grid, env, quality, dataset_kind, dataset_name, dataset_size, dims, rate,
                                   pattern, mean_burst, method, agent, seed, steps, step_ids, dataset_file,
                                   corrupted_file, corrupt_json, imputed_file, impute_json, agent_dir)

std::string formatRate(double rate) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", rate);
  return text;
}

const Step& Plan::step(const std::string& id) const {
  for (const Step& step : steps)
    if (step.id == id) return step;
  throw Error(out_dir + "/plan.json: no step '" + id + "'");
}

Plan makePlan(const ExperimentSpec& spec, const std::string& out_dir, const ToolPaths& tools) {
  PlanBuilder builder(spec, out_dir, tools);
  for (const GridSpec& grid : spec.grids)
    for (const std::string& env : grid.envs)
      for (const std::string& quality : grid.qualities)
        for (const DimsChoice& dims : grid.dims.at(env))
          for (const double rate : grid.rates)
            for (const std::string& pattern : grid.patterns)
              for (const unsigned seed : grid.seeds)
                for (const std::string& method : grid.methods) {
                  std::vector<std::string> agents = grid.agents;
                  if (agents.empty()) agents = {""};
                  for (const std::string& agent : agents) {
                    Cell cell;
                    cell.env = env;
                    cell.quality = quality;
                    cell.dataset_kind = grid.dataset.kind;
                    cell.dataset_size = grid.dataset.kind == "make_dataset" ? grid.dataset.size : 0;
                    cell.dims = dims;
                    cell.rate = rate;
                    cell.pattern = pattern;
                    cell.mean_burst = grid.mean_burst;
                    cell.method = method;
                    cell.agent = agent;
                    cell.seed = seed;
                    builder.addCell(grid, std::move(cell));
                  }
                }
  return builder.take();
}

void writePlan(const Plan& plan, const std::string& path) {
  const nlohmann::json json = {
      {"name", plan.name}, {"out_dir", plan.out_dir}, {"steps", plan.steps}, {"cells", plan.cells}};
  writeJsonFile(path, json, 1);
}

Plan readPlan(const std::string& path) {
  std::ifstream stream(path);
  if (!stream) throw Error(path + ": cannot read the plan (is this a run_experiment --out folder?)");
  try {
    const nlohmann::json json = nlohmann::json::parse(stream);
    Plan plan;
    plan.name = json.at("name");
    plan.out_dir = json.at("out_dir");
    plan.steps = json.at("steps").get<std::vector<Step>>();
    plan.cells = json.at("cells").get<std::vector<Cell>>();
    return plan;
  } catch (const nlohmann::json::exception& e) {
    throw Error(path + ": not a plan written by this run_experiment (" + std::string(e.what()) + ")");
  }
}

}  // namespace corimp::experiment
