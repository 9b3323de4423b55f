#include "corimp/sim/mujoco_env.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "corimp/data/error.h"

namespace corimp {
namespace {

// MuJoCo's messages span lines ("XML Error: ...\nElement 'geom', line 12"); ours are one line.
std::string oneLine(std::string text) {
  std::replace(text.begin(), text.end(), '\n', ' ');
  while (!text.empty() && text.back() == ' ') text.pop_back();
  return text;
}

mjModel* loadModel(const LocomotionTask& task) {
  char error[1024] = "";
  mjModel* model = mj_loadXML(task.model_path.c_str(), nullptr, error, sizeof error);
  const std::string where = "MuJoCo model '" + task.model_path + "'";
  if (model == nullptr) throw Error(where + ": " + oneLine(error));
  // A model that loads with a warning is not the model the task was written for.
  if (error[0] != '\0') {
    mj_deleteModel(model);
    throw Error(where + " loads with a warning: " + oneLine(error));
  }
  if (model->nq != task.nq || model->nv != task.nv || model->nu != task.nu) {
    const std::string found =
        "nq=" + std::to_string(model->nq) + " nv=" + std::to_string(model->nv) + " nu=" + std::to_string(model->nu);
    const std::string expected =
        "nq=" + std::to_string(task.nq) + " nv=" + std::to_string(task.nv) + " nu=" + std::to_string(task.nu);
    mj_deleteModel(model);
    throw Error(where + " has " + found + ", expected " + expected + " for " + task.name);
  }
  // The reward clips actions to ±action_limit without the model (stepReward): the model must agree.
  for (int i = 0; i < model->nu; ++i) {
    if (!model->actuator_ctrllimited[i] || model->actuator_ctrlrange[2 * i] != -task.action_limit ||
        model->actuator_ctrlrange[2 * i + 1] != task.action_limit) {
      const std::string range = std::to_string(model->actuator_ctrlrange[2 * i]) + ", " +
                                std::to_string(model->actuator_ctrlrange[2 * i + 1]);
      mj_deleteModel(model);
      throw Error(where + ": actuator " + std::to_string(i) + " has ctrlrange [" + range + "], expected ±" +
                  std::to_string(task.action_limit) + " (limited) for " + task.name);
    }
  }
  return model;
}

mjData* makeData(const mjModel* model, const std::string& path) {
  mjData* data = mj_makeData(model);
  if (data == nullptr) throw Error("MuJoCo model '" + path + "': cannot allocate mjData");
  return data;
}

}  // namespace

MujocoEnv::MujocoEnv(LocomotionTask task)
    : task_(std::move(task)),
      model_(loadModel(task_), mj_deleteModel),
      data_(makeData(model_.get(), task_.model_path), mj_deleteData) {
  std::vector<std::string> names;
  bool inOrder = true;  // joint j is qpos[j] and qvel[j]
  for (const JointLayout& joint : joints()) {
    inOrder = inOrder && joint.qpos_index == static_cast<int>(names.size()) && joint.qvel_index == joint.qpos_index;
    names.push_back(joint.name);
  }
  if (!inOrder || static_cast<int>(names.size()) != model_->nq || model_->nq != model_->nv)
    throw Error(task_.model_path + ": " + std::to_string(names.size()) + " hinge and slide joints for nq " +
                std::to_string(model_->nq) + " / nv " + std::to_string(model_->nv) +
                "; the observation layout needs one degree of freedom per joint");
  layout_ = makeStateLayout(names, {names.front()}, task_.qvel_clip, task_.name);
}

int MujocoEnv::observationDim() const { return (model_->nq - 1) + model_->nv; }

VectorF MujocoEnv::actionLow() const {
  VectorF low(model_->nu);
  for (int i = 0; i < model_->nu; ++i) low[i] = static_cast<float>(model_->actuator_ctrlrange[2 * i]);
  return low;
}

VectorF MujocoEnv::actionHigh() const {
  VectorF high(model_->nu);
  for (int i = 0; i < model_->nu; ++i) high[i] = static_cast<float>(model_->actuator_ctrlrange[2 * i + 1]);
  return high;
}

VectorF MujocoEnv::reset(std::uint64_t seed) {
  rng_.seed(seed);
  mj_resetData(model_.get(), data_.get());
  // Gym draws the qpos noise first, then the qvel noise.
  const double scale = task_.reset_noise_scale;
  std::uniform_real_distribution<double> uniform(-scale, scale);
  for (int i = 0; i < model_->nq; ++i) data_->qpos[i] = model_->qpos0[i] + uniform(rng_);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (int i = 0; i < model_->nv; ++i) {
    data_->qvel[i] = task_.gaussian_qvel_noise ? scale * normal(rng_) : uniform(rng_);
  }
  mj_forward(model_.get(), data_.get());
  elapsedSteps_ = 0;
  episodeRunning_ = true;
  VectorF observation;
  observe(observation);
  return observation;
}

StepResult MujocoEnv::step(const VectorF& action) {
  StepResult result;
  step(action, result);
  return result;
}

void MujocoEnv::step(const VectorF& action, StepResult& result) {
  if (!episodeRunning_) {
    throw Error(task_.name + ": step() needs a running episode; call reset() first (also after it ends)");
  }
  if (action.size() != model_->nu) {
    throw Error(task_.name + ": action has " + std::to_string(action.size()) + " entries, expected " +
                std::to_string(model_->nu));
  }
  for (int i = 0; i < model_->nu; ++i) {
    if (!std::isfinite(action[i])) {
      throw Error(task_.name + ": action[" + std::to_string(i) + "] is not finite");
    }
    data_->ctrl[i] = std::clamp(static_cast<double>(action[i]), model_->actuator_ctrlrange[2 * i],
                                model_->actuator_ctrlrange[2 * i + 1]);
  }

  const double x_before = rootX();
  for (int k = 0; k < task_.frame_skip; ++k) mj_step(model_.get(), data_.get());
  const double x_velocity = (rootX() - x_before) / dt();

  const bool is_healthy = healthy();
  result.reward = stepReward(task_, x_velocity, is_healthy, action.data());
  result.terminated = task_.terminate_when_unhealthy && !is_healthy;
  ++elapsedSteps_;
  result.truncated = elapsedSteps_ >= task_.max_episode_steps;
  episodeRunning_ = !(result.terminated || result.truncated);
  observe(result.observation);
}

void MujocoEnv::observe(VectorF& out) const {
  out.resize(observationDim());
  layout_.encode(data_->qpos, data_->qvel, out.data());
}

void MujocoEnv::setState(const VectorD& qpos, const VectorD& qvel) {
  if (qpos.size() != model_->nq || qvel.size() != model_->nv) {
    throw Error(task_.name + ": setState got qpos " + std::to_string(qpos.size()) + " / qvel " +
                std::to_string(qvel.size()) + " entries, expected " + std::to_string(model_->nq) + " / " +
                std::to_string(model_->nv));
  }
  std::copy(qpos.data(), qpos.data() + qpos.size(), data_->qpos);
  std::copy(qvel.data(), qvel.data() + qvel.size(), data_->qvel);
  mj_forward(model_.get(), data_.get());
}

bool MujocoEnv::healthy() const {
  // Written as "inside the open interval" so NaN and infinity count as unhealthy.
  const double bound = task_.healthy_state_bound;
  for (int i = 2; i < model_->nq; ++i) {
    if (!(std::abs(data_->qpos[i]) < bound)) return false;
  }
  for (int i = 0; i < model_->nv; ++i) {
    if (!(std::abs(data_->qvel[i]) < bound)) return false;
  }
  const double z = data_->qpos[1];
  const double angle = data_->qpos[2];
  return task_.min_z < z && z < task_.max_z && task_.min_angle < angle && angle < task_.max_angle;
}

int MujocoEnv::warningCount() const {
  int count = 0;
  for (const mjWarningStat& warning : data_->warning) count += warning.number;
  return count;
}

std::vector<JointLayout> MujocoEnv::joints() const {
  const mjModel& m = *model_;
  std::vector<int> actuatorOf(static_cast<std::size_t>(m.njnt), -1);
  for (int i = 0; i < m.nu; ++i)
    if (m.actuator_trntype[i] == mjTRN_JOINT) actuatorOf[m.actuator_trnid[2 * i]] = i;
  std::vector<JointLayout> joints;
  for (int joint = 0; joint < m.njnt; ++joint) {
    if (m.jnt_type[joint] != mjJNT_HINGE && m.jnt_type[joint] != mjJNT_SLIDE) continue;  // one qpos, one dof
    JointLayout layout;
    layout.name = mj_id2name(&m, mjOBJ_JOINT, joint);
    layout.qpos_index = m.jnt_qposadr[joint];
    layout.qvel_index = m.jnt_dofadr[joint];
    layout.actuator = actuatorOf[joint];
    layout.gear = layout.actuator >= 0 ? m.actuator_gear[6 * layout.actuator] : 0.0;
    joints.push_back(layout);
  }
  return joints;
}

std::vector<std::string> MujocoEnv::actuatedJoints() const {
  std::vector<std::string> names;
  for (int i = 0; i < model_->nu; ++i)
    names.push_back(mj_id2name(model_.get(), mjOBJ_JOINT, model_->actuator_trnid[2 * i]));
  return names;
}

}  // namespace corimp
