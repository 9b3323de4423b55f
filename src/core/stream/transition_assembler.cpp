#include "corimp/stream/transition_assembler.h"

#include <algorithm>

namespace corimp {
namespace {

TransitionsShape shapeOf(const ChannelLayout& layout) {
  return {static_cast<Eigen::Index>(layout.observation.size()), static_cast<Eigen::Index>(layout.action.size()),
          static_cast<Eigen::Index>(layout.position.size()), static_cast<Eigen::Index>(layout.velocity.size())};
}

}  // namespace

TransitionAssembler::TransitionAssembler(const ConverterConfig& config, const ChannelLayout& layout,
                                         DatasetWriter& writer, StepReward reward)
    : layout_(layout),
      writer_(writer),
      reward_(std::move(reward)),
      shape_(shapeOf(layout)),
      episodeLength_(config.episode_length),
      wholeOnly_(config.episode_whole_only),
      staleEntries_(layout.action.size(), 0) {
  block_ = emptyTransitions(kBlockRows, shape_);
}

void TransitionAssembler::sample(const GridSample& sample) {
  if (havePrevious_) addRow(previous_, sample);
  previous_ = sample;
  havePrevious_ = true;
}

void TransitionAssembler::endSegment(bool terminal, bool episode_end) {
  // Whole: from the data's start or an episode end to the next episode end, every sample and row complete.
  const bool whole = segmentStartsEpisode_ && episode_end && !segmentIncomplete_;
  if (wholeOnly_ && !whole) {
    if (segmentRows_ > 0) ++discardedEpisodes_;
    discardedRows_ += segmentRows_;
    blockRows_ -= static_cast<Eigen::Index>(segmentRows_);
  } else if (segmentRows_ > 0) {
    const Eigen::Index last = blockRows_ - 1;
    block_.terminals[last] = terminal ? 1 : 0;
    block_.timeouts[last] = terminal ? 0 : 1;
  }
  segmentStartsEpisode_ = episode_end;
  segmentIncomplete_ = false;
  segmentRows_ = 0;
  episodeRows_ = 0;
  havePrevious_ = false;
}

void TransitionAssembler::flush() {
  if (blockRows_ == 0) return;
  if (blockRows_ < block_.rows()) block_ = copyRows(block_, 0, blockRows_, blockRows_);
  append(block_);
  block_ = emptyTransitions(kBlockRows, shape_);
  blockRows_ = 0;
}

Transitions TransitionAssembler::copyRows(const Transitions& from, Eigen::Index begin, Eigen::Index rows,
                                          Eigen::Index capacity) const {
  Transitions t = emptyTransitions(capacity, shape_);
  copyTransitionRows(from, begin, rows, t);
  return t;
}

void TransitionAssembler::makeRoom() {
  const Eigen::Index held = wholeOnly_ ? static_cast<Eigen::Index>(segmentRows_) : 0;
  const Eigen::Index final_rows = blockRows_ - held;
  if (final_rows > 0) append(held == 0 ? block_ : copyRows(block_, 0, final_rows, final_rows));
  block_ = copyRows(block_, final_rows, held, std::max(kBlockRows, 2 * held));
  blockRows_ = held;
}

void TransitionAssembler::append(const Transitions& rows) {
  writer_.append(rows);
  rows_ += rows.rows();
  episodes_ += ((rows.terminals.array() + rows.timeouts.array()) > 0).count();
}

void TransitionAssembler::addRow(const GridSample& before, const GridSample& after) {
  if (blockRows_ == block_.rows()) makeRoom();
  const Eigen::Index r = blockRows_++;
  for (size_t c = 0; c < layout_.observation.size(); ++c) {
    // clipped in double before the cast, as MujocoEnv::observe clips qvel
    const double limit = layout_.observation_limit[c];
    block_.observations(r, c) = static_cast<float>(std::clamp(before.values[layout_.observation[c]], -limit, limit));
    block_.next_observations(r, c) =
        static_cast<float>(std::clamp(after.values[layout_.observation[c]], -limit, limit));
  }
  for (size_t j = 0; j < layout_.action.size(); ++j) {
    const int channel = layout_.action[j];
    block_.action_mask(r, j) = before.valid[channel];
    block_.actions(r, j) = before.valid[channel] ? static_cast<float>(before.values[channel]) : 0.0f;
    if (!before.valid[channel]) {
      ++staleEntries_[j];
      segmentIncomplete_ = true;
    }
  }
  double reward = 0.0;
  if (layout_.reward >= 0) {
    // A reward is published once the step it rewards is done: sampled at the row's next state.
    reward = after.values[layout_.reward];
    if (!after.valid[layout_.reward]) {
      ++missingRewards_;
      segmentIncomplete_ = true;
    }
  } else if (reward_) {
    reward = reward_(before, after, &block_.actions(r, 0), &block_.action_mask(r, 0));
  }
  block_.rewards[r] = static_cast<float>(reward);
  block_.terminals[r] = 0;
  block_.timeouts[r] = 0;
  for (size_t j = 0; j < layout_.position.size(); ++j)
    block_.qpos(r, j) = static_cast<float>(before.values[layout_.position[j]]);
  for (size_t j = 0; j < layout_.velocity.size(); ++j)
    block_.qvel(r, j) = static_cast<float>(before.values[layout_.velocity[j]]);
  ++segmentRows_;
  if (episodeLength_ > 0 && ++episodeRows_ == episodeLength_) {
    block_.timeouts[r] = 1;
    episodeRows_ = 0;
  }
}

}  // namespace corimp
