#pragma once
// Private params with their defaults in code, as pnh.param() reads them, but strict: a param of the
// wrong type, or one that no code reads (a typo in the YAML), is an error instead of a silent default.

#include <ros/ros.h>

#include <cstdint>
#include <set>
#include <string>
#include <vector>

namespace corimp {

/// \brief Reads a node's private params and remembers what it read.
class ParamReader {
 public:
  explicit ParamReader(ros::NodeHandle pnh);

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

  /// Throws Error naming the first private param that no read() asked for.
  void rejectUnknown() const;
  /// "name=value ..." of every param read, in order: what the node ran with, for provenance
  const std::string& summary() const { return summary_; }
  /// the private namespace, for messages
  const std::string& ns() const { return ns_; }

 private:
  template <typename T>
  void readTyped(const std::string& name, T& value, const char* type);

  ros::NodeHandle pnh_;
  std::string ns_;
  std::set<std::string> known_;
  std::string summary_;
};

}  // namespace corimp
