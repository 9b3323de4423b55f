#pragma once
// imputer_node's params (config/imputer.yaml) without ROS: their defaults, what makes a set of them usable, and
// what the step rules, the repair's timing and the model check are made of them. The node reads the params into
// one LiveRepairConfig, so each rule on them is here, tested without a master.

#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "corimp/data/state_layout.h"
#include "corimp/data/text.h"
#include "corimp/stream/converter_config.h"
#include "corimp/stream/live_model_check.h"
#include "corimp/stream/live_repair.h"
#include "corimp/stream/state_context_repair.h"
#include "corimp/stream/step_assembler.h"

namespace corimp {

/// \brief The live repair node's params, in seconds and Hz as the YAML gives them.
struct LiveRepairConfig {
  std::string modelFile;            ///< model_file: written by impute_dataset --model-out
  std::string modelId;              ///< model_id: /diagnostics' hardware_id and RepairedEffort's model_id
  std::vector<std::string> joints;  ///< the effort channels, in the model's channel order
  bool jointsByIndex = false;  ///< joints_by_index: a JointState without names holds `joints` (context_joints) in order
  ActionSource input = ActionSource::Float64Topics;  ///< input_type float64 | float64_multi_array | joint_state
  std::vector<std::string> effortTopics;             ///< float64: one topic per joint
  std::string effortArrayTopic = "effort_controller/command";
  std::string effortStateTopic = "effort_states";
  std::string contextTopic;                  ///< empty: no state context
  std::vector<std::string> contextJoints;    ///< empty: `joints`
  std::vector<std::string> contextExcluded;  ///< context_exclude_positions
  bool contextVelocities = true;             ///< context_velocities: false, the state row is the positions only
  double contextVelocityClip = std::numeric_limits<double>::quiet_NaN();  ///< unset: the model's
  std::string repairedTopic = "repaired_effort";
  std::string repairedJointStateTopic = "repaired_joint_states";
  std::vector<std::string> outputCommandTopics;  ///< empty: repaired/<joint>/command
  std::string outputArrayTopic = "repaired/effort_controller/command";
  std::optional<ContextMode> contextMode;  ///< context_mode causal | delayed; unset ('model'): the model's
  StdGate stdGate;                         ///< max_std, high_std_fallback
  /// causal: a state older than this (s) is not repaired from (0 = any age); unset: wait_window
  double maxContextAge = std::numeric_limits<double>::quiet_NaN();
  StaleContextFallback staleContextFallback = StaleContextFallback::Zero;  ///< ... what such a row gets instead
  double rate = 100.0;
  /// unset: the defaults that scale with the rate, 0.5, 0.25 and 3 periods
  double staleAfter = std::numeric_limits<double>::quiet_NaN();
  double maxWait = std::numeric_limits<double>::quiet_NaN();
  double waitWindow = std::numeric_limits<double>::quiet_NaN();
  double diagnosticsPeriod = 1.0;
  int queueSize = 4;

  /// Fills the defaults that follow from other params (a NaN number is unset, as a YAML file may not spell it)
  /// and throws Error naming the first param that is unusable: missing, of the wrong count for `joints`, out of
  /// range, or needing another.
  void check();

  /// context_topic is effort_state_topic: each message's positions and velocities are its own step's context
  bool contextFromEffortMessage() const;
  /// how a JointState becomes the state row (after check(), which fills context_joints), the velocity clip still
  /// open (checkLiveModel settles it)
  StateLayout contextLayout() const;
  /// what checkLiveModel is to check a model against (after check())
  LiveModelInputs modelInputs() const;
  /// StepAssembler's rules, for a context of `contextDim` columns
  StepRules stepRules(std::size_t contextDim) const;
  /// StateContextRepair's timing: s_t as fresh as an observed channel or as late as a late one; a row waiting
  /// for s_{t+1} as long as the watchdog waits for inputs
  StateContextRepair::Timing repairTiming() const;
  /// The start-up line after "repairing ...": joints, input, model, mode, gate and timing.
  std::string summary(const Imputer& imputer, ContextMode mode) const;
};

/// the names of context_mode's values: model (unset, the model's own), causal, delayed
const Choices<std::optional<ContextMode>>& contextModeParamChoices();
const Choices<StaleContextFallback>& staleContextFallbackChoices();
const Choices<HighStdFallback>& highStdFallbackChoices();

}  // namespace corimp
