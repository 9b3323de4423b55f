#pragma once
// Whether a model file fits the live node that is to run it: its joints, and the state rows the node builds
// from its context topic (their columns and layout, s_t or the transition). One line says what does not fit.

#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "corimp/data/model_file.h"
#include "corimp/data/state_layout.h"
#include "corimp/stream/state_context_repair.h"

namespace corimp {

/// \brief What the live node gives a model (imputer_node's params).
struct LiveModelInputs {
  std::string modelFile;            ///< named in the messages
  std::vector<std::string> joints;  ///< the effort channels, in the node's order
  std::string contextTopic;         ///< empty: the node gives no context
  StateLayout layout;               ///< how the node lays out a state (context_joints, context_exclude_positions)
  double velocityClip = std::numeric_limits<double>::quiet_NaN();  ///< context_velocity_clip; NaN: the model's
  std::optional<ContextMode> mode;  ///< context_mode; unset ('model'): the one the model was fitted for
};

/// \brief How the node is to run a model that fits it.
struct LiveModelFit {
  StateLayout layout;  ///< the node's layout, its velocity clip resolved
  ContextMode mode;    ///< the node's context_mode, or the model's
};

/// The context mode a model was fitted for, in the fit's own words: --context transition and corimp_seq's
/// --time-view next_step read the step after the row (delayed); --context state or none, and --time-view past,
/// do not (causal).
ContextMode contextModeOf(const ModelState& model);

/// The state layout the node is to use (`inputs.layout` with its velocity clip: context_velocity_clip if set,
/// else the one the model was fitted with, else none) and its context mode (context_mode if set, else
/// contextModeOf) if `model` fits; else throws Error, one line saying how it does not and what to change:
/// - a model that records its joints (attribute joint_names) must have the node's, in its order;
/// - a model that records its state layout must have the node's, column for column (the first differing
///   column is named);
/// - a model that takes context (attribute context_dim) must take as many columns as the node gives: the state
///   s_t (causal), or s_t then s_{t+1} (delayed); delayed needs such a model;
/// - corimp_seq fitted with --time-view past runs causal only, with --time-view next_step delayed only (its
///   context is then the state at each step, s_t);
/// - delayed mode needs a context topic (its rows wait for the next state).
LiveModelFit checkLiveModel(const ModelState& model, const LiveModelInputs& inputs);

}  // namespace corimp
