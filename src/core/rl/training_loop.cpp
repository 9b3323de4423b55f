#include "corimp/rl/training_loop.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <random>
#include <sstream>

#include "corimp/data/error.h"
#include "corimp/rl/policy_file.h"
#include "corimp/rl/training_log.h"

namespace corimp {
namespace {

namespace fs = std::filesystem;

/// Loop counters kept in checkpoint.h5 next to the agent's state.
struct LoopState {
  std::int64_t step = 0;
  std::int64_t episodes = 0;
  double best_score = -INFINITY;
  std::int64_t best_step = -1;
  double earlier_wall_seconds = 0.0;  ///< training time of the runs this one resumes
  std::int64_t episode_steps = 0;     ///< online: steps of the episode in progress
  double last_train_return = NAN;     ///< online: return of the last finished training episode
};

class Run {
 public:
  Run(Agent& agent, ReplayBuffer& buffer, Env* trainEnv, Env& evalEnv, const TrainingLoopConfig& config)
      : agent_(agent),
        buffer_(buffer),
        trainEnv_(trainEnv),
        evalEnv_(evalEnv),
        config_(config),
        dir_(config.out_dir),
        actionRng_(config.seed + 7) {
    checkTrainingLoopConfig(config_);
    fs::create_directories(dir_ / "snapshots");
    if (config_.resume && fs::exists(dir_ / "checkpoint.h5")) restore();
    log_ = std::make_unique<TrainingLog>((dir_ / "curve.csv").string(), (dir_ / "curve.json").string(),
                                         agent_.algorithm() + " " + config_.env_name, config_.total_steps,
                                         config_.resume, state_.step + 1);
    log_->setPrinting(config_.print_progress);
  }

  TrainingSummary run() {
    if (!resumed_) agent_.policy().seedNoise(config_.seed + 11);  // a resumed agent brought its noise back
    if (trainEnv_ != nullptr) {
      const std::int64_t episodeSteps = state_.episode_steps;
      startEpisode();
      if (episodeSteps > 0) replayEpisode(episodeSteps);
    }
    log_->progress(state_.step, "starting", 0.0, true);
    report(TrainingLoopProgress::Event::Started);
    while (state_.step < config_.total_steps) {
      if (config_.progress.stopRequested()) {
        // Between two steps agent, buffer and counters agree: a resumed run continues from this step.
        checkpoint();
        log_->progress(state_.step, "stopped, checkpoint written", 0.0, true);
        report(TrainingLoopProgress::Event::Stopped);
        summary_.stopped = true;
        return finish();
      }
      if (trainEnv_ != nullptr) envStep();
      ++state_.step;
      if (buffer_.size() >= std::max<std::int64_t>(trainEnv_ ? config_.warmup_steps : 1, config_.batch_size)) {
        buffer_.sample(config_.batch_size, batch_);
        agent_.update(batch_);
      }
      if (state_.step % config_.eval_every == 0) evaluate();
      if (state_.step % config_.checkpoint_every == 0) checkpoint();
      if (log_->progress(state_.step, status(), config_.progress_seconds))
        report(TrainingLoopProgress::Event::Progress);
    }
    if (state_.step % config_.eval_every != 0 || summary_.last_evaluation.returns.empty()) evaluate();
    checkpoint();
    saveActor(dir_ / "actor_final.h5");
    log_->progress(state_.step, status(), 0.0, true);
    report(TrainingLoopProgress::Event::Finished);
    return finish();
  }

 private:
  TrainingSummary finish() {
    summary_.steps = state_.step;
    summary_.best_score = state_.best_score;
    summary_.best_step = state_.best_step;
    summary_.wall_seconds = wallSeconds();
    return summary_;
  }

  /// Training time so far, over every resumed segment: a complete run's wall time even when it was stopped.
  double wallSeconds() const {
    return state_.earlier_wall_seconds +
           std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count();
  }

  void report(TrainingLoopProgress::Event event) const {
    if (!config_.progress.report) return;
    TrainingLoopProgress progress;
    progress.event = event;
    progress.step = state_.step;
    progress.total_steps = config_.total_steps;
    progress.steps_per_second = log_->stepsPerSecond(state_.step);
    progress.metrics = agent_.lastMetrics();
    if (lastEvaluationStep_ >= 0) {
      progress.evaluation = &summary_.last_evaluation;
      progress.evaluation_step = lastEvaluationStep_;
    }
    progress.best_score = state_.best_score;
    progress.best_step = state_.best_step;
    config_.progress.tell(progress);
  }

