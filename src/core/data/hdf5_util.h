#pragma once
// Private HDF5 helpers shared by the dataset and model-file code: every failure becomes a corimp::Error
// that names the file and the key, instead of HDF5's multi-line error stack.

#include <H5Cpp.h>

#include <string>
#include <vector>

#include "corimp/data/matrix.h"

namespace corimp::hdf5 {

/// Opens `path` read-only; throws Error for a missing file, a directory or a non-HDF5 file.
H5::H5File openForReading(const std::string& path);

/// True if the slash-separated `key` (e.g. "infos/qpos") names an object in `file`.
bool exists(const H5::H5File& file, const std::string& key);

/// Shape of dataset `key`; throws Error naming `source` and `key` if absent.
std::vector<hsize_t> shape(const H5::H5File& file, const std::string& key, const std::string& source);

/// Reads a 1-D or 2-D numeric dataset as float, shaped rows x cols (1-D reads as N x 1).
MatrixF readFloatMatrix(const H5::H5File& file, const std::string& key, const std::string& source);

/// Reads a 1-D (or N x 1) bool/integer dataset as 0/1 bytes; h5py bools are int8 enums.
FlagVector readFlags(const H5::H5File& file, const std::string& key, const std::string& source);

/// Reads a 2-D uint8 dataset.
ActionMask readMask(const H5::H5File& file, const std::string& key, const std::string& source);

/// h5py's representation of numpy bool: an enum over int8 with FALSE = 0 and TRUE = 1.
H5::EnumType boolType();

/// Creates the groups on the way to `key` (like h5py's create_dataset("a/b/c")).
void createParents(H5::H5File& file, const std::string& key);

/// Creates group `key` without modification times, so that the same content gives the same bytes.
H5::Group createGroup(H5::H5File& file, const std::string& key);

/// Dataset creation properties without modification times (see createGroup).
H5::DSetCreatPropList untimedDatasetProperties();

/// Writes a whole contiguous dataset `key` of shape `dims` (1-D or 2-D) from `data`, untimed (see createGroup).
void writeArray(H5::H5File& file, const std::string& key, const void* data, const std::vector<hsize_t>& dims,
                const H5::DataType& file_type, const H5::DataType& memory_type);

/// Writes / reads a scalar 64-bit integer attribute (what h5py writes for a Python int).
void writeInt64Attribute(H5::H5Object& object, const std::string& name, long long value);
long long readInt64Attribute(const H5::H5Object& object, const std::string& name, const std::string& source);

/// Where a string attribute's bytes live. Variable: the file's global heap, what h5py writes for a Python str
/// and reads back as str (dataset metadata, which researchers read with h5py). Fixed: in the attribute itself
/// (model files): a damaged global heap makes Debian's libhdf5 1.10 loop for good in H5HG_read.
enum class StringStorage { Variable, Fixed };

/// Writes / reads a UTF-8 string attribute; reading takes either storage (and numbers, as text).
void writeStringAttribute(H5::H5Object& object, const std::string& name, const std::string& value,
                          StringStorage storage);
std::string readStringAttribute(const H5::Attribute& attribute);

/// Silences HDF5's own error printing once per process; our messages replace it.
void quietErrors();

/// After a failed write (a full disk): points `file`'s descriptor at an anonymous memory file, so the flush
/// HDF5 does when it closes the file and its datasets succeeds and goes nowhere. Otherwise each close fails
/// again, the destructors print to stderr and the library crashes at exit on the file it could not close.
/// The caller removes the file's path (AtomicFile does).
void abandon(H5::H5File& file);

}  // namespace corimp::hdf5
