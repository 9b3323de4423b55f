#include "corimp/metrics/distance_correlation.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <vector>

#include "corimp/data/error.h"

namespace corimp {

namespace {

/// One variable prepared once for all its pairs: standardised values (dCor is invariant to shift and
/// positive scale, and O(1) magnitudes keep the double sums accurate), sort order, dense ranks with
/// ties sharing a rank, and the distance-matrix row sums a_i. = sum_j |x_i - x_j|.
struct Prepared {
  std::vector<double> value;
  std::vector<int> order;
  std::vector<int> rank;  // 1-based
  int rank_count = 0;
  std::vector<double> row_sum;
  long double total = 0;  // a_..
};

Prepared prepare(const VectorD& x) {
  const int n = static_cast<int>(x.size());
  Prepared p;
  const double mean = x.mean();
  const double spread = std::sqrt((x.array() - mean).square().mean());
  const double scale = spread > 0 ? 1.0 / spread : 1.0;
  p.value.resize(n);
  for (int i = 0; i < n; ++i) p.value[i] = (x[i] - mean) * scale;
  p.order.resize(n);
  std::iota(p.order.begin(), p.order.end(), 0);
  std::sort(p.order.begin(), p.order.end(), [&](int a, int b) { return p.value[a] < p.value[b]; });
  p.rank.resize(n);
  p.row_sum.resize(n);
  long double prefix = 0;  // sum of the values before sorted position k
  long double sum = 0;
  for (double v : p.value) sum += v;
  for (int k = 0; k < n; ++k) {
    const int i = p.order[k];
    if (k == 0 || p.value[i] != p.value[p.order[k - 1]]) ++p.rank_count;
    p.rank[i] = p.rank_count;
    // sum_j |x_k - x_j| = x_k (k - (n-1-k)) - prefix + (sum - prefix - x_k); ties contribute 0 either way.
    const long double v = p.value[i];
    p.row_sum[i] = static_cast<double>(v * (2.0L * k + 1 - n) + sum - 2 * prefix - v);
    prefix += v;
  }
  for (double s : p.row_sum) p.total += s;
  return p;
}

/// Fenwick tree over y-ranks holding the four running sums the pair term needs. Double suffices for
/// the O(1)-scaled values (long double only for the final accumulations, where terms cancel).
class Fenwick {
 public:
  using Sums = std::array<double, 4>;
  explicit Fenwick(int size) : tree_(size + 1, Sums{0, 0, 0, 0}) {}
  void add(int rank, const Sums& values) {
    for (; rank < static_cast<int>(tree_.size()); rank += rank & -rank)
      for (int c = 0; c < 4; ++c) tree_[rank][c] += values[c];
  }
  Sums prefix(int rank) const {
    Sums sum{0, 0, 0, 0};
    for (; rank > 0; rank -= rank & -rank)
      for (int c = 0; c < 4; ++c) sum[c] += tree_[rank][c];
    return sum;
  }

 private:
  std::vector<Sums> tree_;
};

/// V-statistic dCov^2_n(x, y) = S1/n^2 - 2 S2/n^3 + S3/n^4 with S1 = sum_ij a_ij b_ij.
long double distanceCovarianceSquared(const Prepared& x, const Prepared& y) {
  const long double n = static_cast<long double>(x.value.size());
  // Walking rows in x order, |x_j - x_i| = x_j - x_i for earlier i, and |y_j - y_i| = s (y_j - y_i) with
  // s = +1 when y_i <= y_j (ties add 0 whatever s is), so each row's sum over earlier rows needs only
  // sums of 1, y, x, xy over earlier rows split by y rank: the Fenwick tree gives those in O(log n).
  Fenwick below(y.rank_count);
  Fenwick::Sums all{0, 0, 0, 0};
  long double s1 = 0;
  for (int j : x.order) {
    const double xj = x.value[j], yj = y.value[j];
    const Fenwick::Sums le = below.prefix(y.rank[j]);
    Fenwick::Sums signed_sum;
    for (int c = 0; c < 4; ++c) signed_sum[c] = 2 * le[c] - all[c];
    // sum_i s (x_j - x_i)(y_j - y_i) = xj yj S[1] - xj S[y] - yj S[x] + S[xy]
    s1 += xj * yj * signed_sum[0] - xj * signed_sum[1] - yj * signed_sum[2] + signed_sum[3];
    const Fenwick::Sums row{1.0, yj, xj, xj * yj};
    below.add(y.rank[j], row);
    for (int c = 0; c < 4; ++c) all[c] += row[c];
  }
  s1 *= 2;  // both (i, j) and (j, i)
  long double s2 = 0;
  for (size_t i = 0; i < x.row_sum.size(); ++i) s2 += static_cast<long double>(x.row_sum[i]) * y.row_sum[i];
  const long double s3 = x.total * y.total;
  return s1 / (n * n) - 2 * s2 / (n * n * n) + s3 / (n * n * n * n);
}

double correlation(const Prepared& x, const Prepared& y, long double var_x, long double var_y) {
  if (var_x <= 0 || var_y <= 0) return 0.0;
  const long double dcor2 = distanceCovarianceSquared(x, y) / std::sqrt(var_x * var_y);
  return std::sqrt(static_cast<double>(std::max<long double>(dcor2, 0)));
}

}  // namespace

double distanceCorrelation(const VectorD& x, const VectorD& y) {
  if (x.size() != y.size()) throw Error("distance correlation: variables have different lengths");
  if (x.size() < 2) throw Error("distance correlation: needs at least 2 samples");
  const Prepared px = prepare(x), py = prepare(y);
  return correlation(px, py, distanceCovarianceSquared(px, px), distanceCovarianceSquared(py, py));
}

MatrixD distanceCorrelationMatrix(const MatrixF& data) {
  if (data.rows() < 2) throw Error("distance correlation: needs at least 2 rows");
  if (!data.allFinite()) throw Error("distance correlation: data holds NaN or inf");
  const Eigen::Index c = data.cols();
  std::vector<Prepared> columns;
  std::vector<long double> variance;
  for (Eigen::Index j = 0; j < c; ++j) {
    columns.push_back(prepare(data.col(j).cast<double>()));
    variance.push_back(distanceCovarianceSquared(columns.back(), columns.back()));
  }
  MatrixD result = MatrixD::Zero(c, c);
  for (Eigen::Index a = 0; a < c; ++a)
    for (Eigen::Index b = a; b < c; ++b)
      result(a, b) = result(b, a) =
          a == b ? (variance[a] > 0 ? 1.0 : 0.0) : correlation(columns[a], columns[b], variance[a], variance[b]);
  return result;
}

}  // namespace corimp
