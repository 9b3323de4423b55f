#include "corimp/rl/replay_buffer.h"

#include <algorithm>
#include <sstream>

#include "corimp/data/error.h"

namespace corimp {

void TransitionBatch::resize(Eigen::Index rows, Eigen::Index stateDim, Eigen::Index actionDim) {
  if (states.rows() == rows && states.cols() == stateDim && actions.cols() == actionDim) return;
  states.resize(rows, stateDim);
  actions.resize(rows, actionDim);
  rewards.resize(rows);
  next_states.resize(rows, stateDim);
  dones.resize(rows);
}

ReplayBuffer::ReplayBuffer(Eigen::Index capacity, Eigen::Index stateDim, Eigen::Index actionDim, std::uint64_t seed)
    : states_(capacity, stateDim),
      actions_(capacity, actionDim),
      rewards_(capacity),
      nextStates_(capacity, stateDim),
      dones_(capacity),
      rng_(seed) {
  if (capacity < 1 || stateDim < 1 || actionDim < 1) {
    throw Error("ReplayBuffer: capacity and dims must be positive, got capacity " + std::to_string(capacity) +
                ", state dim " + std::to_string(stateDim) + ", action dim " + std::to_string(actionDim));
  }
}

namespace {

Eigen::Index keptRows(const Transitions& data) {
  Eigen::Index kept = 0;
  for (Eigen::Index i = 0; i < data.rows(); ++i) kept += !data.timeouts(i) || data.terminals(i);
  return kept;
}

}  // namespace

ReplayBuffer::ReplayBuffer(const Transitions& data, std::uint64_t seed, const std::string& source)
    : ReplayBuffer(std::max<Eigen::Index>(keptRows(data), 1), data.stateDim(), data.actionDim(), seed) {
  if (keptRows(data) == 0) throw Error(source + ": no transitions left after dropping time-limit cuts");
  for (Eigen::Index i = 0; i < data.rows(); ++i) {
    if (data.timeouts(i) && !data.terminals(i)) continue;
    states_.row(size_) = data.observations.row(i);
    actions_.row(size_) = data.actions.row(i);
    rewards_(size_) = data.rewards(i);
    nextStates_.row(size_) = data.next_observations.row(i);
    dones_(size_) = data.terminals(i) ? 1.0f : 0.0f;
    ++size_;
  }
  next_ = size_ % capacity();
}

void ReplayBuffer::add(const VectorF& state, const VectorF& action, float reward, const VectorF& nextState,
                       bool terminal) {
  if (state.size() != stateDim() || nextState.size() != stateDim() || action.size() != actionDim()) {
    throw Error("ReplayBuffer::add: transition has state " + std::to_string(state.size()) + ", action " +
                std::to_string(action.size()) + ", next state " + std::to_string(nextState.size()) +
                " entries, expected " + std::to_string(stateDim()) + " / " + std::to_string(actionDim()));
  }
  states_.row(next_) = state.transpose();
  actions_.row(next_) = action.transpose();
  rewards_(next_) = reward;
  nextStates_.row(next_) = nextState.transpose();
  dones_(next_) = terminal ? 1.0f : 0.0f;
  next_ = (next_ + 1) % capacity();
  size_ = std::min(size_ + 1, capacity());
}

void ReplayBuffer::sample(Eigen::Index rows, TransitionBatch& batch) {
  if (size_ == 0) throw Error("ReplayBuffer::sample: the buffer is empty");
  batch.resize(rows, stateDim(), actionDim());
  std::uniform_int_distribution<Eigen::Index> index(0, size_ - 1);
  for (Eigen::Index r = 0; r < rows; ++r) {
    const Eigen::Index i = index(rng_);
    batch.states.row(r) = states_.row(i);
    batch.actions.row(r) = actions_.row(i);
    batch.rewards(r) = rewards_(i);
    batch.next_states.row(r) = nextStates_.row(i);
    batch.dones(r) = dones_(i);
  }
}

void ReplayBuffer::save(ModelState& state) const {
  state.arrays["replay/states"] = states_.topRows(size_);
  state.arrays["replay/actions"] = actions_.topRows(size_);
  state.arrays["replay/rewards"] = rewards_.head(size_).transpose();
  state.arrays["replay/next_states"] = nextStates_.topRows(size_);
  state.arrays["replay/dones"] = dones_.head(size_).transpose();
  state.attributes["replay/next"] = std::to_string(next_);
  saveSampler(state);
}

void ReplayBuffer::saveSampler(ModelState& state) const {
  std::ostringstream rng;
  rng << rng_;
  state.attributes["replay/rng"] = rng.str();
}

void ReplayBuffer::loadSampler(const ModelState& state) {
  std::istringstream rng(state.attribute("replay/rng"));
  rng >> rng_;
  if (!rng) throw Error("model: attribute 'replay/rng' is not a saved random state");
}

void ReplayBuffer::load(const ModelState& state) {
  const MatrixF& states = state.array("replay/states");
  const Eigen::Index rows = states.rows();
  const MatrixF& actions = state.array("replay/actions");
  const MatrixF& rewards = state.array("replay/rewards");
  const MatrixF& nextStates = state.array("replay/next_states");
  const MatrixF& dones = state.array("replay/dones");
  if (rows > capacity() || states.cols() != stateDim() || actions.cols() != actionDim() || actions.rows() != rows ||
      rewards.size() != rows || nextStates.rows() != rows || nextStates.cols() != stateDim() || dones.size() != rows) {
    throw Error("ReplayBuffer::load: stored transitions (" + std::to_string(rows) + " rows, state dim " +
                std::to_string(states.cols()) + ", action dim " + std::to_string(actions.cols()) +
                ") do not fit this buffer (capacity " + std::to_string(capacity()) + ", dims " +
                std::to_string(stateDim()) + " / " + std::to_string(actionDim()) + ")");
  }
  states_.topRows(rows) = states;
  actions_.topRows(rows) = actions;
  rewards_.head(rows) = Eigen::Map<const VectorF>(rewards.data(), rows);
  nextStates_.topRows(rows) = nextStates;
  dones_.head(rows) = Eigen::Map<const VectorF>(dones.data(), rows);
  size_ = rows;
  next_ = std::stoll(state.attribute("replay/next")) % capacity();
  loadSampler(state);
}

}  // namespace corimp
