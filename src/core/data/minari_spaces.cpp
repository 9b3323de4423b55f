#include "minari_spaces.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <nlohmann/json.hpp>
#include <regex>

#include "corimp/data/error.h"

namespace corimp::minari {

// CPython's float_repr_style "short" (Python/pystrtod.c, format 'r'): the shortest digits that read back
// as `value`, in fixed notation while the decimal point sits within [-4, 16) places of the first digit.
std::string pythonFloat(double value) {
  if (std::isinf(value)) return value > 0 ? "Infinity" : "-Infinity";
  if (std::isnan(value)) return "NaN";
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value, std::chars_format::scientific);
  const std::string text(buffer, result.ptr);  // [-]d[.ddd]e(+|-)xx
  const std::size_t e = text.find('e');
  const bool negative = text[0] == '-';
  std::string digits = text.substr(negative ? 1 : 0, e - (negative ? 1 : 0));
  digits.erase(std::remove(digits.begin(), digits.end(), '.'), digits.end());
  const int exponent = std::stoi(text.substr(e + 1));
  const int point = exponent + 1;  // digits before the decimal point
  std::string out = negative ? "-" : "";
  if (point > 16 || point < -3) {
    out += digits.substr(0, 1);
    if (digits.size() > 1) out += "." + digits.substr(1);
    const int magnitude = std::abs(exponent);
    out += std::string("e") + (exponent < 0 ? "-" : "+") + (magnitude < 10 ? "0" : "") + std::to_string(magnitude);
  } else if (point <= 0) {
    out += "0." + std::string(static_cast<std::size_t>(-point), '0') + digits;
  } else if (static_cast<std::size_t>(point) >= digits.size()) {
    out += digits + std::string(static_cast<std::size_t>(point) - digits.size(), '0') + ".0";
  } else {
    out += digits.substr(0, static_cast<std::size_t>(point)) + "." + digits.substr(static_cast<std::size_t>(point));
  }
  return out;
}

namespace {

std::string boundList(std::size_t dims, const std::vector<float>& bounds, double unbounded) {
  std::string text = "[";
  for (std::size_t i = 0; i < dims; ++i) {
    if (i > 0) text += ", ";
    // float32 bounds widen to Python floats in tolist(), exactly as here.
    text += pythonFloat(bounds.empty() ? unbounded : static_cast<double>(bounds.size() == 1 ? bounds[0] : bounds[i]));
  }
  return text + "]";
}

}  // namespace

std::string serializeBox(std::size_t dims, const std::vector<float>& low, const std::vector<float>& high) {
  return "{\"type\": \"Box\", \"dtype\": \"float32\", \"shape\": [" + std::to_string(dims) +
         "], \"low\": " + boundList(dims, low, -INFINITY) + ", \"high\": " + boundList(dims, high, INFINITY) + "}";
}

std::size_t boxSize(const std::string& text, const std::string& source, const std::string& key) {
  // Infinity and NaN occur in a serialised Box only as bounds, never inside a string: null stands in for them.
  static const std::regex non_json(R"(-?Infinity|NaN)");
  nlohmann::json space;
  try {
    space = nlohmann::json::parse(std::regex_replace(text, non_json, "null"));
  } catch (const nlohmann::json::exception&) {
    throw Error(source + ": '" + key + "' is not a serialised space (JSON text)");
  }
  if (!space.is_object() || space.value("type", "") != "Box")
    throw Error(source + ": '" + key + "' is a " + (space.is_object() ? space.value("type", "?") : "?") +
                " space, expected a Box (corimp reads flat observation and action vectors)");
  const nlohmann::json& shape = space["shape"];
  if (!shape.is_array() || shape.size() != 1 || !shape[0].is_number_unsigned())
    throw Error(source + ": '" + key + "' has shape " + shape.dump() + ", expected a 1-D Box ([dim])");
  return shape[0].get<std::size_t>();
}

}  // namespace corimp::minari
