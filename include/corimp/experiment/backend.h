#pragma once
// Where steps run. A backend only launches step processes (`<runner> --out DIR --run-step ID`, see
// step_runner.h) and learns their outcome from DIR/steps/<id>/status.json; it never runs a tool itself.

#include <set>
#include <string>
#include <vector>

#include "corimp/experiment/plan.h"
#include "corimp/experiment/step_runner.h"

namespace corimp::experiment {

/// What a backend tells while it works, and how it learns to stop.
class RunMonitor {
 public:
  virtual ~RunMonitor() = default;
  virtual void stepStarted(const Step& step) = 0;
  /// `status` as readStepStatus gives it after the process ended (Pending: interrupted).
  virtual void stepFinished(const Step& step, const StepStatus& status) = 0;
  /// about once a second
  virtual void tick() = 0;
  virtual bool stopRequested() const = 0;
};

class Backend {
 public:
  virtual ~Backend() = default;
  virtual std::string name() const = 0;
  /// Runs the steps `pending` names (plan order, dependencies first) once each. A step starts only when
  /// every dependency is done; one whose dependency failed does not start. Returns when nothing more can
  /// start and nothing runs, or soon after the monitor asks to stop (running steps are then interrupted:
  /// a training writes its checkpoint and the step stays pending).
  virtual void run(const Plan& plan, const std::vector<std::string>& pending, RunMonitor& monitor) = 0;
};

/// Where a backend's run starts: the `pending` steps wait; every other step is done if its status says
/// so, else failed (it will not run this time, and neither will what needs it).
struct StepSets {
  std::set<std::string> waiting, done, failed;
};
StepSets startingSets(const Plan& plan, const std::vector<std::string>& pending);

/// The steps of `waiting` that may start now (every dependency in `done`), trainings first (they are the
/// long ones), then in plan order. A waiting step with a failed dependency moves to `failed`: it never runs.
std::vector<const Step*> readySteps(const Plan& plan, std::set<std::string>& waiting, const std::set<std::string>& done,
                                    std::set<std::string>& failed);

/// How a step process is started: this executable with --out and --run-step.
std::vector<std::string> stepCommand(const std::string& runner, const Plan& plan, const std::string& step_id);

}  // namespace corimp::experiment
