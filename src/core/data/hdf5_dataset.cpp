#include "corimp/data/hdf5_dataset.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>

#include "corimp/data/atomic_file.h"
#include "corimp/data/error.h"
#include "corimp/data/read_watchdog.h"
#include "action_mask_rules.h"
#include "corimp/data/minari_dataset.h"
#include "hdf5_util.h"

namespace corimp {

const std::vector<std::string>& missingAsNames() {
  static const std::vector<std::string> names = {"none", "nan", "zero"};
  return names;
}

MissingAs parseMissingAs(const std::string& text, const std::string& what) {
  if (text == "none") return MissingAs::None;
  if (text == "nan") return MissingAs::Nan;
  if (text == "zero") return MissingAs::Zero;
  throw Error(what + ": '" + text + "' is not one of nan, zero, none");
}

bool holdsImputedValues(const Metadata& metadata) { return metadata.count("imputed_by") > 0; }

// ---------------------------------------------------------------------------------------------
// Reading

namespace {

MatrixF readTable(const H5::H5File& file, const std::string& key, const std::string& path) {
  if (hdf5::shape(file, key, path).size() != 2) throw Error(path + ": '" + key + "' must be 2-D (N x dim)");
  return hdf5::readFloatMatrix(file, key, path);
}

MatrixF deriveNextObservations(const MatrixF& observations, const FlagVector& timeouts) {
  MatrixF next = observations;
  const Eigen::Index n = observations.rows();
  for (Eigen::Index i = 0; i + 1 < n; ++i)
    if (!timeouts[i]) next.row(i) = observations.row(i + 1);
  return next;
}

Metadata readMetadata(const H5::H5File& file) {
  Metadata metadata;
  if (!hdf5::exists(file, "metadata")) return metadata;
  const H5::Group group = file.openGroup("metadata");
  for (int i = 0; i < group.getNumAttrs(); ++i) {
    const H5::Attribute attribute = group.openAttribute(static_cast<unsigned>(i));
    metadata[attribute.getName()] = hdf5::readStringAttribute(attribute);
  }
  // D4RL stores some provenance as scalar string datasets (metadata/algorithm); keep those too.
  for (hsize_t i = 0; i < group.getNumObjs(); ++i) {
    const std::string name = group.getObjnameByIdx(i);
    if (group.getObjTypeByIdx(i) != H5G_DATASET) continue;
    const H5::DataSet dataset = group.openDataSet(name);
    if (dataset.getTypeClass() != H5T_STRING || dataset.getSpace().getSimpleExtentNpoints() != 1) continue;
    std::string value;
    dataset.read(value, dataset.getStrType());
    metadata[name] = value;
  }
  return metadata;
}

}  // namespace

Transitions readDataset(const std::string& path, MissingAs missing_as, DatasetReadReport* report) {
  if (std::filesystem::is_directory(path)) return readMinariDataset(path, missing_as, report);
  const ReadWatchdog watchdog(path);  // metadata strings live in the global heap, where a corrupted file hangs
  const H5::H5File file = hdf5::openForReading(path);
  DatasetReadReport found;
  Transitions data;
  try {
    data.observations = readTable(file, "observations", path);
    data.actions = readTable(file, "actions", path);
    const MatrixF rewards = hdf5::readFloatMatrix(file, "rewards", path);
    if (rewards.cols() != 1) throw Error(path + ": 'rewards' must have shape (N,) or (N, 1)");
    data.rewards = rewards.col(0);
    data.terminals = hdf5::readFlags(file, "terminals", path);
    const Eigen::Index n = data.observations.rows();
    found.had_timeouts = hdf5::exists(file, "timeouts");
    data.timeouts = found.had_timeouts ? hdf5::readFlags(file, "timeouts", path) : FlagVector::Zero(n);
    // Row counts first (in D4RL's key order): deriving next_observations indexes timeouts by row.
    const std::pair<const char*, Eigen::Index> counts[] = {{"actions", data.actions.rows()},
                                                           {"rewards", data.rewards.rows()},
                                                           {"terminals", data.terminals.rows()},
                                                           {"timeouts", data.timeouts.rows()}};
    for (const auto& [key, rows] : counts)
      if (rows != n)
        throw Error(path + ": '" + key + "' has " + std::to_string(rows) + " rows, 'observations' has " +
                    std::to_string(n));

    found.derived_next_observations = !hdf5::exists(file, "next_observations");
    data.next_observations = found.derived_next_observations ? deriveNextObservations(data.observations, data.timeouts)
                                                             : readTable(file, "next_observations", path);

    data.metadata = readMetadata(file);
    found.had_mask = hdf5::exists(file, "action_mask");
    if (found.had_mask) data.action_mask = hdf5::readMask(file, "action_mask", path);
    settleActionMask(data, found.had_mask, missing_as, path);
    if (hdf5::exists(file, "infos/qpos")) data.qpos = readTable(file, "infos/qpos", path);
    if (hdf5::exists(file, "infos/qvel")) data.qvel = readTable(file, "infos/qvel", path);
    if (hdf5::exists(file, "action_std")) data.action_std = readTable(file, "action_std", path);
  } catch (const H5::Exception& e) {
    throw Error(path + ": cannot read dataset (" + e.getDetailMsg() + ")");
  }
  data.validate(path);
  if (report) *report = found;
  return data;
}

// ---------------------------------------------------------------------------------------------
// Writing

namespace {

/// One growing dataset of the file: rows x cols of `file_type`, extended by every block written.
struct Column {
  H5::DataSet dataset;
  hsize_t cols = 1;
  bool two_d = true;
  H5::DataType memory_type;

