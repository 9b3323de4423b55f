#include "corimp/stream/live_model_check.h"

#include <cmath>
#include <sstream>

#include "corimp/data/error.h"
#include "corimp/data/text.h"

namespace corimp {
namespace {

/// the node's layout with its velocity clip resolved; refuses a model fitted on states laid out otherwise
StateLayout matchStateLayout(const ModelState& model, const LiveModelInputs& inputs) {
  StateLayout layout = inputs.layout;
  const auto recorded = model.attributes.find("state_layout");
  const bool fitted = recorded != model.attributes.end() && !inputs.contextTopic.empty();
  const StateLayout modelLayout = fitted ? parseStateLayout(recorded->second, inputs.modelFile) : StateLayout{};
  layout.velocity_clip = !std::isnan(inputs.velocityClip) ? inputs.velocityClip
                         : fitted                         ? modelLayout.velocity_clip
                                                          : std::numeric_limits<double>::infinity();
  if (!fitted) return layout;
  const std::string difference = firstDifference(
      modelLayout, "model " + inputs.modelFile + "'s states", layout,
      "this node's (params context_joints, context_exclude_positions, context_velocities, context_velocity_clip)");
  if (!difference.empty())
    throw Error("the model was fitted on states laid out otherwise than this node lays out context_topic '" +
                inputs.contextTopic + "': " + difference);
  return layout;
}

/// refuses a context model whose columns are not the state (causal) or the transition (delayed) the node gives
void matchContextColumns(const ModelState& model, const LiveModelInputs& inputs, const StateLayout& layout,
                         ContextMode mode) {
  const std::size_t stateColumns = inputs.contextTopic.empty() ? 0 : static_cast<std::size_t>(layout.width());
  const bool delayed = mode == ContextMode::Delayed;
  // corimp_seq reads the past (a causal node's) or the past and the next step (a delayed node's), its context the
  // state at each step
  const std::string timeView = model.attributeOr("time_view", "");
  if (timeView == "next_step" && !delayed)
    throw Error("model " + inputs.modelFile +
                " was fitted with --time-view next_step: it repairs a step once the next one has come; set "
                "context_mode delayed, or fit with --time-view past");
  if (timeView == "past" && delayed)
    throw Error("model " + inputs.modelFile +
                " was fitted with --time-view past, for context_mode causal; set that, or fit with --time-view "
                "next_step for delayed");
  const bool transition = delayed && timeView != "next_step";
  const std::size_t modelColumns = transition ? 2 * stateColumns : stateColumns;
  const bool takesContext = model.attributes.count("context_dim") != 0;
  if (delayed && !takesContext)
    throw Error(
        "context_mode 'delayed' needs a model that sees the transition (s_t, s_{t+1}), corimp_ctx fitted with "
        "--context transition; model " +
        inputs.modelFile + " (method " + model.attributeOr("method", "?") + ") takes no context");
  if (!takesContext) return;
  const double columns = model.number("context_dim");
  if (columns == static_cast<double>(modelColumns)) return;
  const std::string hint =
      !delayed && stateColumns > 0 && columns == 2.0 * stateColumns
          ? "That is a transition model (s_t, s_{t+1}): set context_mode delayed"
      : transition && columns == static_cast<double>(stateColumns)
          ? "That is a state model (s_t): set context_mode causal, or fit with --context transition"
          : "Fit the model on observations of that layout (impute_dataset --context state for context_mode causal, "
            "--context transition for delayed, on a bag_to_hdf5 dataset with the same joints), or set the params to "
            "match";
  std::ostringstream text;
  text << "model " << inputs.modelFile << " takes " << columns << " context columns (context '"
       << model.attributeOr("context", "?") << "'), but context_mode '" << toString(mode) << "' gives it "
       << modelColumns << ": " << (transition ? "twice " : "") << stateColumns << " state columns from context_topic '"
       << inputs.contextTopic << "', the positions of context_joints (" << joined(layout.joints)
       << ") less context_exclude_positions, then their velocities. " << hint;
  throw Error(text.str());
}

}  // namespace

ContextMode contextModeOf(const ModelState& model) {
  const bool transition = model.attributeOr("context", "") == "transition";
  const bool nextStep = model.attributeOr("time_view", "") == "next_step";
  return transition || nextStep ? ContextMode::Delayed : ContextMode::Causal;
}

LiveModelFit checkLiveModel(const ModelState& model, const LiveModelInputs& inputs) {
  // A model may record the joints it was trained on; if it does, they must be ours, in our order.
  const auto names = model.attributes.find("joint_names");
  if (names != model.attributes.end() && names->second != joined(inputs.joints))
    throw Error("param 'joints' (" + joined(inputs.joints) + ") does not match the joints of model " +
                inputs.modelFile + " (" + names->second + ")");
  const LiveModelFit fit{matchStateLayout(model, inputs), inputs.mode ? *inputs.mode : contextModeOf(model)};
  if (fit.mode == ContextMode::Delayed && inputs.contextTopic.empty())
    throw Error(std::string("context_mode 'delayed'") + (inputs.mode ? "" : " (model " + inputs.modelFile + "'s)") +
                " needs 'context_topic' (the JointState topic whose next message completes each row)");
  matchContextColumns(model, inputs, fit.layout, fit.mode);
  return fit;
}

}  // namespace corimp
