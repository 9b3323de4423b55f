#pragma once
// A Gym-style MuJoCo locomotion env behind the rl/ Env interface: the physics of our MJCF files, the
// observation, reward, termination and reset rules of a LocomotionTask, seeded and deterministic.

#include <mujoco/mujoco.h>

#include <cstdint>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "corimp/data/state_layout.h"
#include "corimp/rl/env.h"
#include "corimp/sim/locomotion_task.h"

namespace corimp {

/// \brief One hinge or slide joint of the model: its name, where its state lives, and what drives it.
struct JointLayout {
  std::string name;
  int qpos_index = 0;  ///< into qpos()
  int qvel_index = 0;  ///< into qvel()
  int actuator = -1;   ///< the action dim that drives it, or -1 if none does
  double gear = 0.0;   ///< torque per unit of that action (0 if unactuated)
};

/// \brief One MuJoCo model and its simulation state, stepped as a Gym v3 locomotion env.
///
/// Owns mjModel and mjData (released by mj_deleteData / mj_deleteModel); movable, not copyable.
/// The same reset seed and actions give a bit-identical trajectory.
class MujocoEnv : public Env {
 public:
  /// Loads task.model_path; throws Error naming the file if MuJoCo rejects it, warns while loading,
  /// or the model does not have the task's nq / nv / nu.
  explicit MujocoEnv(LocomotionTask task);
  MujocoEnv(MujocoEnv&&) noexcept = default;
  MujocoEnv& operator=(MujocoEnv&&) noexcept = default;
  MujocoEnv(const MujocoEnv&) = delete;
  MujocoEnv& operator=(const MujocoEnv&) = delete;

  std::string name() const override { return task_.name; }
  int observationDim() const override;
  int actionDim() const override { return model_->nu; }
  VectorF actionLow() const override;
  VectorF actionHigh() const override;
  VectorF reset(std::uint64_t seed) override;
  StepResult step(const VectorF& action) override;

  // ---- Real-Time Safe Functions (no allocation once `result` has been sized) ----
  using Env::step;
  /// step() writing into `result`, reusing its observation storage
  void step(const VectorF& action, StepResult& result);
  /// the current observation, written into `out` (resized once)
  void observe(VectorF& out) const;

  /// generalised positions (nq): a view of the live state, which step, reset and setState change
  Eigen::Map<const VectorD> qpos() const { return {data_->qpos, model_->nq}; }
  /// generalised velocities (nv): a view of the live state, which step, reset and setState change
  Eigen::Map<const VectorD> qvel() const { return {data_->qvel, model_->nv}; }
  /// x position of the root (qpos[0]), what the forward reward differentiates
  double rootX() const { return data_->qpos[0]; }
  /// overwrite qpos and qvel, as Gym's set_state; throws Error if the sizes differ from nq / nv
  void setState(const VectorD& qpos, const VectorD& qvel);
  /// the task's health rule on the current state (HalfCheetah's accepts every finite state)
  bool healthy() const;

  /// seconds of simulated time per step: timestep · frame_skip
  double dt() const { return model_->opt.timestep * task_.frame_skip; }
  /// steps taken since the last reset
  int elapsedSteps() const { return elapsedSteps_; }
  /// MuJoCo warnings (instability, contact overflow, ...) raised since the last reset
  int warningCount() const;
  const LocomotionTask& task() const { return task_; }
  const mjModel& model() const { return *model_; }
  /// every hinge and slide joint in model order, the root's included: what a robot's JointState carries
  std::vector<JointLayout> joints() const;
  /// the joint each action dim drives, in action order
  std::vector<std::string> actuatedJoints() const;
  /// the observation's layout: every joint's position but the root's x (Gym leaves qpos[0] out), then every
  /// joint's velocity clipped to the task's qvel_clip
  const StateLayout& stateLayout() const { return layout_; }

 private:
  using ModelPtr = std::unique_ptr<mjModel, void (*)(mjModel*)>;
  using DataPtr = std::unique_ptr<mjData, void (*)(mjData*)>;

  LocomotionTask task_;
  ModelPtr model_;
  DataPtr data_;
  std::mt19937_64 rng_;
  StateLayout layout_;  ///< joint j is qpos[j] and qvel[j] (every joint has one degree of freedom)
  int elapsedSteps_ = 0;
  bool episodeRunning_ = false;  ///< reset() was called and the episode has not ended since
};

}  // namespace corimp
