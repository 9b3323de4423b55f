#pragma once
// One step as a process of its own (`run_experiment --out DIR --run-step ID`), which is all a backend
// launches: it runs the step's tool with the output in DIR/steps/<id>/log.txt and leaves
// DIR/steps/<id>/status.json, the only thing a backend reads back.

#include <string>

#include "corimp/experiment/plan.h"

namespace corimp::experiment {

enum class StepState { Pending, Done, Failed };

struct StepStatus {
  StepState state = StepState::Pending;
  int exit_code = 0;
  double seconds = 0.0;  ///< wall time of the tool
  std::string error;     ///< one line: why it failed
  std::string host;      ///< where it ran
};

/// DIR/steps/<id>
std::string stepDir(const Plan& plan, const Step& step);

/// Done: status.json says exit 0, every output exists and the step ran with the settings it has now.
/// Failed: it says otherwise. Pending: no status (never run, interrupted, or still running), or the
/// experiment's YAML changed the step's settings since (it is made again).
StepStatus readStepStatus(const Plan& plan, const Step& step);

/// Forgets a failed step's status, so it runs again.
void clearStepStatus(const Plan& plan, const Step& step);

/// Runs the step's tool to the end and writes its status. Outputs (and a training's checkpoint) left by an
/// earlier run of the step with other settings are removed first, so a changed YAML never resumes them. SIGINT /
/// SIGTERM are passed on to the tool as SIGINT (a training then writes its checkpoint) and no status is written: the
/// step stays pending. Returns the tool's exit code (130 when interrupted).
int runStep(const Plan& plan, const Step& step);

}  // namespace corimp::experiment
