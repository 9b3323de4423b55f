#include "corimp/stream/live_repair_config.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "corimp/data/error.h"
#include "corimp/impute/imputer.h"

namespace corimp {
namespace {

void defaultIfUnset(double& value, double fallback) {
  if (std::isnan(value)) value = fallback;
}

}  // namespace

const Choices<std::optional<ContextMode>>& contextModeParamChoices() {
  static const Choices<std::optional<ContextMode>> choices = {
      {"model", std::nullopt}, {"causal", ContextMode::Causal}, {"delayed", ContextMode::Delayed}};
  return choices;
}

const Choices<StaleContextFallback>& staleContextFallbackChoices() {
  static const Choices<StaleContextFallback> choices = {{"zero", StaleContextFallback::Zero},
                                                        {"hold", StaleContextFallback::Hold},
                                                        {"model", StaleContextFallback::Model}};
  return choices;
}

const Choices<HighStdFallback>& highStdFallbackChoices() {
  static const Choices<HighStdFallback> choices = {{"hold", HighStdFallback::Hold}, {"zero", HighStdFallback::Zero}};
  return choices;
}

void LiveRepairConfig::check() {
  if (modelFile.empty()) throw Error("param 'model_file' is not set (a model written by impute_dataset --model-out)");
  if (joints.empty()) throw Error("param 'joints' is empty; list the joint names in the model's channel order");
  if (modelId.empty()) modelId = modelFile;
  if (input == ActionSource::Float64Topics && effortTopics.size() != joints.size())
    throw Error("param 'effort_topics' has " + std::to_string(effortTopics.size()) + " topics, 'joints' has " +
                std::to_string(joints.size()) + " names; give one Float64 topic per joint");
  if (input == ActionSource::JointStateEffort && effortStateTopic.empty())
    throw Error("param 'effort_state_topic' is empty (input_type joint_state needs a JointState topic)");
  if (input == ActionSource::Float64MultiArray && effortArrayTopic.empty())
    throw Error("param 'effort_array_topic' is empty (input_type float64_multi_array needs a Float64MultiArray topic)");
  if (outputArrayTopic.empty())
    throw Error("param 'output_array_topic' is empty; name the topic of the repaired group command");
  if (contextJoints.empty()) contextJoints = joints;
  for (const std::string& name : contextExcluded)
    if (std::find(contextJoints.begin(), contextJoints.end(), name) == contextJoints.end())
      throw Error("param 'context_exclude_positions' names '" + name + "', which is not in 'context_joints' (" +
                  joined(contextJoints) + ")");
  if (!std::isnan(contextVelocityClip) && !(contextVelocityClip > 0.0))
    throw Error("param 'context_velocity_clip' is " + std::to_string(contextVelocityClip) +
                ", expected > 0 (unset: the model's, or none)");
  if (contextMode == ContextMode::Delayed && contextTopic.empty())
    throw Error(
        "param 'context_mode' is 'delayed', which needs 'context_topic' (the JointState topic whose next "
        "message completes each row's transition)");
  if (outputCommandTopics.empty())
    for (const std::string& joint : joints) outputCommandTopics.push_back("repaired/" + joint + "/command");
  if (outputCommandTopics.size() != joints.size())
    throw Error("param 'output_command_topics' has " + std::to_string(outputCommandTopics.size()) +
                " topics, 'joints' has " + std::to_string(joints.size()) + " names");
  if (!(rate > 0.0)) throw Error("param 'rate' is " + std::to_string(rate) + ", expected > 0 (Hz)");
  // the timing defaults scale with the rate
  defaultIfUnset(staleAfter, 0.5 / rate);
  defaultIfUnset(maxWait, 0.25 / rate);
  defaultIfUnset(waitWindow, 3.0 / rate);
  defaultIfUnset(maxContextAge, waitWindow);
  if (!(maxContextAge >= 0.0))
    throw Error("param 'max_context_age' is " + std::to_string(maxContextAge) + ", expected >= 0 (0 = any age)");
  if (!(stdGate.maxStd >= 0.0))
    throw Error("param 'max_std' is " + std::to_string(stdGate.maxStd) + ", expected >= 0 (0 = off)");
  if (!(staleAfter > 0.0) || !(maxWait >= 0.0) || !(waitWindow >= 0.0) || !(diagnosticsPeriod > 0.0) || queueSize < 1) {
    char text[512];
    std::snprintf(text, sizeof text,
                  "params stale_after (%g), diagnostics_period (%g) and queue_size (%d) must be positive, "
                  "max_wait (%g) and wait_window (%g) non-negative",
                  staleAfter, diagnosticsPeriod, queueSize, maxWait, waitWindow);
    throw Error(text);
  }
}

bool LiveRepairConfig::contextFromEffortMessage() const {
  return input == ActionSource::JointStateEffort && !contextTopic.empty() && contextTopic == effortStateTopic;
}

StateLayout LiveRepairConfig::contextLayout() const {
  StateLayout layout =
      makeStateLayout(contextJoints, contextExcluded, std::numeric_limits<double>::infinity(), "context");
  layout.velocities = contextVelocities;
  return layout;
}

LiveModelInputs LiveRepairConfig::modelInputs() const {
  return {modelFile, joints, contextTopic, contextLayout(), contextVelocityClip, contextMode};
}

StepRules LiveRepairConfig::stepRules(std::size_t contextDim) const {
  StepRules rules;
  rules.input = input;
  rules.channels = joints.size();
  rules.contextDim = contextDim;
  rules.rate = rate;
  rules.staleAfter = nanoseconds(staleAfter);
  rules.maxWait = nanoseconds(maxWait);
  rules.waitWindow = nanoseconds(waitWindow);
  rules.queueSize = static_cast<std::size_t>(queueSize);
  return rules;
}

StateContextRepair::Timing LiveRepairConfig::repairTiming() const {
  StateContextRepair::Timing timing;
  timing.stateFreshFor = nanoseconds(staleAfter);
  timing.lateStateWithin = nanoseconds(maxWait);
  timing.maxRowWait = nanoseconds(1.5 / rate);
  timing.maxStateAge = nanoseconds(maxContextAge);
  timing.staleFallback = staleContextFallback;
  return timing;
}

std::string LiveRepairConfig::summary(const Imputer& imputer, ContextMode mode) const {
  const std::string source = input == ActionSource::Float64Topics ? std::to_string(joints.size()) + " Float64 topics"
                             : input == ActionSource::Float64MultiArray ? "Float64MultiArray " + effortArrayTopic
                                                                        : effortStateTopic;
  const std::string gate = stdGate.maxStd > 0.0 ? "max_std " + std::to_string(stdGate.maxStd) + " (then " +
                                                      choiceName(stdGate.fallback, highStdFallbackChoices()) + ")"
                           : imputer.givesStd() ? "std published, no max_std"
                                                : "no std (model gives none)";
  char timing[256];
  std::snprintf(timing, sizeof timing, "rate %g Hz, stale_after %g s, max_wait %g s, wait_window %g s", rate,
                staleAfter, maxWait, waitWindow);
  return std::to_string(joints.size()) + " joints (" + joined(joints) + ") from " + source + " with model " +
         modelFile + " (method " + imputer.name() + "), context_mode " + toString(mode) + ", " + gate + ", " + timing;
}

}  // namespace corimp
