#pragma once
// The one interface every action imputer implements, from Zero-fill to CORIMP.

#include <memory>
#include <string>

#include "corimp/data/matrix.h"
#include "corimp/data/model_file.h"

namespace corimp {

/// \brief Fills missing action entries (mask 0) from the observed ones, after learning from a dataset.
///
/// `context` carries per-row information an imputer may use (e.g. observations); it may have zero
/// columns. Observed entries always pass through bit-exact; the output never contains NaN.
class Imputer {
 public:
  virtual ~Imputer() = default;

  /// Method name as given on the command line: "zero", "mean", "mice", "knn", "corimp", ...
  virtual std::string name() const = 0;

  /// Learn from `actions` where `mask` is 1; missing entries of `actions` are ignored.
  virtual void fit(const MatrixF& actions, const ActionMask& mask, const MatrixF& context) = 0;

  /// Return `actions` with every entry where `mask` is 0 filled in.
  virtual MatrixF impute(const MatrixF& actions, const ActionMask& mask, const MatrixF& context) const = 0;

  /// The fitted parameters, with attribute "method" = name(), to be written by writeModelFile.
  virtual ModelState save() const = 0;

  /// Restore parameters written by save(); throws Error if they do not fit this imputer.
  virtual void load(const ModelState& state) = 0;
};

}  // namespace corimp
