#include "corimp/impute/action_bounds.h"

#include <cmath>
#include <sstream>

#include "corimp/data/error.h"

namespace corimp {
namespace {

std::vector<float> parseList(const std::string& text, const std::string& what) {
  std::vector<float> values;
  std::stringstream parts(text);
  for (std::string item; std::getline(parts, item, ',');) {
    try {
      std::size_t used = 0;
      values.push_back(std::stof(item, &used));
      if (item.find_first_not_of(" \t", used) != std::string::npos) throw std::invalid_argument(item);
    } catch (const std::exception&) {
      throw Error(what + " is '" + text + "', expected comma-separated numbers");
    }
  }
  if (values.empty()) throw Error(what + " is empty, expected comma-separated numbers");
  return values;
}

std::string listText(const std::vector<float>& values) {
  std::ostringstream text;
  text.precision(9);
  for (std::size_t k = 0; k < values.size(); ++k) text << (k ? "," : "") << values[k];
  return text.str();
}

}  // namespace

void ActionBounds::requireDims(Eigen::Index dims, const std::string& owner) const {
  if (low.size() != high.size() || (low.size() > 1 && low.size() != static_cast<std::size_t>(dims)))
    throw Error(owner + ": action bounds (" + source + ") give " + std::to_string(low.size()) + " lower and " +
                std::to_string(high.size()) + " upper values for " + std::to_string(dims) +
                " action dims; expected one each, or one per dim");
  for (std::size_t k = 0; k < low.size(); ++k)
    if (!(low[k] <= high[k]))
      throw Error(owner + ": action bounds (" + source + ") have low " + std::to_string(low[k]) + " above high " +
                  std::to_string(high[k]));
}

ActionBounds datasetActionBounds(const Transitions& data, float low, float high) {
  if (std::isfinite(low) != std::isfinite(high))
    throw Error("--action-low and --action-high: give both bounds or neither");
  ActionBounds bounds;
  if (std::isfinite(low)) {
    bounds = {{low}, {high}, "--action-low/--action-high"};
  } else if (data.metadata.count("action_low") || data.metadata.count("action_high")) {
    const auto lowText = data.metadata.find("action_low"), highText = data.metadata.find("action_high");
    if (lowText == data.metadata.end() || highText == data.metadata.end())
      throw Error("metadata has only one of action_low / action_high");
    bounds = {parseList(lowText->second, "metadata action_low"), parseList(highText->second, "metadata action_high"),
              "the dataset's metadata action_low/action_high"};
  } else if (const auto env = data.metadata.find("env");
             env != data.metadata.end() &&
             (env->second == "halfcheetah" || env->second == "hopper" || env->second == "walker2d")) {
    bounds = {{-1.0f}, {1.0f}, "env " + env->second + "'s action space"};
  }
  bounds.requireDims(data.actionDim(), "dataset");
  return bounds;
}

void requireObservedWithin(const ActionBounds& bounds, const MatrixF& actions, const ActionMask& mask,
                           const std::string& owner) {
  if (!bounds.known()) return;
  bounds.requireDims(actions.cols(), owner);
  for (Eigen::Index j = 0; j < actions.cols(); ++j)
    for (Eigen::Index i = 0; i < actions.rows(); ++i) {
      const float value = actions(i, j), lo = bounds.lowOf(j), hi = bounds.highOf(j);
      if (mask(i, j) && (value < lo || value > hi))
        throw Error(owner + ": observed action dim " + std::to_string(j) + " is " + std::to_string(value) + " at row " +
                    std::to_string(i) + ", outside the bounds [" + std::to_string(lo) + ", " + std::to_string(hi) +
                    "] from " + bounds.source +
                    "; clamping to them would corrupt the repair: give bounds that hold the data "
                    "(--action-low/--action-high), or none");
    }
}

void saveBounds(ModelState& state, const ActionBounds& bounds) {
  if (!bounds.known()) return;
  state.attributes["action_low"] = listText(bounds.low);
  state.attributes["action_high"] = listText(bounds.high);
}

ActionBounds loadBounds(const ModelState& state, const std::string& owner) {
  ActionBounds bounds;
  bounds.source = "the model file";
  const auto low = state.attributes.find("action_low"), high = state.attributes.find("action_high");
  if (low == state.attributes.end() && high == state.attributes.end()) return bounds;
  if (low == state.attributes.end() || high == state.attributes.end())
    throw Error(owner + ": model has only one of action_low / action_high");
  bounds.low = parseList(low->second, owner + ": model attribute action_low");
  bounds.high = parseList(high->second, owner + ": model attribute action_high");
  return bounds;
}

}  // namespace corimp
