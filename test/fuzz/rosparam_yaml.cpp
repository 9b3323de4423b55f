#include "rosparam_yaml.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <ctime>
#include <regex>
#include <sstream>
#include <vector>

#include "corimp/data/error.h"
#include "corimp/data/text.h"

namespace corimp::fuzz {
namespace {

using XmlRpc::XmlRpcValue;

// PyYAML's implicit resolvers (yaml/resolver.py), which roslaunch loads <rosparam> files with.
const std::regex kTrue("yes|Yes|YES|true|True|TRUE|on|On|ON");
const std::regex kFalse("no|No|NO|false|False|FALSE|off|Off|OFF");
const std::regex kInt(
    "[-+]?0b[0-1_]+|[-+]?0[0-7_]+|[-+]?(?:0|[1-9][0-9_]*)|[-+]?0x[0-9a-fA-F_]+|[-+]?[1-9][0-9_]*(?::[0-5]?[0-9])+");
const std::regex kFloat(
    "[-+]?(?:[0-9][0-9_]*)\\.[0-9_]*(?:[eE][-+][0-9]+)?|\\.[0-9][0-9_]*(?:[eE][-+][0-9]+)?|"
    "[-+]?[0-9][0-9_]*(?::[0-5]?[0-9])+\\.[0-9_]*|[-+]?\\.(?:inf|Inf|INF)|\\.(?:nan|NaN|NAN)");
const std::regex kDate("[0-9]{4}-[0-9]{2}-[0-9]{2}");
const std::regex kTimestamp(
    "([0-9]{4})-([0-9]{1,2})-([0-9]{1,2})(?:[Tt]|[ \\t]+)([0-9]{1,2}):([0-9]{2}):([0-9]{2})(?:\\.[0-9]*)?"
    "(?:[ \\t]*(?:Z|[-+][0-9]{1,2}(?::[0-9]{2})?))?");

const std::string kYamlTag = "tag:yaml.org,2002:";

/// A scalar's text for a message: one line, at most 60 characters.
std::string shown(const std::string& text) {
  const std::string line = oneLine(text);
  return "'" + (line.size() > 60 ? line.substr(0, 57) + "..." : line) + "'";
}

/// `text` without '_' and its sign, which goes to `sign`.
std::string unsignedDigits(std::string text, int& sign) {
  text.erase(std::remove(text.begin(), text.end(), '_'), text.end());
  sign = 1;
  if (!text.empty() && (text[0] == '-' || text[0] == '+')) {
    if (text[0] == '-') sign = -1;
    text.erase(0, 1);
  }
  return text;
}

std::vector<std::string> split(const std::string& text, char separator) {
  std::vector<std::string> parts;
  std::istringstream in(text);
  for (std::string part; std::getline(in, part, separator);) parts.push_back(part);
  return parts;
}

XmlRpcValue emptyStruct() {
  XmlRpcValue fields;
  fields.begin();  // makes the invalid value a struct
  return fields;
}

class Loader {
 public:
  explicit Loader(std::string source) : source_(std::move(source)) {}

  [[noreturn]] void fail(const YAML::Node& node, const std::string& what) const {
    throw Error(source_ + ": line " + std::to_string(node.Mark().line + 1) + ": " + what);
  }

  /// roslaunch's add_param: a map is unrolled into one param per leaf, named by joining the keys.
  void unroll(const YAML::Node& map, const std::string& prefix, XmlRpcValue& tree) const {
    checkTag(map, "map");
    for (const auto& entry : map) {
      const std::string name = key(entry.first);
      if (name.empty() || name[0] == '/' || name[0] == '~')
        fail(entry.first, "key " + shown(name) + " names a param outside the namespace the file is loaded into");
      if (entry.second.IsMap())
        unroll(entry.second, prefix + name + "/", tree);
      else
        set(tree, prefix + name, value(entry.second));
    }
  }

