#include "corimp/ros/param_reader.h"

#include <sstream>

#include "corimp/data/error.h"
#include "corimp/data/text.h"

namespace corimp {
namespace {

template <typename T>
std::string text(const T& value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

template <typename T>
std::string text(const std::vector<T>& values) {
  std::vector<std::string> items;
  for (const T& value : values) items.push_back(text(value));
  return "[" + joined(items) + "]";
}

}  // namespace

ParamReader::ParamReader(ros::NodeHandle pnh) : pnh_(pnh), ns_(pnh.getNamespace()) {}

template <typename T>
void ParamReader::readTyped(const std::string& name, T& value, const char* type) {
  known_.insert(name);
  if (pnh_.hasParam(name) && !pnh_.getParam(name, value))
    throw Error("param '" + name + "' is not " + type);
  summary_ += (summary_.empty() ? "" : " ") + name + "=" + text(value);
}

void ParamReader::read(const std::string& name, std::string& value) { readTyped(name, value, "a string"); }
void ParamReader::read(const std::string& name, bool& value) { readTyped(name, value, "true or false"); }
void ParamReader::read(const std::string& name, int& value) { readTyped(name, value, "an integer"); }
void ParamReader::read(const std::string& name, float& value) { readTyped(name, value, "a number"); }
void ParamReader::read(const std::string& name, double& value) { readTyped(name, value, "a number"); }
void ParamReader::read(const std::string& name, std::vector<int>& value) {
  readTyped(name, value, "a list of integers");
}
void ParamReader::read(const std::string& name, std::vector<std::string>& value) {
  readTyped(name, value, "a list of strings");
}

// The parameter server holds 32-bit integers (XML-RPC), enough for every count and seed here.
void ParamReader::read(const std::string& name, std::int64_t& value) {
  int narrow = static_cast<int>(value);
  read(name, narrow);
  if (narrow < 0) throw Error("param '" + name + "' must not be negative, got " + std::to_string(narrow));
  value = narrow;
}

void ParamReader::read(const std::string& name, std::uint64_t& value) {
  std::int64_t wide = static_cast<std::int64_t>(value);
  read(name, wide);
  value = static_cast<std::uint64_t>(wide);
}

void ParamReader::rejectUnknown() const {
  std::vector<std::string> names;
  ros::param::getParamNames(names);
  const std::string prefix = ns_ + "/";
  for (const std::string& name : names) {
    if (name.compare(0, prefix.size(), prefix) != 0) continue;
    const std::string key = name.substr(prefix.size());
    if (known_.count(key) == 0) throw Error("param '" + key + "' is not a setting of this node (a typo?)");
  }
}

}  // namespace corimp
