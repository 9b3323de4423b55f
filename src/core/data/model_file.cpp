#include "corimp/data/model_file.h"

#include <sstream>

#include "corimp/data/atomic_file.h"
#include "corimp/data/error.h"
#include "corimp/data/read_watchdog.h"
#include "hdf5_util.h"

namespace corimp {

const MatrixF& ModelState::array(const std::string& name) const {
  const auto it = arrays.find(name);
  if (it == arrays.end()) throw Error("model: missing array '" + name + "'");
  return it->second;
}

const std::string& ModelState::attribute(const std::string& name) const {
  const auto it = attributes.find(name);
  if (it == attributes.end()) throw Error("model: missing attribute '" + name + "'");
  return it->second;
}

std::string ModelState::attributeOr(const std::string& name, const std::string& fallback) const {
  const auto it = attributes.find(name);
  return it == attributes.end() ? fallback : it->second;
}

double ModelState::number(const std::string& name) const {
  const std::string& text = attribute(name);
  try {
    std::size_t used = 0;
    const double value = std::stod(text, &used);
    if (used == text.size()) return value;
  } catch (const std::exception&) {
  }
  throw Error("model: attribute '" + name + "' is '" + text + "', expected a number");
}

void ModelState::setNumber(const std::string& name, double value) {
  std::ostringstream text;
  text.precision(17);  // round-trips through the model file exactly
  text << value;
  attributes[name] = text.str();
}

void writeModelFile(const std::string& path, const ModelState& state) {
  hdf5::quietErrors();
  AtomicFile output(path);
  const auto failed = [&](const H5::Exception& e) {
    return Error(path + ": cannot write model (" + e.getDetailMsg() + ")");
  };
  // Outside the try, so a failed write (a full disk) can abandon them before they are closed.
  H5::H5File file = [&] {
    try {
      return H5::H5File(output.tempPath(), H5F_ACC_TRUNC);
    } catch (const H5::Exception& e) {
      throw failed(e);
    }
  }();
  H5::DataSet dataset;
  try {
    for (const auto& [name, values] : state.arrays) {
      hdf5::createParents(file, name);
      const hsize_t dims[2] = {static_cast<hsize_t>(values.rows()), static_cast<hsize_t>(values.cols())};
      dataset =
          file.createDataSet(name, H5::PredType::IEEE_F32LE, H5::DataSpace(2, dims), hdf5::untimedDatasetProperties());
      if (values.size() > 0) dataset.write(values.data(), H5::PredType::NATIVE_FLOAT);
      dataset.close();
    }
    H5::Group root = file.openGroup("/");
    for (const auto& [name, value] : state.attributes)
      hdf5::writeStringAttribute(root, name, value, hdf5::StringStorage::Fixed);
    root.close();
    file.close();
  } catch (const H5::Exception& e) {
    hdf5::abandon(file);
    throw failed(e);
  }
  output.commit();
}

ModelState readModelFile(const std::string& path) {
  const ReadWatchdog watchdog(path);  // a corrupted file (older models' string attributes) can hang libhdf5
  const H5::H5File file = hdf5::openForReading(path);
  ModelState state;
  try {
    const H5::Group root = file.openGroup("/");
    for (int i = 0; i < root.getNumAttrs(); ++i) {
      const H5::Attribute attribute = root.openAttribute(static_cast<unsigned>(i));
      state.attributes[attribute.getName()] = hdf5::readStringAttribute(attribute);
    }
    // Visit every dataset, depth first, keeping the slash-separated path as its name.
    std::vector<std::string> names;
    H5Ovisit(
        file.getId(), H5_INDEX_NAME, H5_ITER_NATIVE,
        [](hid_t, const char* name, const H5O_info_t* info, void* out) -> herr_t {
          if (info->type == H5O_TYPE_DATASET) static_cast<std::vector<std::string>*>(out)->push_back(name);
          return 0;
        },
        &names);
    for (const std::string& name : names) {
      state.arrays[name] = hdf5::readFloatMatrix(file, name, path);
      // No model we write holds NaN or inf; one that does would repair or act with NaN.
      if (!state.arrays[name].allFinite()) throw Error(path + ": array '" + name + "' holds NaN or inf");
    }
  } catch (const H5::Exception& e) {
    throw Error(path + ": cannot read model (" + e.getDetailMsg() + ")");
  }
  return state;
}

}  // namespace corimp
