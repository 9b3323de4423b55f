// make_dataset --env E --quality random|medium|expert|medium-expert --size N --seed S OUT: a
// D4RL-style dataset rolled out from the committed SAC policies (collect_data.py's rules;
// medium-expert = N medium rows then N expert rows, as D4RL's stitch of the two files).
#include <chrono>
#include <cmath>
#include <filesystem>

#include "corimp/metrics/d4rl_score.h"
#include "corimp/rl/policy_file.h"
#include "corimp/sim/collect_dataset.h"
#include "corimp/sim/make_env.h"
#include "tool_support.h"

namespace {

/// One block of rows: a policy file (empty = uniform random actions) rolled out from its own seed.
struct Part {
  std::string quality;
  std::string policy_path;
};

/// "make_dataset: 5000/20000 rows (25.0%)  1234 rows/s  ETA 12 s" every 5 s and at the end.
void printProgress(std::int64_t done, std::int64_t total, corimp::tools::ProgressPace& pace) {
  if (!pace.due(done == total)) return;
  const double seconds = pace.elapsed();
  const double rate = seconds > 0 ? done / seconds : 0.0;
  std::fprintf(stderr, "make_dataset: %ld/%ld rows (%.1f%%)  %.0f rows/s  ETA %.0f s\n", long(done), long(total),
               100.0 * done / total, rate, rate > 0 ? (total - done) / rate : 0.0);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Roll out random / medium / expert SAC policies into a D4RL-layout dataset", "make_dataset"};
  std::string envName, quality, out, policiesDir = CORIMP_POLICIES_DIR, mediumPolicy, expertPolicy, jsonPath;
  std::int64_t size = 1000000;
  std::uint64_t seed = 0;
  int gzip = 0;
  bool quiet = false;
  app.add_option("out", out, "output .hdf5")->required();
  app.add_option("--env", envName, "halfcheetah | hopper | walker2d")->required();
  app.add_option("--quality", quality, "behaviour policy")
      ->required()
      ->check(CLI::IsMember({"random", "medium", "expert", "medium-expert"}));
  app.add_option("--size", size, "rows per policy (medium-expert writes 2 x size)")->capture_default_str();
  app.add_option("--seed", seed, "seed of resets, policy noise and random actions")->capture_default_str();
  app.add_option("--policies", policiesDir, "directory of <env>-medium.h5 / <env>-expert.h5")->capture_default_str();
  app.add_option("--medium-policy", mediumPolicy, "medium policy file (default: POLICIES/<env>-medium.h5)");
  app.add_option("--expert-policy", expertPolicy, "expert policy file (default: POLICIES/<env>-expert.h5)");
  app.add_option("--gzip", gzip, "gzip level of the datasets, 0 = none (D4RL used gzip)")->capture_default_str();
  app.add_option("--json", jsonPath, "also write the summary as JSON");
  app.add_flag("--quiet", quiet, "no progress lines on stderr (by default: one every 5 s)");
  // Ctrl-C or SIGTERM stops the rollout within 1000 rows; the output file is then not written.
  return corimp::tools::runTool(app, argc, argv, [&] {
    if (size < 1) throw corimp::Error("--size must be positive, got " + std::to_string(size));
    const std::unique_ptr<corimp::MujocoEnv> env = corimp::makeEnv(envName);
    if (mediumPolicy.empty()) mediumPolicy = policiesDir + "/" + envName + "-medium.h5";
    if (expertPolicy.empty()) expertPolicy = policiesDir + "/" + envName + "-expert.h5";
    std::vector<Part> parts;
    if (quality == "random") parts = {{"random", ""}};
    if (quality == "medium") parts = {{"medium", mediumPolicy}};
    if (quality == "expert") parts = {{"expert", expertPolicy}};
    if (quality == "medium-expert") parts = {{"medium", mediumPolicy}, {"expert", expertPolicy}};

    // Load (and check) every policy before writing anything.
    std::vector<corimp::LoadedPolicy> policies;
    for (const Part& part : parts) {
      if (part.policy_path.empty()) {
        policies.emplace_back();
        continue;
      }
      policies.push_back(corimp::loadPolicyFile(part.policy_path));
      corimp::checkPolicyFitsEnv(policies.back(), part.policy_path, envName, env->observationDim(), env->actionDim());
    }

    corimp::DatasetWriteOptions writeOptions;
    writeOptions.gzip_level = gzip;
    corimp::DatasetWriter writer(out, env->observationDim(), env->actionDim(), writeOptions, env->model().nq,
                                 env->model().nv);
    corimp::Metadata metadata = {{"env", envName},
                                 {"quality", quality},
                                 {"seed", std::to_string(seed)},
                                 {"size", std::to_string(size)},
                                 {"max_episode_steps", "1000"},
                                 {"state_layout", env->stateLayout().toText()},
                                 {"generator", "corimp make_dataset (D4RL collect_data.py rules, sampled actions)"}};
    corimp::tools::installStopHandlers();
    const auto start = std::chrono::steady_clock::now();
    corimp::tools::ProgressPace pace(5.0);
    pace.due();  // the first line after 5 s, not at row 1000
    const std::int64_t total = size * static_cast<std::int64_t>(parts.size());
    std::vector<double> returns;
    nlohmann::json partsJson = nlohmann::json::array();
    for (std::size_t p = 0; p < parts.size(); ++p) {
      corimp::RolloutOptions options;
      options.rows = size;
      options.seed = seed + 1000003ull * p;
      corimp::Policy* policy = policies[p].policy.get();
      const std::int64_t offset = size * static_cast<std::int64_t>(p);
      corimp::ProgressHooks<corimp::RolloutProgress> progress;
      if (!quiet)
        progress.report = [&](const corimp::RolloutProgress& p) { printProgress(offset + p.rows, total, pace); };
      progress.stop = [] { return corimp::tools::stopFlag().load(); };
      const corimp::RolloutSummary summary = corimp::collectRollouts(*env, policy, options, writer, progress);
      const std::string key = parts.size() > 1 ? parts[p].quality + "_" : "";
      metadata[key + "policy"] = policy ? parts[p].policy_path : "uniform random actions";
      metadata[key + "algorithm"] = policy ? policies[p].info.algorithm : "random";
      if (policy) metadata[key + "policy_training_step"] = std::to_string(policies[p].info.training_step);
      returns.insert(returns.end(), summary.episode_returns.begin(), summary.episode_returns.end());
      partsJson.push_back({{"quality", parts[p].quality},
                           {"policy", metadata[key + "policy"]},
                           {"rows", summary.rows},
                           {"episodes", summary.episode_returns.size()},
                           {"terminals", summary.terminals},
                           {"timeouts", summary.timeouts}});
    }
    writer.finish(metadata);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    double mean = 0.0;
    for (double r : returns) mean += r;
    mean = returns.empty() ? NAN : mean / returns.size();
    const double normalized = returns.empty() ? NAN : corimp::d4rlNormalizedScore(envName, mean);
    std::printf(
        "%s: %s-%s, %ld rows in %.1f s (%.0f rows/s), %zu complete episodes, mean return %.1f "
        "(normalised %.1f)\n",
        out.c_str(), envName.c_str(), quality.c_str(), long(total), seconds, total / seconds, returns.size(), mean,
        normalized);
    if (!jsonPath.empty()) {
      corimp::writeJsonFile(jsonPath, {{"file", out},
                                       {"env", envName},
                                       {"quality", quality},
                                       {"rows", total},
                                       {"seconds", seconds},
                                       {"episodes", returns.size()},
                                       {"mean_return", mean},
                                       {"mean_normalized", normalized},
                                       {"parts", partsJson},
                                       {"metadata", metadata}});
    }
  });
}
