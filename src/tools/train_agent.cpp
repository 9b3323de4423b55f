// train_agent --algo sac --env E --steps N --seed S --out DIR: trains an agent with the shared
// training loop (rl/training_loop.h) through rl/agent_training.h, as train_agent_node does; the flags
// are that header's list of settings (registered by agent_training_flags.h), which the node reads as params. The
// offline algorithms (td3bc, iql) train from --data FILE, any D4RL-format file including corrupted and repaired ones,
// and write DIR/summary.json with the final score (mean of the last five evaluations). Ctrl-C (SIGINT) or SIGTERM stops
// between two updates after writing a checkpoint, so `--resume` continues exactly there.
#include <memory>
#include <string>

#include "agent_training_flags.h"
#include "corimp/rl/agent_training.h"
#include "corimp/sim/make_env.h"
#include "tool_support.h"

namespace {

std::string commandLine(int argc, char** argv) {
  std::string text;
  for (int i = 0; i < argc; ++i) text += (i ? " " : "") + std::string(argv[i]);
  return text;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Train an RL agent; writes the learning curve, checkpoints and actor snapshots to --out", "train_agent"};
  corimp::AgentTrainingSettings settings;
  corimp::TrainingLoopConfig& loop = settings.loop;
  corimp::tools::AgentTrainingFlags flags(app, settings);
  bool quiet = false;
  app.add_flag("--quiet", quiet, "no progress lines on stderr (by default: one every 10 s)");
  return corimp::tools::runTool(app, argc, argv, [&] {
    loop.print_progress = !quiet;
    loop.command = commandLine(argc, argv);
    flags.finishParse();
    if (settings.algo != "sac" && settings.data.empty())
      throw corimp::Error("--algo " + settings.algo + " trains offline: give --data FILE");
    const std::unique_ptr<corimp::MujocoEnv> evalEnv = corimp::makeEnv(loop.env_name);
    const std::unique_ptr<corimp::MujocoEnv> trainEnv =
        settings.algo == "sac" ? corimp::makeEnv(loop.env_name) : nullptr;
    corimp::tools::installStopHandlers();
    loop.progress.stop = [] { return corimp::tools::stopFlag().load(); };
    corimp::AgentTraining training(settings, *evalEnv, trainEnv.get());
    if (training.offline() && loop.print_progress) std::fprintf(stderr, "%s\n", training.description().c_str());
    const corimp::AgentTrainingResult result = training.run();
    const corimp::TrainingSummary& summary = result.summary;
    if (summary.stopped) {
      std::printf("%s %s: stopped at step %ld, checkpoint written; continue with --resume\n", settings.algo.c_str(),
                  loop.env_name.c_str(), long(summary.steps));
      return;
    }
    if (training.offline()) {
      const nlohmann::json& json = result.summary_json;
      std::printf("%s %s: %ld updates, final score %.1f (mean of the last %zu evaluations), best %.1f at step %ld\n",
                  settings.algo.c_str(), loop.env_name.c_str(), long(summary.steps), json["final_score"].get<double>(),
                  json["last_scores"].size(), summary.best_score, long(summary.best_step));
      return;
    }
    std::printf("%s %s: %ld steps, last eval return %.1f +- %.1f (normalised %.1f), best %.1f at step %ld\n",
                settings.algo.c_str(), loop.env_name.c_str(), long(summary.steps), summary.last_evaluation.mean_return,
                summary.last_evaluation.std_return, summary.last_evaluation.mean_normalized, summary.best_score,
                long(summary.best_step));
  });
}