  void startEpisode() {
    observation_ = trainEnv_->reset(config_.seed + 10000 + static_cast<std::uint64_t>(state_.episodes));
    episodeReturn_ = 0.0;
    state_.episode_steps = 0;
  }

  /// A resumed online run: the env back where the checkpoint left the episode in progress, by stepping it
  /// again with the episode's actions from the replay buffer (same reset seed and actions give the same
  /// bits). Without them (no replay.h5, or a ring too small to hold the episode) it starts a new one.
  void replayEpisode(std::int64_t steps) {
    bool replayed = buffer_.size() >= steps;
    for (std::int64_t age = steps - 1; replayed && age >= 0; --age) {
      const StepResult result = trainEnv_->step(buffer_.recentAction(age));
      replayed = result.observation == buffer_.recentNextState(age) && !result.terminated && !result.truncated;
      episodeReturn_ += result.reward;
      observation_ = result.observation;
      ++state_.episode_steps;
    }
    if (replayed) return;
    std::fprintf(stderr,
                 "resume: could not replay the %ld steps of the episode in progress from the replay "
                 "buffer; a new episode starts (not bit-identical to an uninterrupted run)\n",
                 long(steps));
    startEpisode();
  }

  void envStep() {
    const VectorF* action = nullptr;
    if (state_.step < config_.warmup_steps) {
      randomAction_.resize(trainEnv_->actionDim());
      const VectorF low = trainEnv_->actionLow(), high = trainEnv_->actionHigh();
      for (int j = 0; j < trainEnv_->actionDim(); ++j) {
        randomAction_(j) = std::uniform_real_distribution<float>(low(j), high(j))(actionRng_);
      }
      action = &randomAction_;
    } else {
      action = &agent_.policy().act(observation_, ActionMode::Stochastic);
    }
    StepResult result = trainEnv_->step(*action);
    buffer_.add(observation_, *action, static_cast<float>(result.reward), result.observation, result.terminated);
    episodeReturn_ += result.reward;
    observation_.swap(result.observation);
    ++state_.episode_steps;
    if (result.terminated || result.truncated) {
      state_.last_train_return = episodeReturn_;
      ++state_.episodes;
      startEpisode();
    }
  }

  void evaluate() {
    const EvaluationResult eval =
        evaluatePolicy(evalEnv_, agent_.policy(), config_.eval_episodes, config_.seed, ActionMode::Deterministic);
    summary_.last_evaluation = eval;
    lastEvaluationStep_ = state_.step;
    const double score = eval.has_normalized ? eval.mean_normalized : eval.mean_return;
    std::vector<std::pair<std::string, double>> row = {
        {"updates", static_cast<double>(agent_.updates())},
        {"episodes", static_cast<double>(state_.episodes)},
        {"wall_seconds", wallSeconds()},
        {"steps_per_second", log_->stepsPerSecond(state_.step)},
        {"eval_return_mean", eval.mean_return},
        {"eval_return_std", eval.std_return},
        {"eval_normalized_mean", eval.has_normalized ? eval.mean_normalized : NAN},
        {"eval_normalized_std", eval.has_normalized ? eval.std_normalized : NAN},
        {"train_episode_return", state_.last_train_return}};
    for (const auto& metric : lastMetrics()) row.push_back(metric);
    log_->record(state_.step, row);
    char name[64];
    std::snprintf(name, sizeof name, "actor_%09ld.h5", long(state_.step));
    saveActor(dir_ / "snapshots" / name);
    if (score > state_.best_score) {
      state_.best_score = score;
      state_.best_step = state_.step;
      saveActor(dir_ / "actor_best.h5");
    }
    report(TrainingLoopProgress::Event::Evaluation);
  }

