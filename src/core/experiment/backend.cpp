#include "corimp/experiment/backend.h"

#include <algorithm>

namespace corimp::experiment {

StepSets startingSets(const Plan& plan, const std::vector<std::string>& pending) {
  StepSets sets;
  sets.waiting.insert(pending.begin(), pending.end());
  for (const Step& step : plan.steps) {
    if (sets.waiting.count(step.id)) continue;
    (readStepStatus(plan, step).state == StepState::Done ? sets.done : sets.failed).insert(step.id);
  }
  return sets;
}

std::vector<const Step*> readySteps(const Plan& plan, std::set<std::string>& waiting, const std::set<std::string>& done,
                                    std::set<std::string>& failed) {
  std::vector<const Step*> ready;
  for (const Step& step : plan.steps) {
    if (!waiting.count(step.id)) continue;
    bool blocked = false, all_done = true;
    for (const std::string& dep : step.deps) {
      blocked |= failed.count(dep) > 0;
      all_done &= done.count(dep) > 0;
    }
    if (blocked) {
      waiting.erase(step.id);
      failed.insert(step.id);
    } else if (all_done) {
      ready.push_back(&step);
    }
  }
  std::stable_sort(ready.begin(), ready.end(), [](const Step* a, const Step* b) { return a->priority > b->priority; });
  return ready;
}

std::vector<std::string> stepCommand(const std::string& runner, const Plan& plan, const std::string& step_id) {
  return {runner, "--out", plan.out_dir, "--run-step", step_id};
}

}  // namespace corimp::experiment
