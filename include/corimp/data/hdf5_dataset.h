#pragma once
// D4RL-layout HDF5 files: `observations`, `actions`, `rewards`, `terminals`, `timeouts`,
// `next_observations`, optional `infos/qpos`, `infos/qvel`, plus corimp's `action_mask`, optional
// `action_std` (a repaired entry's standard deviation) and the attributes of the `metadata` group. Files load in h5py
// exactly like D4RL's, and D4RL's load here.

#include <H5Cpp.h>

#include <memory>
#include <string>

#include "corimp/data/transitions.h"

namespace corimp {

/// \brief How to find missing actions in a file that has no `action_mask`.
enum class MissingAs {
  None,  ///< every entry is observed (a NaN is then an error)
  Nan,   ///< NaN entries are missing
  Zero,  ///< exact 0.0 entries are missing (the paper's convention)
};

/// "none", "nan", "zero": the names of MissingAs, as --missing-as and the missing_as params take them.
const std::vector<std::string>& missingAsNames();
/// Parses one of missingAsNames(); throws Error starting with `what` (the flag or param it came from) otherwise.
MissingAs parseMissingAs(const std::string& text, const std::string& what = "--missing-as");

/// True for a repaired dataset (metadata `imputed_by` set): its actions where the mask is 0 hold the
/// imputer's estimates. Otherwise they hold 0.0, and reading and writing enforce it.
bool holdsImputedValues(const Metadata& metadata);

/// \brief What readDataset found out about the file beyond its arrays.
struct DatasetReadReport {
  bool had_mask = false;                   ///< the file carries `action_mask`
  bool derived_next_observations = false;  ///< built from observations[i+1] (D4RL qlearning_dataset)
  bool had_timeouts = false;
};

/// Reads a D4RL-layout file and validates it (shapes agree, no NaN in observations or rewards). A directory
/// is read as a Minari dataset (readMinariDataset, corimp/data/minari_dataset.h), so every tool takes both.
/// Without `action_mask`, `missing_as` decides the mask; missing entries are returned as 0.0.
/// Without `next_observations`, row i gets observations[i+1] except at timeouts and the last row,
/// whose next state is unknown (they keep observations[i]; D4RL drops those transitions).
Transitions readDataset(const std::string& path, MissingAs missing_as = MissingAs::None,
                        DatasetReadReport* report = nullptr);

/// \brief Storage options of the writer.
struct DatasetWriteOptions {
  int gzip_level = 0;                ///< 0 = no compression, 1..9 = gzip level (D4RL used gzip)
  hsize_t chunk_rows = 0;            ///< rows per HDF5 chunk; 0 = about 1 MiB per chunk
  bool keep_imputed_values = false;  ///< write actions where the mask is 0 as given (a repaired dataset)
  bool action_std = false;           ///< write an `action_std` column (0 where the mask is 1, whatever is given)
};

/// \brief Writes a D4RL-layout file of unknown length by appending rows; the file appears only on finish().
///
/// Rows are buffered to whole chunks, so appending one step at a time costs no HDF5 call per row.
/// If the writer is destroyed before finish(), the temporary file is removed and nothing is left.
class DatasetWriter {
 public:
  /// `qpos_dim` / `qvel_dim` = 0 writes no `infos/*`.
  DatasetWriter(const std::string& path, Eigen::Index state_dim, Eigen::Index action_dim,
                DatasetWriteOptions options = {}, Eigen::Index qpos_dim = 0, Eigen::Index qvel_dim = 0);
  ~DatasetWriter();
  DatasetWriter(const DatasetWriter&) = delete;
  DatasetWriter& operator=(const DatasetWriter&) = delete;

  /// Appends all rows of `rows` (widths must match; validated, so NaN is refused).
  void append(const Transitions& rows);
  /// rows appended so far
  Eigen::Index rows() const;
  /// Writes `metadata` as attributes of the `metadata` group and moves the file into place.
  void finish(const Metadata& metadata);

 private:
  class Impl;
  std::unique_ptr<Impl> impl_;
};

/// Writes a whole dataset in one go (the same code path as DatasetWriter); keep_imputed_values is
/// taken from holdsImputedValues(data.metadata), action_std from whether data has one.
void writeDataset(const std::string& path, const Transitions& data, DatasetWriteOptions options = {});

}  // namespace corimp