 private:
  /// Python's int() of a YAML 1.1 integer (PyYAML's construct_yaml_int), as XML-RPC carries it: 32 bits.
  XmlRpcValue integer(const YAML::Node& node) const {
    int sign = 1;
    const std::string text = unsignedDigits(node.Scalar(), sign);
    const auto digits = [&](const std::string& part, int base) {
      if (part.empty()) fail(node, shown(node.Scalar()) + " is not an integer");
      long double value = 0;
      for (const char c : part) {
        const int digit = std::isdigit(static_cast<unsigned char>(c)) ? c - '0' : std::tolower(c) - 'a' + 10;
        if (digit < 0 || digit >= base) fail(node, shown(node.Scalar()) + " is not an integer");
        if (value < 1e30L) value = value * base + digit;  // beyond that it is far out of range anyway
      }
      return value;
    };
    long double value = 0;
    if (text.rfind("0b", 0) == 0) {
      value = digits(text.substr(2), 2);
    } else if (text.rfind("0x", 0) == 0) {
      value = digits(text.substr(2), 16);
    } else if (text.size() > 1 && text[0] == '0') {
      value = digits(text.substr(1), 8);
    } else if (text.find(':') != std::string::npos) {
      for (const std::string& part : split(text, ':')) value = value * 60 + digits(part, 10);
    } else {
      value = digits(text, 10);
    }
    value *= sign;
    if (value < -2147483648.0L || value > 2147483647.0L)
      fail(node, "integer " + shown(node.Scalar()) + " is beyond 32 bits (XML-RPC cannot carry it)");
    return XmlRpcValue(static_cast<int>(value));
  }

  /// PyYAML's construct_yaml_float.
  XmlRpcValue number(const YAML::Node& node) const {
    int sign = 1;
    std::string text = unsignedDigits(node.Scalar(), sign);
    std::transform(text.begin(), text.end(), text.begin(), [](unsigned char c) { return std::tolower(c); });
    if (text == ".inf") return XmlRpcValue(sign * HUGE_VAL);
    if (text == ".nan") return XmlRpcValue(std::nan(""));
    const auto parsed = [&](const std::string& part) {
      char* end = nullptr;
      const double value = std::strtod(part.c_str(), &end);
      if (part.empty() || *end != '\0') fail(node, shown(node.Scalar()) + " is not a number");
      return value;
    };
    double value = 0;
    if (text.find(':') != std::string::npos) {
      for (const std::string& part : split(text, ':')) value = value * 60 + parsed(part);
    } else {
      value = parsed(text);
    }
    return XmlRpcValue(sign * value);
  }

  XmlRpcValue timestamp(const YAML::Node& node) const {
    const std::string& text = node.Scalar();
    if (std::regex_match(text, kDate))  // PyYAML makes a datetime.date, which xmlrpc.client cannot send
      fail(node, "the date " + shown(text) + " cannot go to the parameter server");
    std::smatch parts;
    if (!std::regex_match(text, parts, kTimestamp)) fail(node, shown(text) + " is not a timestamp");
    std::tm time{};
    time.tm_year = std::stoi(parts[1]) - 1900;
    time.tm_mon = std::stoi(parts[2]) - 1;
    time.tm_mday = std::stoi(parts[3]);
    time.tm_hour = std::stoi(parts[4]);
    time.tm_min = std::stoi(parts[5]);
    time.tm_sec = std::stoi(parts[6]);
    return XmlRpcValue(&time);
  }