  void write(const void* data, hsize_t first_row, hsize_t rows) {
    const hsize_t new_dims[2] = {first_row + rows, cols};
    dataset.extend(new_dims);
    H5::DataSpace file_space = dataset.getSpace();
    const hsize_t offset[2] = {first_row, 0};
    const hsize_t count[2] = {rows, cols};
    file_space.selectHyperslab(H5S_SELECT_SET, count, offset);
    const H5::DataSpace memory_space(two_d ? 2 : 1, count);
    dataset.write(data, memory_type, memory_space, file_space);
  }
};

/// Rows per chunk, the same for every column so that each write covers whole chunks of all of them:
/// about 512 KiB of the widest column, below HDF5's 1 MiB default chunk cache.
hsize_t autoChunkRows(hsize_t widest_cols) {
  const hsize_t rows = (1u << 19) / (widest_cols * sizeof(float));
  return std::clamp<hsize_t>(rows, 1024, 1u << 16);
}

}  // namespace

class DatasetWriter::Impl {
 public:
  Impl(const std::string& path, Eigen::Index state_dim, Eigen::Index action_dim, DatasetWriteOptions options,
       Eigen::Index qpos_dim, Eigen::Index qvel_dim)
      : path_(path), output_(path), options_(options) {
    hdf5::quietErrors();
    if (state_dim <= 0 || action_dim <= 0) throw Error(path + ": state and action dims must be positive");
    const Eigen::Index widest = std::max({state_dim, action_dim, qpos_dim, qvel_dim});
    chunkRows_ = options_.chunk_rows > 0 ? options_.chunk_rows : autoChunkRows(widest);
    try {
      file_ = H5::H5File(output_.tempPath(), H5F_ACC_TRUNC);
      observations_ = makeColumn("observations", state_dim, H5::PredType::IEEE_F32LE, H5::PredType::NATIVE_FLOAT);
      actions_ = makeColumn("actions", action_dim, H5::PredType::IEEE_F32LE, H5::PredType::NATIVE_FLOAT);
      rewards_ = makeColumn("rewards", 0, H5::PredType::IEEE_F32LE, H5::PredType::NATIVE_FLOAT);
      terminals_ = makeColumn("terminals", 0, hdf5::boolType(), hdf5::boolType());
      timeouts_ = makeColumn("timeouts", 0, hdf5::boolType(), hdf5::boolType());
      nextObservations_ =
          makeColumn("next_observations", state_dim, H5::PredType::IEEE_F32LE, H5::PredType::NATIVE_FLOAT);
      actionMask_ = makeColumn("action_mask", action_dim, H5::PredType::STD_U8LE, H5::PredType::NATIVE_UINT8);
      if (qpos_dim > 0) {
        hdf5::createGroup(file_, "infos");
        qpos_ = makeColumn("infos/qpos", qpos_dim, H5::PredType::IEEE_F32LE, H5::PredType::NATIVE_FLOAT);
      }
      if (qvel_dim > 0) {
        if (!hdf5::exists(file_, "infos")) hdf5::createGroup(file_, "infos");
        qvel_ = makeColumn("infos/qvel", qvel_dim, H5::PredType::IEEE_F32LE, H5::PredType::NATIVE_FLOAT);
      }
      if (options_.action_std)
        actionStd_ = makeColumn("action_std", action_dim, H5::PredType::IEEE_F32LE, H5::PredType::NATIVE_FLOAT);
    } catch (const H5::Exception& e) {
      throw Error(path + ": cannot create dataset file (" + e.getDetailMsg() + ")");
    }
    pending_ = emptyTransitions(static_cast<Eigen::Index>(chunkRows_),
                                {state_dim, action_dim, qpos_dim, qvel_dim, options_.action_std});
  }

