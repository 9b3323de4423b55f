#pragma once
// Strict reading of YAML config files: every error names the file and the full key, and a key the
// reader was not asked for is refused (a misspelt key would otherwise silently keep its default).

#include <yaml-cpp/yaml.h>

#include <set>
#include <string>

#include "corimp/data/error.h"

namespace corimp {

/// \brief The keys of one YAML map, read into typed values; unknown or repeated keys are errors.
class YamlReader {
 public:
  /// `what` names the kind of file in errors, with its article ("a converter", "an experiment"); `prefix` is the path
  /// of this map's keys ("grids[0].").
  YamlReader(YAML::Node node, std::string source, std::string what, std::string prefix = "");

  /// Parses `text` as YAML; a syntax error is an Error naming `source` and the line.
  static YAML::Node load(const std::string& text, const std::string& source);

  /// Reads `key` into `value` if present (and not null), else leaves `value` as it was.
  template <class T>
  void read(const std::string& key, T& value) {
    known_.insert(key);
    const YAML::Node child = child_(key);
    if (!child || child.IsNull()) return;
    try {
      value = child.as<T>();
    } catch (const YAML::Exception&) {
      throw error(key, "has the wrong type");
    }
  }

  /// The raw node of `key` (undefined if absent), for values of more than one form.
  YAML::Node node(const std::string& key);
  /// The map under `key`, read with the same rules.
  YamlReader section(const std::string& key);
  /// Whether `key` is present.
  bool has(const std::string& key) const;

  /// Throws on a key read(), node() and section() were not asked for, or one given twice.
  void rejectUnknownKeys() const;

  /// "<source>: '<prefix><key>' <what>"
  Error error(const std::string& key, const std::string& what) const;
  const std::string& prefix() const { return prefix_; }
  const std::string& source() const { return source_; }

 private:
  YAML::Node child_(const std::string& key) const;

  YAML::Node node_;
  std::string source_;
  std::string what_;
  std::string prefix_;
  std::set<std::string> known_;
};

}  // namespace corimp