  /// A scalar of type `tag` (a plain scalar's, "?", is resolved as PyYAML does).
  XmlRpcValue scalar(const YAML::Node& node, const std::string& tag) const {
    const std::string& text = node.Scalar();
    if (tag == "?") {
      if (text == "=") fail(node, "'=' (a YAML value key) has no constructor");
      if (std::regex_match(text, kTrue) || std::regex_match(text, kFalse)) return scalar(node, kYamlTag + "bool");
      if (std::regex_match(text, kInt)) return integer(node);
      if (std::regex_match(text, kFloat)) return number(node);
      if (std::regex_match(text, kDate) || std::regex_match(text, kTimestamp)) return timestamp(node);
      return XmlRpcValue(text);
    }
    if (tag == "!" || tag == kYamlTag + "str") return XmlRpcValue(text);
    if (tag == kYamlTag + "int") return integer(node);
    if (tag == kYamlTag + "float") return number(node);
    if (tag == kYamlTag + "timestamp") return timestamp(node);
    if (tag == kYamlTag + "bool") {
      if (!std::regex_match(text, kTrue) && !std::regex_match(text, kFalse))
        fail(node, shown(text) + " is not a boolean");
      return XmlRpcValue(std::regex_match(text, kTrue));
    }
    if (tag == kYamlTag + "binary")  // never read by a node: the bytes as they stand
      return XmlRpcValue(const_cast<char*>(text.data()), static_cast<int>(text.size()));
    fail(node, "tag " + shown(tag) + " is not a type roslaunch loads");
  }

  /// A map key: a string (PyYAML's type for it), as roslaunch's ns_join takes it.
  std::string key(const YAML::Node& node) const {
    if (node.IsNull()) fail(node, "a key is null, not a name");
    if (!node.IsScalar()) fail(node, "a key is a list or a map, not a name");
    const std::string& text = node.Scalar();
    const bool typed = std::regex_match(text, kTrue) || std::regex_match(text, kFalse) ||
                       std::regex_match(text, kInt) || std::regex_match(text, kFloat);
    if (node.Tag() == "?" && typed) fail(node, "key " + shown(text) + " is not a string");
    if (text == "<<") fail(node, "merge keys (<<) are not loaded here");
    return text;
  }

  void checkTag(const YAML::Node& node, const std::string& kind) const {
    const std::string& tag = node.Tag();
    if (tag != "?" && tag != "!" && tag != kYamlTag + kind)
      fail(node, "tag " + shown(tag) + " is not a type roslaunch loads");
  }

  /// A param's value, or an item of one: a map in a list stays a struct (its keys are not names).
  XmlRpcValue value(const YAML::Node& node) const {
    if (node.IsScalar()) return scalar(node, node.Tag());
    if (node.IsSequence()) {
      checkTag(node, "seq");
      XmlRpcValue array;
      array.setSize(static_cast<int>(node.size()));
      int i = 0;
      for (const YAML::Node& item : node) array[i++] = value(item);
      return array;
    }
    if (node.IsMap()) {
      checkTag(node, "map");
      XmlRpcValue fields = emptyStruct();
      for (const auto& entry : node) fields[key(entry.first)] = value(entry.second);
      return fields;
    }
    fail(node, "a value is null (XML-RPC cannot carry None)");
  }

  /// The master's setParam: a name's namespaces become structs, replacing a value that stood there.
  static void set(XmlRpcValue& tree, const std::string& name, const XmlRpcValue& leaf) {
    std::vector<std::string> parts = split(name, '/');
    parts.erase(std::remove(parts.begin(), parts.end(), ""), parts.end());
    XmlRpcValue* node = &tree;
    for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
      XmlRpcValue& child = (*node)[parts[i]];
      if (child.getType() != XmlRpcValue::TypeStruct) child = emptyStruct();
      node = &child;
    }
    (*node)[parts.back()] = leaf;
  }

  std::string source_;
};

}  // namespace

XmlRpc::XmlRpcValue rosparamTree(const std::string& text, const std::string& source) {
  std::vector<YAML::Node> documents;
  try {
    documents = YAML::LoadAll(text);
  } catch (const YAML::Exception& e) {
    throw Error(source + ": not valid YAML (line " + std::to_string(e.mark.line + 1) + ": " + oneLine(e.msg) + ")");
  }
  if (documents.size() > 1) throw Error(source + ": holds " + std::to_string(documents.size()) + " YAML documents");
  XmlRpc::XmlRpcValue tree = emptyStruct();  // an empty file loads nothing
  if (documents.empty() || documents[0].IsNull()) return tree;
  const Loader loader(source);
  if (!documents[0].IsMap()) loader.fail(documents[0], "the file is not a map of param names");
  loader.unroll(documents[0], "", tree);
  return tree;
}

}  // namespace corimp::fuzz