  void saveActor(const fs::path& path) const {
    PolicyInfo info;
    info.algorithm = agent_.algorithm();
    info.env = config_.env_name;
    info.training_step = state_.step;
    info.source = config_.command;
    info.normalizer = agent_.stateNormalizer();
    const EvaluationResult& eval = summary_.last_evaluation;
    if (!eval.returns.empty()) {
      info.notes["eval_step"] = std::to_string(state_.step);
      info.notes["eval_episodes"] = std::to_string(eval.returns.size());
      info.notes["eval_return_mean"] = std::to_string(eval.mean_return);
      info.notes["eval_return_std"] = std::to_string(eval.std_return);
      if (eval.has_normalized) info.notes["eval_normalized_mean"] = std::to_string(eval.mean_normalized);
    }
    savePolicyFile(path.string(), agent_.policy(), info);
  }

  /// The agent's last losses; a run resumed at its last step, before any update, reports the checkpoint's (in
  /// its evaluation row and its final checkpoint), which the agent alone may not know (TD3+BC's critic loss).
  std::vector<std::pair<std::string, double>> lastMetrics() const {
    const bool updated = agent_.updates() != restoredUpdates_ || restoredMetrics_.empty();
    return updated ? agent_.lastMetrics() : restoredMetrics_;
  }

  /// checkpoint.h5 and (online) replay.h5, a pair from the same step whenever the process dies: the new
  /// replay is written as replay.h5.new and takes replay.h5's name only once the checkpoint it belongs
  /// with is in place (restore() finishes that rename after a kill between the two).
  void checkpoint() const {
    ModelState state;
    agent_.saveCheckpoint(state);
    state.attributes["loop/step"] = std::to_string(state_.step);
    state.attributes["loop/episodes"] = std::to_string(state_.episodes);
    state.setNumber("loop/best_score", state_.best_score);  // every digit: later scores are compared with it
    state.attributes["loop/best_step"] = std::to_string(state_.best_step);
    state.attributes["loop/wall_seconds"] = std::to_string(wallSeconds());
    state.attributes["loop/env"] = config_.env_name;
    state.attributes["loop/seed"] = std::to_string(config_.seed);
    state.attributes["loop/command"] = config_.command;
    for (const auto& [name, value] : lastMetrics()) state.setNumber("loop/metric/" + name, value);
    const bool replay = trainEnv_ != nullptr && config_.save_replay;
    if (trainEnv_ != nullptr) {
      state.attributes["loop/episode_steps"] = std::to_string(state_.episode_steps);
      state.setNumber("loop/last_train_return", state_.last_train_return);
      std::ostringstream rng;
      rng << actionRng_;
      state.attributes["loop/action_rng"] = rng.str();
    } else {
      buffer_.saveSampler(state);  // online runs keep it in replay.h5
    }
    if (replay) {
      ModelState transitions;
      buffer_.save(transitions);
      transitions.attributes["loop/step"] = state.attributes["loop/step"];
      writeModelFile(pendingReplayPath(), transitions);
    }
    writeModelFile((dir_ / "checkpoint.h5").string(), state);
    if (replay) fs::rename(pendingReplayPath(), dir_ / "replay.h5");
  }

  fs::path pendingReplayPath() const { return dir_ / "replay.h5.new"; }

  void restore() {
    const std::string path = (dir_ / "checkpoint.h5").string();
    const ModelState state = readModelFile(path);
    try {
      agent_.loadCheckpoint(state);
      state_.step = std::stoll(state.attribute("loop/step"));
      state_.episodes = std::stoll(state.attribute("loop/episodes"));
      state_.best_score = std::stod(state.attribute("loop/best_score"));
      state_.best_step = std::stoll(state.attribute("loop/best_step"));
      // Offline checkpoints from before the sampler was kept resume with a fresh one.
      if (trainEnv_ == nullptr && state.attributes.count("replay/rng")) buffer_.loadSampler(state);
      // Checkpoints from before wall time was kept start their count at the resume.
      if (state.attributes.count("loop/wall_seconds")) {
        state_.earlier_wall_seconds = std::stod(state.attribute("loop/wall_seconds"));
      }
      // Online checkpoints from before the episode in progress was kept start a new episode.
      if (trainEnv_ != nullptr && state.attributes.count("loop/action_rng")) {
        state_.episode_steps = std::stoll(state.attribute("loop/episode_steps"));
        state_.last_train_return = state.number("loop/last_train_return");
        std::istringstream rng(state.attribute("loop/action_rng"));
        rng >> actionRng_;
        if (!rng) throw Error("attribute 'loop/action_rng' is not a saved random state");
      }
    } catch (const std::exception& e) {
      throw Error(path + ": " + e.what());
    }
    resumed_ = true;
    restoredUpdates_ = agent_.updates();
    for (const auto& [name, value] : agent_.lastMetrics())  // the agent's metric names, in its order
      if (state.attributes.count("loop/metric/" + name))
        restoredMetrics_.emplace_back(name, state.number("loop/metric/" + name));
    if (trainEnv_ != nullptr) restoreReplay(state.attribute("loop/step"));
    std::fprintf(stderr, "resumed %s at step %ld (%ld updates, replay %ld transitions)\n", path.c_str(),
                 long(state_.step), long(agent_.updates()), long(buffer_.size()));
  }

