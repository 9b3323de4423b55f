// dataset_info FILE: rows, dims, episodes, returns and missing actions per dimension of a D4RL file.
#include <algorithm>
#include <cstdio>

#include "corimp/data/dataset_summary.h"
#include "corimp/data/hdf5_dataset.h"
#include "corimp/metrics/d4rl_score.h"
#include "tool_support.h"

int main(int argc, char** argv) {
  CLI::App app{"Summarise a D4RL-layout HDF5 dataset", "dataset_info"};
  std::string path, json_path, missing_as;
  app.add_option("file", path, "dataset (.hdf5)")->required();
  app.add_option("--json", json_path, "also write the summary as JSON to this file");
  corimp::tools::addMissingAsFlag(app, missing_as);
  return corimp::tools::runTool(app, argc, argv, [&] {
    corimp::DatasetReadReport report;
    const corimp::Transitions data = corimp::readDataset(path, corimp::parseMissingAs(missing_as), &report);
    const corimp::DatasetSummary s = corimp::summarize(data);
    std::printf("%s\n  rows %ld  state dim %ld  action dim %ld\n", path.c_str(), long(s.rows), long(s.state_dim),
                long(s.action_dim));
    std::printf("  episodes %ld (terminals %ld, timeouts %ld)  return mean %.2f std %.2f min %.2f max %.2f\n",
                s.episodes, s.terminals, s.timeouts, s.return_mean, s.return_std, s.return_min, s.return_max);
    // The D4RL score is linear in the return, so the normalised mean is the mean's normalisation.
    const auto env = data.metadata.find("env");
    const std::vector<std::string> tasks = corimp::d4rlTasks();
    const bool scored = env != data.metadata.end() && s.episodes > 0 &&
                        std::find(tasks.begin(), tasks.end(), env->second) != tasks.end();
    const double normalized = scored ? corimp::d4rlNormalizedScore(env->second, s.return_mean) : 0.0;
    if (scored) std::printf("  D4RL-normalised episode return (%s) mean %.1f\n", env->second.c_str(), normalized);
    std::printf("  action mask: %s  complete rows %ld (%.1f%%)\n",
                report.had_mask ? "from file" : ("--missing-as " + missing_as).c_str(), s.complete_rows,
                s.rows ? 100.0 * s.complete_rows / s.rows : 0.0);
    std::printf("  missing per dim:");
    for (size_t j = 0; j < s.missing_per_dim.size(); ++j)
      std::printf("  %zu: %ld (%.1f%%)", j, s.missing_per_dim[j], 100.0 * s.missing_fraction_per_dim[j]);
    std::printf("\n");
    if (report.derived_next_observations) std::printf("  next_observations: derived from observations[i+1]\n");
    for (const auto& [key, value] : data.metadata) std::printf("  metadata %s = %s\n", key.c_str(), value.c_str());
    if (!json_path.empty()) {
      nlohmann::json json = s.toJson();
      json["file"] = path;
      json["metadata"] = data.metadata;
      if (scored) json["return_normalized_mean"] = normalized;
      corimp::writeJsonFile(json_path, json);
    }
  });
}
