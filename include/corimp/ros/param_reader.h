#pragma once
// Private params with their defaults in code, as pnh.param() reads them, but strict: a param of the
// wrong type, or one that no code reads (a typo in the YAML), is an error instead of a silent default.

#include <ros/ros.h>
#include <xmlrpcpp/XmlRpcValue.h>

#include <cstdint>
#include <functional>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "corimp/data/error.h"
#include "corimp/data/text.h"

namespace corimp {

/// \brief Reads a node's private params and remembers what it read.
///
/// The values come from the parameter server or from a tree held in memory; either way they are converted
/// here, as roscpp's param::get converts them, so a node reads a tree exactly as it reads the server.
class ParamReader {
 public:
  /// The parameter server's params under pnh's namespace.
  explicit ParamReader(ros::NodeHandle pnh);
  /// The params of `tree` (a struct, as the server holds the namespace `ns`): no master is asked, so a
  /// node's loadParams() runs without a roscore (the ros_params fuzz target).
  ParamReader(XmlRpc::XmlRpcValue tree, std::string ns);

  /// Sets `value` from ~name if that is set; otherwise `value` keeps its default. Throws Error naming
  /// the param if it holds another type (or, for the unsigned and 64-bit counts, a negative number).
  void read(const std::string& name, std::string& value);
  void read(const std::string& name, bool& value);
  void read(const std::string& name, int& value);
  void read(const std::string& name, std::int64_t& value);
  void read(const std::string& name, std::uint64_t& value);
  void read(const std::string& name, float& value);
  void read(const std::string& name, double& value);
  void read(const std::string& name, std::vector<int>& value);
  void read(const std::string& name, std::vector<std::string>& value);

  /// Reads ~name as the name of one of `choices` (`fallback` if unset) and returns its value: a mode string
  /// parsed once, at start. Throws Error naming the param and the valid names otherwise.
  template <class Enum>
  Enum choice(const std::string& name, const std::string& fallback, const Choices<Enum>& choices) {
    std::string text = fallback;
    read(name, text);
    if (const Enum* value = findChoice(text, choices)) return *value;
    throw Error("param '" + name + "' is '" + text + "', expected one of " + choiceNames(choices));
  }

  /// Throws Error naming the first private param that no read() asked for.
  void rejectUnknown() const;
  /// "name=value ..." of every param read, in order: what the node ran with, for provenance
  const std::string& summary() const { return summary_; }
  /// the private namespace, for messages
  const std::string& ns() const { return ns_; }

 private:
  template <typename T>
  void readTyped(const std::string& name, T& value, const char* type);
  /// ~name's value, if it is set
  std::optional<XmlRpc::XmlRpcValue> fetch(const std::string& name) const;
  /// the full name of every param below ns(), as the master's getParamNames lists them
  std::vector<std::string> paramNames() const;

  std::optional<ros::NodeHandle> pnh_;  ///< unset: the params are tree_
  XmlRpc::XmlRpcValue tree_;
  std::string ns_;
  std::set<std::string> known_;
  std::string summary_;
};

/// The start of every node's initialize(): runs `load` on a ParamReader of pnh's params. An exception
/// becomes one ROS_FATAL line "<namespace>: <what>" (a line break in a param's value shown as \n) and false.
bool loadParamsOrFatal(ros::NodeHandle pnh, const std::function<void(ParamReader&)>& load);

}  // namespace corimp
