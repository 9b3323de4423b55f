// bench_imputer_rows: what one live tick's imputation costs — Imputer::imputeRow on a single row — for
// each method, fitted on a large dataset (default 1M rows x 6 actions, as a D4RL file), per number of
// missing dims. Peer in the same run: impute() on that one row, the path a live node had before the
// methods got their own row path (for KNN a scan of every donor). Prints p50 / p99 / max per call.
#include <cblas.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>

#include "bench_util.h"
#include "corimp/impute/imputer_factory.h"

namespace {

using Clock = std::chrono::steady_clock;

struct Timing {
  double p50 = 0, p99 = 0, max = 0;  // microseconds
};

template <class Call>
Timing timeCalls(int calls, Call call) {
  std::vector<double> us;
  us.reserve(static_cast<std::size_t>(calls));
  for (int i = 0; i < calls; ++i) {
    const auto start = Clock::now();
    call(i);
    us.push_back(std::chrono::duration<double, std::micro>(Clock::now() - start).count());
  }
  std::sort(us.begin(), us.end());
  return {us[us.size() / 2], us[us.size() * 99 / 100], us.back()};
}

/// Actions driven by a 2-d latent (as a gait's phase drives the joints), block-missing on the last
/// third of the dims in 30% of the rows (the paper's protocol).
void makeData(Eigen::Index rows, Eigen::Index p, corimp::MatrixF& actions, corimp::ActionMask& mask) {
  std::mt19937 rng(1);
  std::normal_distribution<float> normal;
  std::uniform_real_distribution<float> uniform(0.0f, 1.0f);
  actions.resize(rows, p);
  mask = corimp::ActionMask::Ones(rows, p);
  for (Eigen::Index i = 0; i < rows; ++i) {
    const float u = normal(rng), v = normal(rng);
    for (Eigen::Index j = 0; j < p; ++j)
      actions(i, j) = std::tanh(0.7f * (j % 2 ? u : v) + 0.3f * static_cast<float>(j) * u * v / p + 0.1f * normal(rng));
    if (uniform(rng) < 0.3f) mask.row(i).tail(p / 3).setZero();
  }
  actions = (mask.array() != 0).select(actions, 0.0f);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Per-row imputation latency (imputeRow) against impute() of one row", "bench_imputer_rows"};
  long rows = 1000000;
  int dims = 6;
  int calls = 2000;
  std::string methods_text = "mean,mice,knn,corimp";
  std::string json_path;
  app.add_option("--rows", rows, "fit rows")->default_val(1000000);
  app.add_option("--dims", dims, "action dims")->default_val(6);
  app.add_option("--calls", calls, "timed calls per case")->default_val(2000);
  app.add_option("--methods", methods_text, "comma list of methods")->default_val("mean,mice,knn,corimp");
  app.add_option("--json", json_path, "also write the results as JSON to this file");
  CLI11_PARSE(app, argc, argv);
  corimp::bench::printMachine();
  openblas_set_num_threads(1);  // as imputer_node does: one row is too small to share

  corimp::MatrixF actions;
  corimp::ActionMask mask;
  makeData(rows, dims, actions, mask);
  std::vector<std::string> methods;
  std::stringstream parts(methods_text);
  for (std::string m; std::getline(parts, m, ',');) methods.push_back(m);

  // Query rows: fresh complete rows; the mask of each case hides the first `missing` non-required dims.
  corimp::MatrixF queries;
  corimp::ActionMask unusedMask;
  makeData(calls, dims, queries, unusedMask);
  nlohmann::json json = nlohmann::json::array();
  std::printf("%-8s %7s %8s %10s %10s %10s %12s %12s %8s\n", "method", "missing", "build s", "row p50 us", "row p99 us",
              "row max us", "impute p50", "impute p99", "speedup");
  for (const std::string& method : methods) {
    corimp::ImputerSettings options;
    options.max_epochs = 1;  // the weights do not matter for the time
    auto imputer = corimp::makeImputer(method, options);
    // A network's row cost does not depend on its training set: one epoch on a few thousand rows.
    const bool learned = method == "corimp" || method == "corimp_ctx";
    const Eigen::Index fitRows = learned ? std::min<Eigen::Index>(rows, 4096) : rows;
    imputer->fit(actions.topRows(fitRows), mask.topRows(fitRows), corimp::MatrixF(fitRows, 0));
    const std::vector<Eigen::Index> required = imputer->requiredObservedDims();
    std::vector<Eigen::Index> fillable;
    for (Eigen::Index d = dims - 1; d >= 0; --d)
      if (std::find(required.begin(), required.end(), d) == required.end()) fillable.push_back(d);
    for (std::size_t missing = 1; missing <= std::min<std::size_t>(fillable.size(), dims - 1); ++missing) {
      corimp::RowMask observed = corimp::RowMask::Ones(dims);
      for (std::size_t m = 0; m < missing; ++m) observed[fillable[m]] = 0;
      corimp::RowVectorF row(dims);
      const corimp::RowVectorF noContext(0);
      const auto buildStart = Clock::now();
      row = queries.row(0);
      imputer->imputeRow(row, observed, noContext);  // warm-up: KNN builds its trees here
      const double build = std::chrono::duration<double>(Clock::now() - buildStart).count();
      const Timing fast = timeCalls(calls, [&](int i) {
        row = queries.row(i);
        imputer->imputeRow(row, observed, noContext);
      });
      // The peer on fewer calls: a KNN scan of 1M donors takes tens of ms.
      const corimp::ActionMask batchMask = observed;
      const corimp::MatrixF empty(1, 0);
      const Timing batch = timeCalls(std::max(20, calls / 20), [&](int i) {
        const corimp::MatrixF one = queries.row(i);
        (void)imputer->impute(one, batchMask, empty);
      });
      std::printf("%-8s %7zu %8.3f %10.1f %10.1f %10.1f %12.1f %12.1f %7.1fx\n", method.c_str(), missing, build,
                  fast.p50, fast.p99, fast.max, batch.p50, batch.p99, batch.p50 / fast.p50);
      json.push_back({{"method", method},
                      {"fit_rows", rows},
                      {"dims", dims},
                      {"missing", missing},
                      {"first_call_s", build},
                      {"row_p50_us", fast.p50},
                      {"row_p99_us", fast.p99},
                      {"row_max_us", fast.max},
                      {"impute_p50_us", batch.p50},
                      {"impute_p99_us", batch.p99}});
    }
  }
  std::printf(
      "'build s' = the first imputeRow after fit (KNN: its trees, once per model). Missing dims are taken\n"
      "from the last non-input dim down; impute() = the same row through the batch path.\n");
  if (!json_path.empty()) std::ofstream(json_path) << json.dump(2) << "\n";
  return 0;
}
