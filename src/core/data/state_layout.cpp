#include "corimp/data/state_layout.h"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <sstream>

#include "corimp/data/error.h"

namespace corimp {

namespace {

constexpr char kPosition[] = "position:", kVelocity[] = "velocity:";

bool excluded(const StateLayout& layout, const std::string& joint) {
  const auto& list = layout.excluded_positions;
  return std::find(list.begin(), list.end(), joint) != list.end();
}

bool startsWith(const std::string& text, const std::string& prefix) { return text.rfind(prefix, 0) == 0; }

std::string clipText(double clip) {
  if (!std::isfinite(clip)) return "none";
  std::ostringstream text;
  text << clip;
  return text.str();
}

}  // namespace

std::vector<int> StateLayout::positionColumns() const {
  std::vector<int> columns;
  int next = 0;
  for (const std::string& joint : joints) columns.push_back(positions && !excluded(*this, joint) ? next++ : -1);
  return columns;
}

std::vector<int> StateLayout::velocityColumns() const {
  const std::vector<int> position = positionColumns();
  int next = static_cast<int>(std::count_if(position.begin(), position.end(), [](int c) { return c >= 0; }));
  std::vector<int> columns;
  for (std::size_t j = 0; j < joints.size(); ++j) columns.push_back(velocities ? next++ : -1);
  return columns;
}

// Counted, not built from columnNames(): the live node asks for it on every step, where nothing may allocate.
Eigen::Index StateLayout::width() const {
  std::size_t positioned = 0;
  if (positions)
    for (const std::string& joint : joints) positioned += excluded(*this, joint) ? 0 : 1;
  return static_cast<Eigen::Index>(positioned + (velocities ? joints.size() : 0) + extra.size());
}

std::vector<std::string> StateLayout::columnNames() const {
  std::vector<std::string> names;
  for (const std::string& joint : joints)
    if (positions && !excluded(*this, joint)) names.push_back(kPosition + joint);
  if (velocities)
    for (const std::string& joint : joints) names.push_back(kVelocity + joint);
  names.insert(names.end(), extra.begin(), extra.end());
  return names;
}

double StateLayout::columnLimit(Eigen::Index c) const {
  const std::vector<std::string> names = columnNames();
  return c >= 0 && c < static_cast<Eigen::Index>(names.size()) && startsWith(names[c], kVelocity)
             ? velocity_clip
             : std::numeric_limits<double>::infinity();
}

// Allocates nothing: the simulator's step and the live node's state callback call it.
void StateLayout::encode(const double* position, const double* velocity, float* row) const {
  Eigen::Index column = 0;
  if (positions)
    for (std::size_t j = 0; j < joints.size(); ++j)
      if (!excluded(*this, joints[j])) row[column++] = static_cast<float>(position[j]);
  if (velocities)
    for (std::size_t j = 0; j < joints.size(); ++j)
      row[column++] = static_cast<float>(std::clamp(velocity[j], -velocity_clip, velocity_clip));
}

std::string StateLayout::toText() const {
  nlohmann::json json = {{"columns", columnNames()}, {"velocity_clip", nullptr}};
  if (std::isfinite(velocity_clip)) json["velocity_clip"] = velocity_clip;
  return json.dump();
}

StateLayout makeStateLayout(std::vector<std::string> joints, std::vector<std::string> excluded_positions,
                            double velocity_clip, const std::string& what) {
  for (const std::string& name : excluded_positions)
    if (std::find(joints.begin(), joints.end(), name) == joints.end())
      throw Error(what + ": excluded position '" + name + "' is not one of the joints");
  if (!(velocity_clip > 0.0))
    throw Error(what + ": velocity clip " + clipText(velocity_clip) + " must be positive (infinity: no clip)");
  StateLayout layout;
  layout.joints = std::move(joints);
  layout.excluded_positions = std::move(excluded_positions);
  layout.velocity_clip = velocity_clip;
  return layout;
}

// The columns say it all: joints in velocity order (or position order without velocities), a joint without a
// position column excluded, the rest extra.
StateLayout parseStateLayout(const std::string& text, const std::string& source) {
  StateLayout layout;
  std::vector<std::string> names;
  try {
    const nlohmann::json json = nlohmann::json::parse(text);
    names = json.at("columns").get<std::vector<std::string>>();
    std::vector<std::string> positioned;
    for (const std::string& name : names) {
      if (startsWith(name, kPosition))
        positioned.push_back(name.substr(sizeof kPosition - 1));
      else if (startsWith(name, kVelocity))
        layout.joints.push_back(name.substr(sizeof kVelocity - 1));
      else
        layout.extra.push_back(name);
    }
    layout.velocities = !layout.joints.empty();
    if (!layout.velocities) layout.joints = positioned;
    layout.positions = !positioned.empty();
    for (const std::string& joint : layout.joints)
      if (layout.positions && std::find(positioned.begin(), positioned.end(), joint) == positioned.end())
        layout.excluded_positions.push_back(joint);
    if (!json.at("velocity_clip").is_null()) layout.velocity_clip = json.at("velocity_clip").get<double>();
  } catch (const nlohmann::json::exception& e) {
    throw Error(source + ": state_layout is not a layout (" + e.what() + ")");
  }
  if (layout.columnNames() != names || !(layout.velocity_clip > 0.0))
    throw Error(source + ": state_layout " + text + " is not in a layout's order (positions, velocities, extra)");
  return layout;
}

std::string firstDifference(const StateLayout& a, const std::string& a_name, const StateLayout& b,
                            const std::string& b_name) {
  const std::vector<std::string> x = a.columnNames(), y = b.columnNames();
  for (std::size_t c = 0; c < std::max(x.size(), y.size()); ++c) {
    const std::string left = c < x.size() ? "'" + x[c] + "'" : "no column";
    const std::string right = c < y.size() ? "'" + y[c] + "'" : "no column";
    if (left != right)
      return "column " + std::to_string(c) + " is " + left + " in " + a_name + ", " + right + " in " + b_name;
  }
  if (clipText(a.velocity_clip) != clipText(b.velocity_clip))
    return "velocities are clipped at " + clipText(a.velocity_clip) + " in " + a_name + ", at " +
           clipText(b.velocity_clip) + " in " + b_name;
  return "";
}

}  // namespace corimp
