#pragma once
// scikit-learn's BayesianRidge (1.2, default settings) fitted from sufficient statistics, so that a
// regression over a million rows costs one pass to accumulate a p x p Gram matrix and then only
// p x p work — MICE refits it for every feature in every round.

#include "corimp/data/matrix.h"

namespace corimp {

/// \brief What a least-squares fit needs from the samples: count, means, centred cross products.
struct LinearMoments {
  double count = 0.0;
  VectorD x_mean;  ///< per input feature
  double y_mean = 0.0;
  Eigen::MatrixXd xx;  ///< sum over samples of (x - x_mean)(x - x_mean)^T
  VectorD xy;          ///< sum of (x - x_mean)(y - y_mean)
  double yy = 0.0;     ///< sum of (y - y_mean)^2

  /// Moments of the rows of `x` (n x p) with targets `y` (n).
  static LinearMoments fromSamples(const Eigen::MatrixXd& x, const VectorD& y);
};

/// \brief Settings of BayesianRidge; the defaults are scikit-learn's.
struct BayesianRidgeOptions {
  int max_iter = 300;     ///< evidence-maximisation rounds (sklearn 1.2 `n_iter`)
  double tol = 1e-3;      ///< stop when sum |coef change| < tol
  double alpha_1 = 1e-6;  ///< Gamma prior on the noise precision alpha: shape, rate
  double alpha_2 = 1e-6;
  double lambda_1 = 1e-6;  ///< Gamma prior on the weight precision lambda: shape, rate
  double lambda_2 = 1e-6;
};

/// \brief Bayesian ridge regression with intercept, alpha and lambda chosen by evidence maximisation
/// (MacKay 1992), following sklearn.linear_model.BayesianRidge.fit step for step.
///
/// sklearn takes the SVD of the centred design X = U S V^T; the eigendecomposition of X^T X = V S^2 V^T
/// gives the same V and S^2, and every quantity of the iteration (posterior mean, residual sum of
/// squares, effective number of parameters) can be written with V, S^2 and X^T y alone.
class BayesianRidge {
 public:
  explicit BayesianRidge(BayesianRidgeOptions options = {}) : options_(options) {}

  /// Fits from the moments of the training samples; needs count >= 1.
  void fit(const LinearMoments& moments);

  /// x . coef + intercept for the inputs at `x` (coef().size() values).
  double predict(const double* x) const { return intercept_ + coef_.dot(Eigen::Map<const VectorD>(x, coef_.size())); }

  const VectorD& coef() const { return coef_; }
  double intercept() const { return intercept_; }
  double alpha() const { return alpha_; }    ///< fitted noise precision
  double lambda() const { return lambda_; }  ///< fitted weight precision
  int iterations() const { return iterations_; }

 private:
  BayesianRidgeOptions options_;
  VectorD coef_;
  double intercept_ = 0.0;
  double alpha_ = 0.0;
  double lambda_ = 0.0;
  int iterations_ = 0;
};

}  // namespace corimp
