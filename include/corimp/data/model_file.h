#pragma once
// Trained models (imputers, policies) are stored as HDF5 files of named float arrays plus string
// attributes, so the offline tools, the live node and h5py all read the same file.

#include <map>
#include <string>

#include "corimp/data/matrix.h"

namespace corimp {

/// \brief The serialisable state of a model: named 2-D float arrays and string attributes.
struct ModelState {
  std::map<std::string, MatrixF> arrays;          ///< e.g. "layer0/weight" -> out x in
  std::map<std::string, std::string> attributes;  ///< e.g. "method" -> "corimp"

  /// The array called `name`; throws Error naming `name` if it is absent.
  const MatrixF& array(const std::string& name) const;
  /// The attribute called `name`; throws Error naming `name` if it is absent.
  const std::string& attribute(const std::string& name) const;
  /// The attribute called `name`, or `fallback` if it is absent (one the file may or may not record).
  std::string attributeOr(const std::string& name, const std::string& fallback) const;
  /// The attribute `name` parsed as a number; throws Error naming it if absent or not a number.
  double number(const std::string& name) const;
  /// Stores `value` as text that reads back to the same double.
  void setNumber(const std::string& name, double value);
};

/// Writes `state` atomically (temp file + rename): arrays as datasets (paths may contain '/'),
/// attributes on the root group.
void writeModelFile(const std::string& path, const ModelState& state);

/// Reads a file written by writeModelFile; throws Error naming the file on any problem, a NaN or inf in an
/// array included.
ModelState readModelFile(const std::string& path);

}  // namespace corimp
