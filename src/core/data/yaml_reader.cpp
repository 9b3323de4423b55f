#include "corimp/data/yaml_reader.h"

#include "corimp/data/text.h"

namespace corimp {

YamlReader::YamlReader(YAML::Node node, std::string source, std::string what, std::string prefix)
    : node_(std::move(node)), source_(std::move(source)), what_(std::move(what)), prefix_(std::move(prefix)) {
  if (node_ && !node_.IsNull() && !node_.IsMap()) {
    const std::string name = prefix_.empty() ? "the file" : "'" + prefix_.substr(0, prefix_.size() - 1) + "'";
    throw Error(source_ + ": " + name + " must be a map of keys");
  }
}

YAML::Node YamlReader::load(const std::string& text, const std::string& source) {
  try {
    return YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw Error(source + ": not valid YAML (line " + std::to_string(e.mark.line + 1) + ": " + e.msg + ")");
  }
}

YAML::Node YamlReader::child_(const std::string& key) const {
  if (!node_ || node_.IsNull() || !node_.IsMap()) return YAML::Node(YAML::NodeType::Undefined);
  return node_[key];
}

YAML::Node YamlReader::node(const std::string& key) {
  known_.insert(key);
  return child_(key);
}

YamlReader YamlReader::section(const std::string& key) {
  known_.insert(key);
  return YamlReader(child_(key), source_, what_, prefix_ + key + ".");
}

bool YamlReader::has(const std::string& key) const {
  const YAML::Node child = child_(key);
  return child && !child.IsNull();
}

void YamlReader::rejectUnknownKeys() const {
  if (!node_ || !node_.IsMap()) return;
  std::set<std::string> seen;
  for (const auto& entry : node_) {
    if (!entry.first.IsScalar()) throw error("?", "holds a key that is not a name (a YAML list or map as a key)");
    const std::string key = entry.first.as<std::string>();
    if (!known_.count(key)) throw error(key, "is not " + what_ + " setting");
    if (!seen.insert(key).second) throw error(key, "is given twice");
  }
}

Error YamlReader::error(const std::string& key, const std::string& what) const {
  // A broken file's keys can be any text: the message stays on one line, the key not at full length.
  std::string shown = oneLine(prefix_ + key);
  if (shown.size() > 80) shown = shown.substr(0, 77) + "...";
  return Error(source_ + ": '" + shown + "' " + oneLine(what));
}

}  // namespace corimp