  /// The replay buffer saved with the checkpoint of `step`: replay.h5, or replay.h5.new if the process
  /// died after the checkpoint was written but before that file was renamed (a replay.h5.new of another
  /// step is an unfinished checkpoint's, removed). A replay of another step is loaded with a warning.
  void restoreReplay(const std::string& step) {
    const fs::path replay = dir_ / "replay.h5";
    std::optional<ModelState> transitions;
    if (fs::exists(pendingReplayPath())) {
      transitions = readModelFile(pendingReplayPath().string());
      if (transitions->attributes["loop/step"] == step) {
        fs::rename(pendingReplayPath(), replay);
      } else {
        transitions.reset();
        fs::remove(pendingReplayPath());
      }
    }
    if (!transitions && fs::exists(replay)) transitions = readModelFile(replay.string());
    if (!transitions) return;
    const auto saved = transitions->attributes.find("loop/step");
    if (saved != transitions->attributes.end() && saved->second != step)
      std::fprintf(stderr,
                   "resume: %s holds the replay buffer of step %s, the checkpoint is of step %s (not "
                   "bit-identical to an uninterrupted run)\n",
                   replay.c_str(), saved->second.c_str(), step.c_str());
    buffer_.load(*transitions);
  }

  std::string status() const {
    char text[160];
    const EvaluationResult& eval = summary_.last_evaluation;
    if (eval.returns.empty()) {
      std::snprintf(text, sizeof text, "buffer %ld", long(buffer_.size()));
    } else {
      std::snprintf(text, sizeof text, "last eval return %.1f (normalised %.1f), best %.1f at %ld", eval.mean_return,
                    eval.has_normalized ? eval.mean_normalized : NAN, state_.best_score, long(state_.best_step));
    }
    return text;
  }

  Agent& agent_;
  ReplayBuffer& buffer_;
  Env* trainEnv_;
  Env& evalEnv_;
  TrainingLoopConfig config_;
  fs::path dir_;
  std::mt19937_64 actionRng_;
  std::unique_ptr<TrainingLog> log_;
  LoopState state_;
  TrainingSummary summary_;
  TransitionBatch batch_;
  VectorF observation_, randomAction_;
  double episodeReturn_ = 0.0;
  bool resumed_ = false;                                         ///< restored from a checkpoint
  std::int64_t restoredUpdates_ = -1;                            ///< the agent's updates when restored
  std::vector<std::pair<std::string, double>> restoredMetrics_;  ///< its last losses, as the checkpoint kept them
  std::int64_t lastEvaluationStep_ = -1;  ///< step of summary_.last_evaluation; -1 before the first
  std::chrono::steady_clock::time_point started_ = std::chrono::steady_clock::now();
};

}  // namespace

void checkTrainingLoopConfig(const TrainingLoopConfig& config) {
  const auto positive = [](const char* name, std::int64_t value) {
    if (value < 1) throw Error(std::string("training: ") + name + " must be positive, got " + std::to_string(value));
  };
  positive("total_steps", config.total_steps);
  positive("eval_every", config.eval_every);
  positive("eval_episodes", config.eval_episodes);
  positive("checkpoint_every", config.checkpoint_every);
  positive("batch_size", config.batch_size);
  if (config.warmup_steps < 0) throw Error("training: warmup_steps must not be negative");
  if (config.out_dir.empty()) throw Error("training: no output directory given");
}

TrainingSummary runTraining(Agent& agent, ReplayBuffer& buffer, Env* trainEnv, Env& evalEnv,
                            const TrainingLoopConfig& config) {
  return Run(agent, buffer, trainEnv, evalEnv, config).run();
}

}  // namespace corimp
