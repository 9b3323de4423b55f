// corrupt_dataset IN OUT: drops action entries by a MissingSpec (paper protocol, per entry, or bursts).
#include <cstdio>

#include "corimp/data/hdf5_dataset.h"
#include "corimp/missing/mask_generator.h"
#include "tool_support.h"

int main(int argc, char** argv) {
  CLI::App app{"Drop action channels from a dataset: missing entries become 0.0 with action_mask 0", "corrupt_dataset"};
  std::string in, out, pattern = "block", missing_as, json_path;
  corimp::MissingSpec spec;
  int gzip = 0;
  app.add_option("in", in, "input dataset (.hdf5)")->required();
  app.add_option("out", out, "output dataset (.hdf5), written atomically")->required();
  auto* dims = app.add_option("--dims", spec.dim_count, "c: number of action dims to drop, chosen from --seed");
  app.add_option("--dim-list", spec.dim_list, "the action dims to drop, e.g. 0,3")->delimiter(',')->excludes(dims);
  app.add_option("--rate", spec.rate, "p: probability that a chosen entry is missing")->default_val(0.5);
  app.add_option("--pattern", pattern, "block (paper: whole row of chosen dims), entry, or burst")
      ->check(CLI::IsMember({"block", "entry", "burst"}))
      ->default_val("block");
  app.add_option("--mean-burst", spec.mean_burst, "burst pattern: mean drop-out length in rows")->default_val(10);
  app.add_option("--seed", spec.seed, "seed of the dim choice and the mask")->default_val(0);
  app.add_option("--gzip", gzip, "gzip level of the output, 0 = none")->default_val(0)->check(CLI::Range(0, 9));
  app.add_option("--json", json_path, "also write what was dropped as JSON to this file");
  corimp::tools::addMissingAsFlag(app, missing_as);
  return corimp::tools::runTool(app, argc, argv, [&] {
    if (spec.dim_list.empty() && spec.dim_count == 0) throw corimp::Error("give --dims C or --dim-list 0,3");
    spec.pattern = corimp::parseMissingPattern(pattern);
    corimp::Transitions data = corimp::readDataset(in, corimp::parseMissingAs(missing_as));
    spec.validate(static_cast<int>(data.actionDim()));  // before any work: bad flags fail fast
    const long before = static_cast<long>((data.action_mask.array() == 0).count());
    corimp::applyMissing(data, spec);
    data.metadata["corrupted_from"] = in;
    corimp::writeDataset(out, data, {gzip, 0});
    const long after = static_cast<long>((data.action_mask.array() == 0).count());
    const double fraction = static_cast<double>(after) / static_cast<double>(data.actions.size());
    std::printf("%s -> %s: %s, %ld missing entries (%.2f%% of all), %ld were missing before\n", in.c_str(), out.c_str(),
                data.metadata["missing_spec"].c_str(), after, 100.0 * fraction, before);
    if (!json_path.empty())
      corimp::writeJsonFile(json_path, {{"in", in},
                                        {"out", out},
                                        {"spec", nlohmann::json::parse(data.metadata["missing_spec"])},
                                        {"missing_entries", after},
                                        {"missing_before", before}});
  });
}
