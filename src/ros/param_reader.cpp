#include "corimp/ros/param_reader.h"

#include <climits>
#include <cmath>
#include <sstream>

#include "corimp/data/error.h"
#include "corimp/data/text.h"

namespace corimp {
namespace {

using XmlRpc::XmlRpcValue;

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

// roscpp's conversions (param.cpp), which are what a node got when it read the server with pnh.getParam():
// a double given for an int is rounded (an element of a list is truncated), an int serves as a double.
// Each returns false where getParam() would; a number no int holds, where roscpp's cast is undefined, is
// an Error naming the param.

int toInt(double number, const std::string& name) {
  if (!(number > INT_MIN - 1.0 && number < INT_MAX + 1.0))
    throw Error("param '" + name + "' is " + text(number) + ", beyond the range of an integer");
  return static_cast<int>(number);
}

bool convert(const XmlRpcValue& value, std::string& out, const std::string&) {
  if (value.getType() != XmlRpcValue::TypeString) return false;
  out = static_cast<const std::string&>(value);
  return true;
}

bool convert(const XmlRpcValue& value, bool& out, const std::string&) {
  if (value.getType() != XmlRpcValue::TypeBoolean) return false;
  out = static_cast<const bool&>(value);
  return true;
}

bool convert(const XmlRpcValue& value, double& out, const std::string&) {
  if (value.getType() == XmlRpcValue::TypeInt) {
    out = static_cast<const int&>(value);
    return true;
  }
  if (value.getType() != XmlRpcValue::TypeDouble) return false;
  out = static_cast<const double&>(value);
  return true;
}

bool convert(const XmlRpcValue& value, float& out, const std::string& name) {
  double wide = out;
  if (!convert(value, wide, name)) return false;
  out = static_cast<float>(wide);
  return true;
}

bool convert(const XmlRpcValue& value, int& out, const std::string& name) {
  if (value.getType() == XmlRpcValue::TypeInt) {
    out = static_cast<const int&>(value);
    return true;
  }
  if (value.getType() != XmlRpcValue::TypeDouble) return false;
  const double number = static_cast<const double&>(value);
  out = toInt(std::fmod(number, 1.0) < 0.5 ? std::floor(number) : std::ceil(number), name);
  return true;
}

bool convertElement(const XmlRpcValue& value, std::string& out, const std::string& name) {
  return convert(value, out, name);
}

bool convertElement(const XmlRpcValue& value, int& out, const std::string& name) {
  switch (value.getType()) {
    case XmlRpcValue::TypeInt:
      out = static_cast<const int&>(value);
      return true;
    case XmlRpcValue::TypeDouble:
      out = toInt(static_cast<const double&>(value), name);
      return true;
    case XmlRpcValue::TypeBoolean:
      out = static_cast<const bool&>(value) ? 1 : 0;
      return true;
    default:
      return false;
  }
}

template <typename T>
bool convert(const XmlRpcValue& value, std::vector<T>& out, const std::string& name) {
  if (value.getType() != XmlRpcValue::TypeArray) return false;
  std::vector<T> items(static_cast<std::size_t>(value.size()));
  for (int i = 0; i < value.size(); ++i)
    if (!convertElement(value[i], items[static_cast<std::size_t>(i)], name)) return false;
  out = std::move(items);
  return true;
}

/// rosmaster's getParamNames: the leaves of the tree (a struct is a namespace, not a param).
void leafNames(const XmlRpcValue& tree, const std::string& prefix, std::vector<std::string>& names) {
  for (const auto& [key, value] : tree) {
    if (value.getType() == XmlRpcValue::TypeStruct)
      leafNames(value, prefix + "/" + key, names);
    else
      names.push_back(prefix + "/" + key);
  }
}

}  // namespace

ParamReader::ParamReader(ros::NodeHandle pnh) : pnh_(pnh), ns_(pnh.getNamespace()) {}

ParamReader::ParamReader(XmlRpc::XmlRpcValue tree, std::string ns) : tree_(std::move(tree)), ns_(std::move(ns)) {
  if (tree_.getType() != XmlRpcValue::TypeStruct) throw Error(ns_ + ": the params must be a map of names");
}

std::optional<XmlRpc::XmlRpcValue> ParamReader::fetch(const std::string& name) const {
  XmlRpcValue value;
  if (pnh_) {
    if (!pnh_->getParam(name, value)) return std::nullopt;
    return value;
  }
  const XmlRpcValue* node = &tree_;
  std::istringstream parts(name);
  for (std::string part; std::getline(parts, part, '/');) {
    if (part.empty()) continue;
    if (node->getType() != XmlRpcValue::TypeStruct || !node->hasMember(part)) return std::nullopt;
    node = &(*node)[part];
  }
  return *node;
}

std::vector<std::string> ParamReader::paramNames() const {
  std::vector<std::string> names;
  if (pnh_)
    ros::param::getParamNames(names);
  else
    leafNames(tree_, ns_, names);
  return names;
}

template <typename T>
void ParamReader::readTyped(const std::string& name, T& value, const char* type) {
  known_.insert(name);
  const std::optional<XmlRpcValue> given = fetch(name);
  if (given && !convert(*given, value, name)) throw Error("param '" + name + "' is not " + type);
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
  const std::string prefix = ns_ + "/";
  for (const std::string& name : paramNames()) {
    if (name.compare(0, prefix.size(), prefix) != 0) continue;
    const std::string key = name.substr(prefix.size());
    if (known_.count(key) == 0) throw Error("param '" + key + "' is not a setting of this node (a typo?)");
  }
}

bool loadParamsOrFatal(ros::NodeHandle pnh, const std::function<void(ParamReader&)>& load) {
  try {
    ParamReader params(pnh);
    load(params);
    return true;
  } catch (const std::exception& e) {
    ROS_FATAL("%s: %s", pnh.getNamespace().c_str(), oneLine(e.what()).c_str());
    return false;
  }
}

}  // namespace corimp
