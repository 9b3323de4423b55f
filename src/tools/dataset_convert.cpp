// dataset_convert IN OUT --to minari|d4rl: between our D4RL-layout files and Minari datasets. IN is either
// (readDataset tells them apart); OUT is a Minari root directory (the dataset goes to OUT/<dataset-id>) or a
// D4RL .hdf5 file.
#include <cstdio>

#include "corimp/data/hdf5_dataset.h"
#include "corimp/data/minari_dataset.h"
#include "corimp/data/minari_info.h"
#include "tool_support.h"

int main(int argc, char** argv) {
  CLI::App app{"Convert a dataset between D4RL HDF5 and Minari (both read as input)", "dataset_convert"};
  std::string in, out, to, dataset_id, missing_as;
  int gzip = 0;
  app.add_option("in", in, "input: a D4RL-layout .hdf5 file or a Minari dataset directory")->required();
  app.add_option("out", out, "--to minari: the Minari root directory (like MINARI_DATASETS_PATH); --to d4rl: the .hdf5")
      ->required();
  app.add_option("--to", to, "output format")->check(CLI::IsMember({"minari", "d4rl"}))->required();
  app.add_option("--dataset-id", dataset_id, "--to minari: (namespace/)name-vN, e.g. corimp/hopper/medium-v0");
  app.add_option("--gzip", gzip, "--to d4rl: gzip level of the output, 0 = none")
      ->default_val(0)
      ->check(CLI::Range(0, 9));
  corimp::tools::addMissingAsFlag(app, missing_as);
  return corimp::tools::runTool(app, argc, argv, [&] {
    if (to == "minari" && dataset_id.empty()) throw corimp::Error("--to minari needs --dataset-id (namespace/)name-vN");
    if (to == "d4rl" && !dataset_id.empty()) throw corimp::Error("--dataset-id is for --to minari only");
    const corimp::Transitions data = corimp::readDataset(in, corimp::parseMissingAs(missing_as));
    std::string written = out;
    if (to == "minari") {
      written = corimp::writeMinariDataset(out, data, corimp::minariInfoOf(data, dataset_id, in));
    } else {
      corimp::writeDataset(out, data, {gzip, 0});
    }
    std::printf("%s -> %s (%s): %ld rows\n", in.c_str(), written.c_str(), to.c_str(), static_cast<long>(data.rows()));
  });
}
