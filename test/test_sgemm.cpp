// Our GEMM (nn/sgemm), for every kernel family this CPU runs, against a double-precision reference on
// every transpose combination and the shapes that hit its edges: partial register tiles (m, n not
// multiples of any family's tile), several k blocks, several n panels, strided operands, beta 0 / 1 /
// other, the thin (matrix-vector) path and the threaded path; then on the networks' layer shapes
// against the plain family and cblas_sgemm. A family the CPU lacks is reported as skipped, by name.
#include <gtest/gtest.h>

#include <cblas.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "corimp/nn/kernel.h"
#include "corimp/nn/sgemm.h"

namespace corimp::nn {
namespace {

struct Case {
  bool transposeA, transposeB;
  std::ptrdiff_t m, n, k;
  float beta;
};

struct Operands {
  std::vector<float> a, b, c;
  std::ptrdiff_t lda, ldb, ldc;
};

// Operands with leading dimensions 3 wider than needed, so strides are exercised.
Operands makeOperands(const Case& t, std::mt19937& rng) {
  std::uniform_real_distribution<float> uniform(-1.0f, 1.0f);
  Operands o;
  const std::ptrdiff_t aRows = t.transposeA ? t.k : t.m, aCols = t.transposeA ? t.m : t.k;
  const std::ptrdiff_t bRows = t.transposeB ? t.n : t.k, bCols = t.transposeB ? t.k : t.n;
  o.lda = aCols + 3;
  o.ldb = bCols + 3;
  o.ldc = t.n + 3;
  o.a.resize(static_cast<std::size_t>(aRows * o.lda));
  o.b.resize(static_cast<std::size_t>(bRows * o.ldb));
  o.c.resize(static_cast<std::size_t>(t.m * o.ldc));
  for (float& x : o.a) x = uniform(rng);
  for (float& x : o.b) x = uniform(rng);
  for (float& x : o.c) x = t.beta == 0.0f ? std::numeric_limits<float>::quiet_NaN() : uniform(rng);
  return o;
}

float elementA(const Case& t, const Operands& o, std::ptrdiff_t i, std::ptrdiff_t p) {
  return t.transposeA ? o.a[p * o.lda + i] : o.a[i * o.lda + p];
}
float elementB(const Case& t, const Operands& o, std::ptrdiff_t p, std::ptrdiff_t j) {
  return t.transposeB ? o.b[j * o.ldb + p] : o.b[p * o.ldb + j];
}

std::string describe(const Case& t) {
  return std::string(t.transposeA ? "T" : "N") + (t.transposeB ? "T" : "N") + " m=" + std::to_string(t.m) +
         " n=" + std::to_string(t.n) + " k=" + std::to_string(t.k) + " beta=" + std::to_string(t.beta);
}

// Checks every element against the double reference; the padding columns of c must stay untouched.
void expectMatchesReference(const Case& t) {
  std::mt19937 rng(static_cast<unsigned>(t.m * 131 + t.n * 17 + t.k));
  Operands o = makeOperands(t, rng);
  const std::vector<float> before = o.c;
  sgemm(t.transposeA, t.transposeB, t.m, t.n, t.k, o.a.data(), o.lda, o.b.data(), o.ldb, t.beta, o.c.data(), o.ldc);
  // Float accumulation over k terms of size <= 1: error <= k * eps * sum|a b|, far below 1e-6 * k.
  const double tolerance = 1e-6 * static_cast<double>(t.k) + 1e-6;
  for (std::ptrdiff_t i = 0; i < t.m; ++i) {
    for (std::ptrdiff_t j = 0; j < o.ldc; ++j) {
      const float got = o.c[static_cast<std::size_t>(i * o.ldc + j)];
      const float old = before[static_cast<std::size_t>(i * o.ldc + j)];
      if (j >= t.n) {
        ASSERT_TRUE(std::isnan(old) ? std::isnan(got) : got == old) << describe(t) << " wrote padding";
        continue;
      }
      double expected = t.beta == 0.0f ? 0.0 : static_cast<double>(t.beta) * old;
      for (std::ptrdiff_t p = 0; p < t.k; ++p) {
        expected += static_cast<double>(elementA(t, o, i, p)) * static_cast<double>(elementB(t, o, p, j));
      }
      ASSERT_NEAR(got, expected, tolerance) << describe(t) << " at (" << i << ", " << j << ")";
    }
  }
}

// Runs each test once per kernel family; the CPU's own choice is restored afterwards.
class SgemmKernel : public ::testing::TestWithParam<KernelKind> {
 protected:
  void SetUp() override {
    if (!cpuSupports(GetParam())) GTEST_SKIP() << kernelName(GetParam()) << " not run: this CPU lacks it";
    useKernel(GetParam());
  }
  void TearDown() override { useKernel(chosen_); }

