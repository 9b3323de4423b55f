#pragma once
// Small text helpers for messages and metadata attributes.

#include <cstdio>
#include <exception>
#include <sstream>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "corimp/data/error.h"

namespace corimp {

/// The items with `separator` between them: "a,b,c" for names in messages and HDF5 attributes.
inline std::string joined(const std::vector<std::string>& items, const std::string& separator = ",") {
  std::string text;
  for (const std::string& item : items) text += (text.empty() ? "" : separator) + item;
  return text;
}

/// `text` on one line for a message ("\n" for a line break, no '\r'): a broken file's keys and values can
/// be any text, and an error stays one line.
inline std::string oneLine(const std::string& text) {
  std::string line;
  for (const char c : text) {
    if (c == '\n')
      line += "\\n";
    else if (c != '\r')
      line += c;
  }
  return line;
}

/// \brief The values of an enum setting by the names configs spell them in, e.g. {{"zoh", ZeroOrderHold}, ...}.
template <class Enum>
using Choices = std::vector<std::pair<std::string, Enum>>;

/// The names of `choices` as "a, b, c", for "expected one of" messages.
template <class Enum>
std::string choiceNames(const Choices<Enum>& choices) {
  std::vector<std::string> names;
  for (const auto& choice : choices) names.push_back(choice.first);
  return joined(names, ", ");
}

/// The value called `text` in `choices`, or nullptr if none is.
template <class Enum>
const Enum* findChoice(const std::string& text, const Choices<Enum>& choices) {
  for (const auto& choice : choices)
    if (choice.first == text) return &choice.second;
  return nullptr;
}

/// The name `value` has in `choices` (the first, if several), or "?" if it has none.
template <class Enum>
std::string choiceName(const Enum& value, const Choices<Enum>& choices) {
  for (const auto& choice : choices)
    if (choice.second == value) return choice.first;
  return "?";
}

/// "a, b or c": the names a setting may take, for "expected ..." messages.
inline std::string alternatives(const std::vector<std::string>& names) {
  std::string text;
  for (std::size_t i = 0; i < names.size(); ++i)
    text += (i == 0 ? "" : i + 1 == names.size() ? " or " : ", ") + names[i];
  return text;
}

/// The value named `name` of an enum whose values are the positions of `names` (its ...Names() list, in enum
/// order); throws Error "WHAT 'NAME': expected a, b or c" if `name` is none of them.
template <class Enum>
Enum enumNamed(const std::string& name, const std::vector<std::string>& names, const std::string& what) {
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i] == name) return static_cast<Enum>(i);
  throw Error(what + " '" + name + "': expected " + alternatives(names));
}

/// Layer widths as "256,256", the form flags take and policy files store.
inline std::string joinedWidths(const std::vector<int>& widths) {
  std::vector<std::string> items;
  for (const int width : widths) items.push_back(std::to_string(width));
  return joined(items);
}

/// A setting's value as a flag takes it and a YAML file holds it: a bool as true / false, a float with the
/// digits that read back as the same float, layer widths as "256,256". The experiment's plan writes the
/// tools' flags with it, and compares a setting with the tool's default through it.
template <class T>
std::string settingText(const T& value) {
  if constexpr (std::is_same_v<T, std::string>) {
    return value;
  } else if constexpr (std::is_same_v<T, bool>) {
    return value ? "true" : "false";
  } else if constexpr (std::is_floating_point_v<T>) {
    char text[32];
    std::snprintf(text, sizeof text, "%.9g", static_cast<double>(value));  // round-trips a float exactly
    return text;
  } else if constexpr (std::is_same_v<T, std::vector<int>>) {
    return joinedWidths(value);
  } else {
    return std::to_string(value);
  }
}

/// The widths of "256,256"; anything but comma-separated positive integers is an Error naming `what`.
inline std::vector<int> parseWidths(const std::string& text, const std::string& what) {
  const Error bad(what + ": expected comma-separated positive layer widths, got '" + text + "'");
  std::vector<int> widths;
  std::stringstream stream(text);
  for (std::string item; std::getline(stream, item, ',');) {
    std::size_t used = 0;
    int width = 0;
    try {
      width = std::stoi(item, &used);
    } catch (const std::exception&) {
      throw bad;
    }
    if (used != item.size() || width <= 0) throw bad;
    widths.push_back(width);
  }
  if (widths.empty()) throw bad;
  return widths;
}

}  // namespace corimp
