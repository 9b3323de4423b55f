#pragma once
// Private to impute/: a learned imputer's settings and training report as model-file attributes. Each
// such imputer lists the fields its file keeps once (its forEachSavedSetting), and save() and load()
// both walk that list with these two functions, so no setting can be saved without being loaded.

#include <cstdint>
#include <string>
#include <type_traits>

#include "corimp/data/error.h"
#include "corimp/data/model_file.h"

namespace corimp {

/// Writes `value` as attribute `name`: an integer as its digits, a bool as "true" / "false", a float
/// or double through ModelState::setNumber (text that reads back to the same double).
template <class T>
void saveSetting(ModelState& state, const std::string& name, const T& value) {
  if constexpr (std::is_same_v<T, bool>) {
    state.attributes[name] = value ? "true" : "false";
  } else if constexpr (std::is_integral_v<T>) {
    state.attributes[name] = std::to_string(value);
  } else {
    static_assert(std::is_floating_point_v<T>, "a saved setting is a bool, an integer or a float");
    state.setNumber(name, value);
  }
}

/// Reads attribute `name` written by saveSetting back into `value`; throws Error if it is absent or not
/// a number. A std::uint64_t (a seed) must be plain digits, since a double cannot hold every one; the
/// Error then names `owner` (the imputer).
template <class T>
void loadSetting(const ModelState& state, const std::string& name, T& value, const std::string& owner) {
  if constexpr (std::is_same_v<T, bool>) {
    value = state.attribute(name) == "true";
  } else if constexpr (std::is_same_v<T, std::uint64_t>) {
    const std::string& text = state.attribute(name);
    if (text.empty() || text.find_first_not_of("0123456789") != std::string::npos)
      throw Error(owner + ": model attribute '" + name + "' is '" + text + "', expected an unsigned integer");
    value = std::stoull(text);
  } else {
    static_assert(std::is_arithmetic_v<T>, "a saved setting is a bool, an integer or a float");
    value = static_cast<T>(state.number(name));
  }
}

/// Array `key` of a model file that must be one row of `size` values (all positive if `positive`, as a std); throws
/// Error naming `owner` before any element is touched (a corrupted file's array can have any shape, 0 rows too).
inline RowVectorF loadRow(const ModelState& state, const std::string& key, Eigen::Index size, bool positive,
                          const std::string& owner) {
  const MatrixF& values = state.array(key);
  if (values.rows() != 1 || values.cols() != size || (positive && (values.array() <= 0).any()))
    throw Error(owner + ": model array '" + key + "' must be one row of " + std::to_string(size) + " values" +
                (positive ? " (positive)" : ""));
  return RowVectorF(values.row(0));
}

}  // namespace corimp