 private:
  KernelKind chosen_ = activeKernel();
};

TEST_P(SgemmKernel, MatchesReferenceOnEdgeShapes) {
  const std::ptrdiff_t ms[] = {1, 3, 8, 13, 97, 200};
  const std::ptrdiff_t ns[] = {1, 5, 16, 33, 100};
  const std::ptrdiff_t ks[] = {1, 7, 257, 600};
  for (bool ta : {false, true})
    for (bool tb : {false, true})
      for (auto m : ms)
        for (auto n : ns)
          for (auto k : ks) expectMatchesReference({ta, tb, m, n, k, 0.0f});
}

TEST_P(SgemmKernel, HonoursBeta) {
  for (bool ta : {false, true})
    for (bool tb : {false, true})
      for (float beta : {1.0f, 0.5f, -2.0f}) {
        expectMatchesReference({ta, tb, 37, 45, 300, beta});
        expectMatchesReference({ta, tb, 1, 45, 300, beta});  // the single-row (matrix-vector) path
      }
}

TEST_P(SgemmKernel, SpansSeveralColumnPanels) {
  // n beyond one packed panel of B (2048 columns).
  expectMatchesReference({false, true, 24, 2100, 40, 0.0f});
  expectMatchesReference({true, false, 24, 2100, 40, 1.0f});
}

TEST_P(SgemmKernel, TwoThreadsGiveTheSameBitsAsOne) {
  // Each element is summed by one thread in the same k order, so threading must not change any bit.
  const Case t{false, true, 300, 260, 520, 0.0f};
  std::mt19937 rng(7);
  Operands o = makeOperands(t, rng);
  const int saved = openblas_get_num_threads();
  std::vector<float> one(o.c.size()), two(o.c.size());
  openblas_set_num_threads(1);
  sgemm(t.transposeA, t.transposeB, t.m, t.n, t.k, o.a.data(), o.lda, o.b.data(), o.ldb, 0.0f, one.data(), o.ldc);
  openblas_set_num_threads(2);
  sgemm(t.transposeA, t.transposeB, t.m, t.n, t.k, o.a.data(), o.lda, o.b.data(), o.ldb, 0.0f, two.data(), o.ldc);
  openblas_set_num_threads(saved);
  for (std::ptrdiff_t i = 0; i < t.m; ++i)
    for (std::ptrdiff_t j = 0; j < t.n; ++j)
      ASSERT_EQ(one[static_cast<std::size_t>(i * o.ldc + j)], two[static_cast<std::size_t>(i * o.ldc + j)]);
}

TEST_P(SgemmKernel, AgreesWithBlas) {
  const Case t{true, false, 64, 96, 1024, 0.0f};
  std::mt19937 rng(3);
  Operands o = makeOperands(t, rng);
  std::vector<float> ours(o.c.size()), blas(o.c.size());
  sgemm(t.transposeA, t.transposeB, t.m, t.n, t.k, o.a.data(), o.lda, o.b.data(), o.ldb, 0.0f, ours.data(), o.ldc);
  sgemmBlas(t.transposeA, t.transposeB, t.m, t.n, t.k, o.a.data(), o.lda, o.b.data(), o.ldb, 0.0f, blas.data(), o.ldc);
  for (std::ptrdiff_t i = 0; i < t.m; ++i)
    for (std::ptrdiff_t j = 0; j < t.n; ++j)
      ASSERT_NEAR(ours[static_cast<std::size_t>(i * o.ldc + j)], blas[static_cast<std::size_t>(i * o.ldc + j)], 1e-4);
}

// c by `kernel` for the case, with fresh operands from `seed`.
std::vector<float> productBy(KernelKind kernel, const Case& t, const Operands& o) {
  const KernelKind saved = activeKernel();
  useKernel(kernel);
  std::vector<float> c(o.c);
  sgemm(t.transposeA, t.transposeB, t.m, t.n, t.k, o.a.data(), o.lda, o.b.data(), o.ldb, t.beta, c.data(), o.ldc);
  useKernel(saved);
  return c;
}

// The products of one training step of the networks: CORIMP (batch 1024: 4 -> 1024 -> 1024 -> 2) and
// the RL critics (batch 256: 23 -> 256 -> 256 -> 1): forward x W^T, input gradient g W, weight
// gradient g^T x, and the live repair's single row.
const Case kNetworkShapes[] = {
    {false, true, 1024, 1024, 4, 0.0f},  {false, true, 1024, 1024, 1024, 0.0f},  {false, true, 1024, 2, 1024, 0.0f},
    {false, false, 1024, 1024, 2, 0.0f}, {false, false, 1024, 1024, 1024, 0.0f}, {true, false, 1024, 1024, 1024, 0.0f},
    {true, false, 2, 1024, 1024, 0.0f},  {true, false, 1024, 4, 1024, 0.0f},     {false, true, 1, 1024, 1024, 0.0f},
    {false, true, 256, 256, 23, 0.0f},   {false, true, 256, 256, 256, 0.0f},     {false, true, 256, 1, 256, 0.0f},
    {false, false, 256, 256, 256, 0.0f}, {true, false, 256, 256, 256, 0.0f},     {true, false, 256, 23, 256, 0.0f},
    {false, true, 256, 256, 256, 0.5f},  {false, false, 250, 100, 300, -2.0f},  // beta, and a partial last block
};

TEST_P(SgemmKernel, AgreesWithThePlainKernelAndBlasOnTheNetworksShapes) {
  for (const Case& t : kNetworkShapes) {
    std::mt19937 rng(static_cast<unsigned>(t.m + 7 * t.n + 13 * t.k));
    const Operands o = makeOperands(t, rng);
    const std::vector<float> ours = productBy(GetParam(), t, o);
    const std::vector<float> plain = productBy(KernelKind::Generic, t, o);
    std::vector<float> blas(o.c);
    sgemmBlas(t.transposeA, t.transposeB, t.m, t.n, t.k, o.a.data(), o.lda, o.b.data(), o.ldb, t.beta, blas.data(),
              o.ldc);
    // float sums of k products of size <= 1, in different orders: a few ulps of sqrt(k) per term
    const float tolerance = 2e-6f * static_cast<float>(t.k) + 1e-6f;
    for (std::ptrdiff_t i = 0; i < t.m; ++i)
      for (std::ptrdiff_t j = 0; j < t.n; ++j) {
        const std::size_t at = static_cast<std::size_t>(i * o.ldc + j);
        ASSERT_NEAR(ours[at], plain[at], tolerance) << describe(t) << " at (" << i << ", " << j << ") vs generic";
        ASSERT_NEAR(ours[at], blas[at], tolerance) << describe(t) << " at (" << i << ", " << j << ") vs cblas";
      }
  }
}

TEST_P(SgemmKernel, TwoThreadsGiveTheSameBitsOnTheNetworksShapes) {
  const int saved = openblas_get_num_threads();
  for (const Case& t : kNetworkShapes) {
    std::mt19937 rng(static_cast<unsigned>(t.m + 3 * t.n + 5 * t.k));
    const Operands o = makeOperands(t, rng);
    openblas_set_num_threads(1);
    const std::vector<float> one = productBy(GetParam(), t, o);
    openblas_set_num_threads(2);
    const std::vector<float> two = productBy(GetParam(), t, o);
    for (std::size_t at = 0; at < one.size(); ++at) {
      ASSERT_TRUE(one[at] == two[at] || (std::isnan(one[at]) && std::isnan(two[at]))) << describe(t);
    }
  }
  openblas_set_num_threads(saved);
}

INSTANTIATE_TEST_SUITE_P(Families, SgemmKernel,
                         ::testing::Values(KernelKind::Generic, KernelKind::Avx2, KernelKind::Avx512),
                         [](const ::testing::TestParamInfo<KernelKind>& info) { return kernelName(info.param); });

}  // namespace
}  // namespace corimp::nn
