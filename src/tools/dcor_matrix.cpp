// dcor_matrix FILE: the C x C distance-correlation matrix between action dimensions (the paper's Fig. 5).
#include <cstdio>
#include <fstream>

#include "corimp/data/atomic_file.h"
#include "corimp/data/hdf5_dataset.h"
#include "corimp/metrics/distance_correlation.h"
#include "tool_support.h"

int main(int argc, char** argv) {
  CLI::App app{"Distance correlation between the action dimensions of a dataset (complete rows only)", "dcor_matrix"};
  std::string path, csv_path, json_path, missing_as, key = "actions";
  long max_rows = 0;
  app.add_option("file", path, "dataset (.hdf5)")->required();
  app.add_option("--key", key, "which table: actions or observations")
      ->check(CLI::IsMember({"actions", "observations"}))
      ->default_val("actions");
  app.add_option("--max-rows", max_rows, "use only the first N complete rows (0 = all)")->default_val(0);
  app.add_option("--csv", csv_path, "write the matrix as CSV to this file");
  app.add_option("--json", json_path, "write the matrix as JSON to this file");
  corimp::tools::addMissingAsFlag(app, missing_as);
  return corimp::tools::runTool(app, argc, argv, [&] {
    const corimp::Transitions data = corimp::readDataset(path, corimp::parseMissingAs(missing_as));
    // Missing entries hold 0.0, which would invent dependence: keep only rows with every action observed.
    std::vector<Eigen::Index> rows;
    for (Eigen::Index i = 0; i < data.rows() && (max_rows == 0 || long(rows.size()) < max_rows); ++i)
      if (data.action_mask.row(i).minCoeff() == 1) rows.push_back(i);
    const corimp::MatrixF& table = key == "actions" ? data.actions : data.observations;
    corimp::MatrixF selected(rows.size(), table.cols());
    for (size_t r = 0; r < rows.size(); ++r) selected.row(r) = table.row(rows[r]);
    const corimp::MatrixD dcor = corimp::distanceCorrelationMatrix(selected);
    std::printf("distance correlation of %s over %zu complete rows of %s\n", key.c_str(), rows.size(), path.c_str());
    std::printf("     ");
    for (Eigen::Index j = 0; j < dcor.cols(); ++j) std::printf(" %6ld", long(j));
    std::printf("\n");
    for (Eigen::Index i = 0; i < dcor.rows(); ++i) {
      std::printf("%4ld ", long(i));
      for (Eigen::Index j = 0; j < dcor.cols(); ++j) std::printf(" %6.3f", dcor(i, j));
      std::printf("\n");
    }
    nlohmann::json matrix = nlohmann::json::array();
    for (Eigen::Index i = 0; i < dcor.rows(); ++i) {
      std::vector<double> row(dcor.row(i).data(), dcor.row(i).data() + dcor.cols());
      matrix.push_back(row);
    }
    if (!json_path.empty())
      corimp::writeJsonFile(json_path, {{"file", path}, {"key", key}, {"rows", rows.size()}, {"dcor", matrix}});
    if (!csv_path.empty()) {
      corimp::AtomicFile output(csv_path);
      {
        std::ofstream csv(output.tempPath());
        csv.precision(9);
        for (Eigen::Index i = 0; i < dcor.rows(); ++i)
          for (Eigen::Index j = 0; j < dcor.cols(); ++j) csv << dcor(i, j) << (j + 1 < dcor.cols() ? "," : "\n");
        if (!csv) throw corimp::Error(csv_path + ": cannot write CSV");
      }
      output.commit();
    }
  });
}