  void append(const Transitions& rows) {
    if (finished_) throw Error(path_ + ": append after finish");
    checkWidths(rows);
    rows.validate(path_ + " (appended rows)");
    const Eigen::Index n = rows.rows();
    Eigen::Index offset = 0;
    while (offset < n) {
      const Eigen::Index whole = (n - offset) / chunkRows_ * chunkRows_;
      if (pendingRows_ == 0 && whole > 0) {  // aligned: write straight from the caller's arrays
        writeBlock(rows, offset, whole);
        offset += whole;
        continue;
      }
      const Eigen::Index take = std::min<Eigen::Index>(chunkRows_ - pendingRows_, n - offset);
      copyTransitionRows(rows, offset, take, pending_, pendingRows_);
      pendingRows_ += take;
      offset += take;
      if (pendingRows_ == static_cast<Eigen::Index>(chunkRows_)) flushPending();
    }
  }

  Eigen::Index rows() const { return written_ + pendingRows_; }

  void finish(const Metadata& metadata) {
    if (finished_) throw Error(path_ + ": finish called twice");
    try {
      flushPending();
      H5::Group group = hdf5::createGroup(file_, "metadata");
      for (const auto& [key, value] : metadata)
        hdf5::writeStringAttribute(group, key, value, hdf5::StringStorage::Variable);
      group.close();
      // HDF5 keeps a file open (and unflushed) while any of its datasets is: close them all first, so
      // the file is complete on disk before the rename shows it to readers.
      for (Column* column : {&observations_, &actions_, &rewards_, &terminals_, &timeouts_, &nextObservations_,
                             &actionMask_, &qpos_, &qvel_, &actionStd_}) {
        column->dataset.close();
      }
      file_.close();
    } catch (const H5::Exception& e) {
      hdf5::abandon(file_);
      throw Error(path_ + ": cannot write dataset file (" + e.getDetailMsg() + ")");
    }
    output_.commit();
    finished_ = true;
  }

 private:
  Column makeColumn(const std::string& key, hsize_t cols, const H5::DataType& file_type,
                    const H5::DataType& memory_type) {
    Column column;
    column.two_d = cols > 0;
    column.cols = column.two_d ? cols : 1;
    const int rank = column.two_d ? 2 : 1;
    const hsize_t dims[2] = {0, column.cols};
    const hsize_t max_dims[2] = {H5S_UNLIMITED, column.cols};
    const hsize_t chunk[2] = {chunkRows_, column.cols};
    H5::DSetCreatPropList properties = hdf5::untimedDatasetProperties();
    properties.setChunk(rank, chunk);
    if (options_.gzip_level > 0) properties.setDeflate(options_.gzip_level);
    column.dataset = file_.createDataSet(key, file_type, H5::DataSpace(rank, dims, max_dims), properties);
    column.memory_type = memory_type;
    return column;
  }

