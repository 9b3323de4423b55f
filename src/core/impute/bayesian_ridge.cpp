#include "corimp/impute/bayesian_ridge.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <limits>

#include "corimp/data/error.h"

namespace corimp {

LinearMoments LinearMoments::fromSamples(const Eigen::MatrixXd& x, const VectorD& y) {
  if (x.rows() != y.size()) {
    throw Error("LinearMoments: " + std::to_string(x.rows()) + " input rows but " + std::to_string(y.size()) +
                " targets");
  }
  if (x.rows() == 0) throw Error("LinearMoments: no samples");
  LinearMoments moments;
  moments.count = static_cast<double>(x.rows());
  moments.x_mean = x.colwise().mean().transpose();
  moments.y_mean = y.mean();
  const Eigen::MatrixXd xc = x.rowwise() - moments.x_mean.transpose();
  const VectorD yc = y.array() - moments.y_mean;
  moments.xx = xc.transpose() * xc;
  moments.xy = xc.transpose() * yc;
  moments.yy = yc.squaredNorm();
  return moments;
}

void BayesianRidge::fit(const LinearMoments& moments) {
  if (moments.count < 1.0) throw Error("BayesianRidge: no training samples");
  const Eigen::Index p = moments.xx.rows();
  const double n = moments.count;
  const double eps = std::numeric_limits<double>::epsilon();

  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(moments.xx);
  const Eigen::MatrixXd& v = eigen.eigenvectors();
  VectorD eigen_vals = eigen.eigenvalues().cwiseMax(0.0);
  // Eigenvalues at rounding level belong to the null space; sklearn's thin SVD would report them as
  // exact zeros (or not at all when n < p), and zeros add nothing to gamma.
  const double null_level = p > 0 ? eigen_vals.maxCoeff() * static_cast<double>(p) * eps : 0.0;
  const Eigen::Array<bool, Eigen::Dynamic, 1> in_range = eigen_vals.array() > null_level;
  eigen_vals = in_range.select(eigen_vals, 0.0);
  const VectorD xty_proj = v.transpose() * moments.xy;  // V^T X^T y = S U^T y

  // Residual of the unregularised fit, ||y - U U^T y||^2; the ridge residual adds one term per direction.
  double ols_rss = moments.yy;
  for (Eigen::Index i = 0; i < p; ++i) {
    if (in_range[i]) ols_rss -= xty_proj[i] * xty_proj[i] / eigen_vals[i];
  }
  ols_rss = std::max(ols_rss, 0.0);

  // Posterior mean coef = V diag(1 / (S^2 + lambda/alpha)) V^T X^T y and its residual sum of squares
  // sum (y - X coef)^2 (sklearn's `rmse_`), written through the decomposition.
  const auto posterior_mean = [&](double alpha, double lambda, VectorD& coef) {
    const double ratio = lambda / alpha;
    const VectorD weights = xty_proj.array() / (eigen_vals.array() + ratio);
    coef = v * weights;
    double rss = ols_rss;
    for (Eigen::Index i = 0; i < p; ++i) {
      if (!in_range[i]) continue;
      const double shrink = ratio / (eigen_vals[i] + ratio);
      rss += xty_proj[i] * xty_proj[i] / eigen_vals[i] * shrink * shrink;
    }
    return rss;
  };

  double alpha = 1.0 / (moments.yy / n + eps);
  double lambda = 1.0;
  VectorD coef;
  VectorD coef_old;
  int iteration = 0;
  for (; iteration < options_.max_iter; ++iteration) {
    const double rss = posterior_mean(alpha, lambda, coef);
    const double gamma = (alpha * eigen_vals.array() / (lambda + alpha * eigen_vals.array())).sum();
    lambda = (gamma + 2.0 * options_.lambda_1) / (coef.squaredNorm() + 2.0 * options_.lambda_2);
    alpha = (n - gamma + 2.0 * options_.alpha_1) / (rss + 2.0 * options_.alpha_2);
    if (iteration != 0 && (coef_old - coef).lpNorm<1>() < options_.tol) break;
    coef_old = coef;
  }
  iterations_ = std::min(iteration + 1, options_.max_iter);
  alpha_ = alpha;
  lambda_ = lambda;
  posterior_mean(alpha, lambda, coef_);
  intercept_ = moments.y_mean - moments.x_mean.dot(coef_);
}

}  // namespace corimp
