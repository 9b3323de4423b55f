// Imputer::imputeRow, the live node's path, for every method the factory makes: on a model reloaded
// from its file (as the node gets it) it gives impute()'s values on the same rows, within 1e-6, for
// every missing set the method takes, and after its first call it allocates nothing (malloc is counted
// in this executable). KNN also on a donor set large enough for deep trees.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <random>

#include "allocation_counter.h"
#include "corimp/impute/imputer_factory.h"
#include "test_fixtures.h"

namespace corimp {
namespace {

struct Rows {
  MatrixF actions;
  ActionMask mask;
  MatrixF context;
};

/// Correlated actions in [-1, 1] with 3 context columns they depend on. Columns 0 and 1 are never
/// missing (CORIMP's inputs); about 40% of the rows miss one of several sets of columns 2..p-1, so the
/// fit data has several donor patterns.
Rows fitRows(Eigen::Index rows, Eigen::Index p, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> normal;
  std::uniform_int_distribution<int> missingSet(0, 9);
  Rows r{MatrixF(rows, p), ActionMask::Ones(rows, p), MatrixF(rows, 3)};
  for (Eigen::Index i = 0; i < rows; ++i) {
    for (int k = 0; k < 3; ++k) r.context(i, k) = normal(rng);
    for (Eigen::Index j = 0; j < p; ++j)
      r.actions(i, j) = std::tanh(0.6f * r.context(i, j % 3) - 0.3f * r.context(i, (j + 1) % 3) + 0.2f * normal(rng));
    switch (missingSet(rng)) {
      case 0:
        r.mask(i, 2) = 0;
        break;
      case 1:
        r.mask.row(i).tail(p - 3).setZero();
        break;
      case 2:
        r.mask.row(i).tail(p - 2).setZero();
        break;
      case 3:
        r.mask(i, p - 1) = 0;
        break;
      default:
        break;
    }
  }
  r.actions = (r.mask.array() != 0).select(r.actions, 0.0f);  // the project's convention for missing
  return r;
}

/// One row per mask over p columns (all 2^p, complete and empty included) whose `required` dims are
/// observed, with fresh values; missing entries hold garbage the imputer must not read.
Rows everyMissingSet(Eigen::Index p, const std::vector<Eigen::Index>& required, unsigned seed) {
  const Rows values = fitRows(std::int64_t{1} << p, p, seed);
  Rows r{MatrixF(0, p), ActionMask(0, p), MatrixF(0, 3)};
  for (std::uint64_t bits = 0; bits < (std::uint64_t{1} << p); ++bits) {
    bool takes = true;
    for (Eigen::Index d : required) takes = takes && ((bits >> d) & 1u);
    if (!takes) continue;
    const Eigen::Index i = r.actions.rows();
    r.actions.conservativeResize(i + 1, p);
    r.mask.conservativeResize(i + 1, p);
    r.context.conservativeResize(i + 1, 3);
    r.context.row(i) = values.context.row(static_cast<Eigen::Index>(bits));
    for (Eigen::Index j = 0; j < p; ++j) {
      r.mask(i, j) = (bits >> j) & 1u;
      r.actions(i, j) = r.mask(i, j) ? std::tanh(values.context(bits, j % 3)) : 1e3f;
    }
  }
  return r;
}

/// `method` fitted on `fit`, saved and read back through the model file.
std::unique_ptr<Imputer> reloaded(const std::string& method, const Rows& fit) {
  ImputerSettings options;
  options.seed = 3;
  options.hidden = 32;
  options.context_hidden = 32;
  options.batch = 256;
  options.max_epochs = 15;
  options.patience = 5;
  auto imputer = makeImputer(method, options);
  const MatrixF context = method == "corimp_ctx" ? fit.context : MatrixF(fit.actions.rows(), 0);
  imputer->fit(fit.actions, fit.mask, context);
  const std::string path = test::scratchDir("imputer_rows_" + method) + "/model.h5";
  saveImputer(*imputer, path);
  return loadImputer(path);
}

/// imputeRow on every row of `queries` against impute() on all of them at once; then a second pass
/// over the same rows (every missing set again, after the warm-up) must allocate nothing.
void expectRowPathMatchesBatch(const Imputer& imputer, const Rows& queries) {
  SCOPED_TRACE(imputer.name());
  ASSERT_TRUE(imputer.realTimeRow());
  const bool usesContext = imputer.name() == "corimp_ctx";
  const MatrixF context = usesContext ? queries.context : MatrixF(queries.actions.rows(), 0);
  const MatrixF batch = imputer.impute(queries.actions, queries.mask, context);
  MatrixF rows = queries.actions;
  const RowVectorF noContext(0);
  const auto imputeAll = [&] {
    for (Eigen::Index i = 0; i < rows.rows(); ++i) {
      const RowVectorF& rowContext = usesContext ? RowVectorF(context.row(i)) : noContext;
      imputer.imputeRow(rows.row(i), queries.mask.row(i), rowContext);
    }
  };
  imputeAll();
  for (Eigen::Index i = 0; i < rows.rows(); ++i)
    for (Eigen::Index j = 0; j < rows.cols(); ++j) {
      ASSERT_TRUE(std::isfinite(rows(i, j))) << "row " << i << " col " << j;
      if (queries.mask(i, j)) {
        ASSERT_EQ(rows(i, j), queries.actions(i, j)) << "observed entry changed, row " << i << " col " << j;
      } else {
        ASSERT_NEAR(rows(i, j), batch(i, j), 1e-6) << "row " << i << " col " << j;
      }
    }
  // The context rows of the second pass are prepared outside the counted region.
  std::vector<RowVectorF> contexts;
  for (Eigen::Index i = 0; i < rows.rows(); ++i) contexts.push_back(usesContext ? context.row(i) : noContext);
  rows = queries.actions;
  const long allocations = test::allocationsDuring([&] {
    for (Eigen::Index i = 0; i < rows.rows(); ++i) imputer.imputeRow(rows.row(i), queries.mask.row(i), contexts[i]);
  });
  EXPECT_EQ(allocations, 0);
}

TEST(ImputerRows, EveryMethodMatchesBatchImputeAndAllocatesNothing) {
  test::expectCounterSeesAllocations();
  const Rows fit = fitRows(3000, 5, 1);
  for (const std::string& method : imputerMethods()) {
    const std::unique_ptr<Imputer> imputer = reloaded(method, fit);
    // hold_last, interpolate and corimp_seq fill from the rows around: test_imputer_units_and_time, test_live_repair
    if (imputer->usesTime()) continue;
    expectRowPathMatchesBatch(*imputer, everyMissingSet(5, imputer->requiredObservedDims(), 2));
  }
}

TEST(ImputerRows, KnnOnALargeDonorSetMatchesBatchImpute) {
  const std::unique_ptr<Imputer> knn = reloaded("knn", fitRows(40000, 6, 4));
  expectRowPathMatchesBatch(*knn, everyMissingSet(6, {}, 5));
}

TEST(ImputerRows, RowErrorsNameTheMethod) {
  const Rows fit = fitRows(500, 4, 6);
  for (const std::string method : {"mice", "knn"}) {
    const std::unique_ptr<Imputer> imputer = reloaded(method, fit);
    RowVectorF row = RowVectorF::Zero(3);
    const RowMask mask = RowMask::Ones(3);
    EXPECT_THROW(imputer->imputeRow(row, mask, RowVectorF()), std::exception) << method << ": wrong width";
    RowVectorF nan = RowVectorF::Zero(4);
    nan[1] = std::nanf("");
    RowMask observed = RowMask::Ones(4);
    observed[0] = 0;
    try {
      imputer->imputeRow(nan, observed, RowVectorF());
      ADD_FAILURE() << method << ": an observed NaN was accepted";
    } catch (const std::exception& e) {
      EXPECT_NE(std::string(e.what()).find(method), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace corimp