  void checkWidths(const Transitions& rows) const {
    const auto wrong = [&](const std::string& key, Eigen::Index got, Eigen::Index want) {
      if (got != want)
        throw Error(path_ + ": appended '" + key + "' has width " + std::to_string(got) + ", the file has " +
                    std::to_string(want));
    };
    wrong("observations", rows.stateDim(), pending_.stateDim());
    wrong("actions", rows.actionDim(), pending_.actionDim());
    wrong("infos/qpos", rows.qpos.cols(), pending_.qpos.cols());
    wrong("infos/qvel", rows.qvel.cols(), pending_.qvel.cols());
    wrong("action_std", rows.action_std.cols(), pending_.action_std.cols());
  }

  void flushPending() {
    if (pendingRows_ == 0) return;
    writeBlock(pending_, 0, pendingRows_);
    pendingRows_ = 0;
  }

  void writeBlock(const Transitions& rows, Eigen::Index first, Eigen::Index count) {
    const hsize_t at = static_cast<hsize_t>(written_);
    const hsize_t n = static_cast<hsize_t>(count);
    try {
      // Missing actions are stored as 0.0 whatever the caller held there (the mask is the truth),
      // except in a repaired dataset, whose missing entries carry the imputer's estimates.
      MatrixF actions = rows.actions.middleRows(first, count);
      if (!options_.keep_imputed_values)
        actions = (rows.action_mask.middleRows(first, count).array() == 0).select(0.0f, actions);
      observations_.write(rows.observations.row(first).data(), at, n);
      actions_.write(actions.data(), at, n);
      rewards_.write(rows.rewards.data() + first, at, n);
      terminals_.write(rows.terminals.data() + first, at, n);
      timeouts_.write(rows.timeouts.data() + first, at, n);
      nextObservations_.write(rows.next_observations.row(first).data(), at, n);
      actionMask_.write(rows.action_mask.row(first).data(), at, n);
      if (rows.qpos.cols() > 0) qpos_.write(rows.qpos.row(first).data(), at, n);
      if (rows.qvel.cols() > 0) qvel_.write(rows.qvel.row(first).data(), at, n);
      if (rows.action_std.cols() > 0) {
        const MatrixF std = (rows.action_mask.middleRows(first, count).array() != 0)
                                .select(0.0f, rows.action_std.middleRows(first, count));
        actionStd_.write(std.data(), at, n);
      }
    } catch (const H5::Exception& e) {
      hdf5::abandon(file_);
      throw Error(path_ + ": cannot write rows (" + e.getDetailMsg() + ")");
    }
    written_ += count;
  }

  std::string path_;
  AtomicFile output_;
  DatasetWriteOptions options_;
  H5::H5File file_;
  Column observations_, actions_, rewards_, terminals_, timeouts_, nextObservations_, actionMask_, qpos_, qvel_,
      actionStd_;
  hsize_t chunkRows_ = 0;
  Transitions pending_;  ///< rows waiting to fill a chunk
  Eigen::Index pendingRows_ = 0;
  Eigen::Index written_ = 0;
  bool finished_ = false;
};

DatasetWriter::DatasetWriter(const std::string& path, Eigen::Index state_dim, Eigen::Index action_dim,
                             DatasetWriteOptions options, Eigen::Index qpos_dim, Eigen::Index qvel_dim)
    : impl_(std::make_unique<Impl>(path, state_dim, action_dim, options, qpos_dim, qvel_dim)) {}

DatasetWriter::~DatasetWriter() = default;

void DatasetWriter::append(const Transitions& rows) { impl_->append(rows); }

Eigen::Index DatasetWriter::rows() const { return impl_->rows(); }

void DatasetWriter::finish(const Metadata& metadata) { impl_->finish(metadata); }

void writeDataset(const std::string& path, const Transitions& data, DatasetWriteOptions options) {
  options.keep_imputed_values = holdsImputedValues(data.metadata);
  options.action_std = data.action_std.size() > 0;
  DatasetWriter writer(path, data.stateDim(), data.actionDim(), options, data.qpos.cols(), data.qvel.cols());
  writer.append(data);
  writer.finish(data.metadata);
}

}  // namespace corimp
