#include "hdf5_util.h"

#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <numeric>
#include <sstream>

#include "corimp/data/error.h"

namespace corimp::hdf5 {

namespace fs = std::filesystem;

void quietErrors() {
  static const bool silenced = [] {
    H5::Exception::dontPrint();
    return true;
  }();
  (void)silenced;
}

H5::H5File openForReading(const std::string& path) {
  quietErrors();
  if (!fs::exists(path)) throw Error(path + ": no such file");
  if (fs::is_directory(path)) throw Error(path + ": is a directory, expected an HDF5 file");
  if (H5::H5File::isHdf5(path) <= 0) throw Error(path + ": not an HDF5 file");
  try {
    return H5::H5File(path, H5F_ACC_RDONLY);
  } catch (const H5::Exception& e) {
    throw Error(path + ": cannot open HDF5 file (" + e.getDetailMsg() + ")");
  }
}

bool exists(const H5::H5File& file, const std::string& key) {
  // H5Lexists fails (rather than returning false) when an intermediate group is missing: walk the path.
  std::string prefix;
  std::stringstream parts(key);
  for (std::string part; std::getline(parts, part, '/');) {
    if (part.empty()) continue;
    prefix += (prefix.empty() ? "" : "/") + part;
    if (H5Lexists(file.getId(), prefix.c_str(), H5P_DEFAULT) <= 0) return false;
  }
  return !prefix.empty();
}

static H5::DataSet openDataset(const H5::H5File& file, const std::string& key, const std::string& source) {
  if (!exists(file, key)) throw Error(source + ": missing key '" + key + "'");
  try {
    return file.openDataSet(key);
  } catch (const H5::Exception&) {
    throw Error(source + ": '" + key + "' is not a dataset");
  }
}

std::vector<hsize_t> shape(const H5::H5File& file, const std::string& key, const std::string& source) {
  const H5::DataSpace space = openDataset(file, key, source).getSpace();
  std::vector<hsize_t> dims(space.getSimpleExtentNdims());
  space.getSimpleExtentDims(dims.data());
  return dims;
}

// Rows x cols of a dataset that must be 1-D, or 2-D; a 1-D dataset is a column.
static std::pair<hsize_t, hsize_t> matrixShape(const std::vector<hsize_t>& dims, const std::string& source,
                                               const std::string& key) {
  if (dims.size() == 1) return {dims[0], 1};
  if (dims.size() == 2) return {dims[0], dims[1]};
  throw Error(source + ": '" + key + "' has " + std::to_string(dims.size()) + " dimensions, expected 1 or 2");
}

// A corrupted (or hostile) header can claim any extent; it must not size an allocation. An array may claim
// at most 64 times the file's bytes plus 64 MiB in memory: our files and D4RL's gzip'd ones compress far
// less than that, except all-zero columns, which the slack covers up to millions of rows.
static void checkClaimedSize(const H5::H5File& file, const std::vector<hsize_t>& dims, std::size_t element_bytes,
                             const std::string& source, const std::string& key) {
  const long double claimed = std::accumulate(dims.begin(), dims.end(), static_cast<long double>(element_bytes),
                                              [](long double bytes, hsize_t n) { return bytes * n; });
  const long double cap = 64.0L * static_cast<long double>(file.getFileSize()) + 64.0L * (1 << 20);
  if (claimed > cap) {
    char mib[32];
    std::snprintf(mib, sizeof mib, "%.3g", static_cast<double>(claimed / (1 << 20)));
    throw Error(source + ": '" + key + "' claims " + mib + " MiB, more than the file can hold; it is corrupted");
  }
}

MatrixF readFloatMatrix(const H5::H5File& file, const std::string& key, const std::string& source) {
  const H5::DataSet dataset = openDataset(file, key, source);
  const H5T_class_t cls = dataset.getTypeClass();
  if (cls != H5T_FLOAT && cls != H5T_INTEGER) throw Error(source + ": '" + key + "' is not numeric, expected float32");
  const std::vector<hsize_t> dims = shape(file, key, source);
  checkClaimedSize(file, dims, sizeof(float), source, key);
  const auto [rows, cols] = matrixShape(dims, source, key);
  MatrixF values(rows, cols);
  if (values.size() > 0) dataset.read(values.data(), H5::PredType::NATIVE_FLOAT);
  return values;
}

FlagVector readFlags(const H5::H5File& file, const std::string& key, const std::string& source) {
  const H5::DataSet dataset = openDataset(file, key, source);
  const std::vector<hsize_t> dims = shape(file, key, source);
  checkClaimedSize(file, dims, 1, source, key);
  const auto [rows, cols] = matrixShape(dims, source, key);
  if (cols != 1)
    throw Error(source + ": '" + key + "' has shape (" + std::to_string(rows) + ", " + std::to_string(cols) +
                "), expected (N,)");
  FlagVector flags(rows);
  if (rows == 0) return flags;
  const H5::DataType type = dataset.getDataType();
  if (type.getClass() == H5T_ENUM && type.getSize() == 1) {
    // An enum does not convert to an integer type; read it with its own 1-byte type.
    dataset.read(flags.data(), type);
  } else if (type.getClass() == H5T_INTEGER || type.getClass() == H5T_FLOAT) {
    dataset.read(flags.data(), H5::PredType::NATIVE_UINT8);
  } else {
    throw Error(source + ": '" + key + "' is not boolean");
  }
  for (Eigen::Index i = 0; i < flags.size(); ++i) flags[i] = flags[i] != 0;
  return flags;
}

ActionMask readMask(const H5::H5File& file, const std::string& key, const std::string& source) {
  const H5::DataSet dataset = openDataset(file, key, source);
  const std::vector<hsize_t> dims = shape(file, key, source);
  if (dims.size() != 2) throw Error(source + ": '" + key + "' must be 2-D (N x A)");
  checkClaimedSize(file, dims, 1, source, key);
  const H5::DataType type = dataset.getDataType();
  ActionMask mask(dims[0], dims[1]);
  if (mask.size() == 0) return mask;
  if (type.getClass() == H5T_ENUM && type.getSize() == 1)
    dataset.read(mask.data(), type);
  else
    dataset.read(mask.data(), H5::PredType::NATIVE_UINT8);
  return mask;
}

H5::EnumType boolType() {
  H5::EnumType type(H5::PredType::NATIVE_INT8);
  std::int8_t no = 0, yes = 1;  // insert() takes void*
  type.insert("FALSE", &no);
  type.insert("TRUE", &yes);
  return type;
}

void createParents(H5::H5File& file, const std::string& key) {
  std::string prefix;
  std::stringstream parts(key);
  std::vector<std::string> names;
  for (std::string part; std::getline(parts, part, '/');)
    if (!part.empty()) names.push_back(part);
  for (size_t i = 0; i + 1 < names.size(); ++i) {
    prefix += (prefix.empty() ? "" : "/") + names[i];
    if (!exists(file, prefix)) createGroup(file, prefix);
  }
}

// HDF5 stamps every object with its creation time by default; regenerating a dataset from the same seed
// must give the same file, byte for byte.
H5::Group createGroup(H5::H5File& file, const std::string& key) {
  const hid_t properties = H5Pcreate(H5P_GROUP_CREATE);
  H5Pset_obj_track_times(properties, false);
  const hid_t group = H5Gcreate2(file.getId(), key.c_str(), H5P_DEFAULT, properties, H5P_DEFAULT);
  H5Pclose(properties);
  if (group < 0) throw H5::GroupIException("createGroup", "cannot create group " + key);
  H5::Group result(group);
  H5Gclose(group);  // H5::Group took its own reference
  return result;
}

H5::DSetCreatPropList untimedDatasetProperties() {
  H5::DSetCreatPropList properties;
  H5Pset_obj_track_times(properties.getId(), false);
  return properties;
}

void writeArray(H5::H5File& file, const std::string& key, const void* data, const std::vector<hsize_t>& dims,
                const H5::DataType& file_type, const H5::DataType& memory_type) {
  const H5::DataSpace space(static_cast<int>(dims.size()), dims.data());
  H5::DataSet dataset = file.createDataSet(key, file_type, space, untimedDatasetProperties());
  if (space.getSimpleExtentNpoints() > 0) dataset.write(data, memory_type);
}

void writeInt64Attribute(H5::H5Object& object, const std::string& name, long long value) {
  H5::Attribute attribute = object.createAttribute(name, H5::PredType::STD_I64LE, H5::DataSpace(H5S_SCALAR));
  attribute.write(H5::PredType::NATIVE_LLONG, &value);
}

long long readInt64Attribute(const H5::H5Object& object, const std::string& name, const std::string& source) {
  if (!object.attrExists(name)) throw Error(source + ": missing attribute '" + name + "'");
  const H5::Attribute attribute = object.openAttribute(name);
  if (attribute.getTypeClass() != H5T_INTEGER || attribute.getSpace().getSimpleExtentNpoints() != 1)
    throw Error(source + ": attribute '" + name + "' is not an integer");
  long long value = 0;
  attribute.read(H5::PredType::NATIVE_LLONG, &value);
  return value;
}

void writeStringAttribute(H5::H5Object& object, const std::string& name, const std::string& value,
                          StringStorage storage) {
  // A fixed-length string lives in the attribute itself; a variable-length one in the file's global heap.
  H5::StrType type(H5::PredType::C_S1,
                   storage == StringStorage::Fixed ? std::max<std::size_t>(1, value.size()) : H5T_VARIABLE);
  type.setCset(H5T_CSET_UTF8);
  if (storage == StringStorage::Fixed) type.setStrpad(H5T_STR_NULLPAD);
  H5::Attribute attribute = object.createAttribute(name, type, H5::DataSpace(H5S_SCALAR));
  attribute.write(type, value);
}

std::string readStringAttribute(const H5::Attribute& attribute) {
  const H5::DataType type = attribute.getDataType();
  if (type.getClass() == H5T_STRING) {
    std::string value;
    attribute.read(attribute.getStrType(), value);
    return value;
  }
  // Numeric attributes (h5py writes Python ints/floats natively) are shown as text.
  if (type.getClass() == H5T_INTEGER && attribute.getSpace().getSimpleExtentNpoints() == 1) {
    long long value = 0;
    attribute.read(H5::PredType::NATIVE_LLONG, &value);
    return std::to_string(value);
  }
  if (type.getClass() == H5T_FLOAT && attribute.getSpace().getSimpleExtentNpoints() == 1) {
    double value = 0;
    attribute.read(H5::PredType::NATIVE_DOUBLE, &value);
    std::ostringstream text;
    text.precision(17);
    text << value;
    return text.str();
  }
  return "<unsupported attribute type>";
}

void abandon(H5::H5File& file) {
  int* descriptor = nullptr;
  if (H5Fget_vfd_handle(file.getId(), H5P_DEFAULT, reinterpret_cast<void**>(&descriptor)) < 0 || !descriptor) return;
  const int memory = ::memfd_create("abandoned-hdf5", 0);
  if (memory < 0) return;
  ::dup2(memory, *descriptor);
  ::close(memory);
}

}  // namespace corimp::hdf5
