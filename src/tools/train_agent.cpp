// train_agent --algo sac --env E --steps N --seed S --out DIR: trains an agent with the shared
// training loop (rl/training_loop.h) through rl/agent_training.h, as train_agent_node does; the flags
// are that header's list of settings, which the node reads as params. The offline algorithms (td3bc,
// iql) train from --data FILE, any D4RL-format file including corrupted and repaired ones, and write
// DIR/summary.json with the final score (mean of the last five evaluations). Ctrl-C (SIGINT) or
// SIGTERM stops between two updates after writing a checkpoint, so `--resume` continues exactly there.
#include <list>
#include <map>
#include <memory>
#include <string>
#include <type_traits>
#include <vector>

#include "corimp/data/text.h"
#include "corimp/rl/agent_training.h"
#include "corimp/sim/make_env.h"
#include "tool_support.h"

namespace {

/// \brief train_agent's flags, one per corimp::forEachAgentTrainingOption setting.
class SettingFlags {
 public:
  SettingFlags(CLI::App& app, corimp::AgentTrainingSettings& settings) {
    groups_[""] = &app;
    groups_["sac"] = app.add_option_group("sac", "SAC (--algo sac) hyper-parameters");
    groups_["td3bc"] = app.add_option_group("td3bc", "TD3+BC (--algo td3bc) hyper-parameters");
    groups_["iql"] = app.add_option_group("iql", "IQL (--algo iql) hyper-parameters");
    groups_["offline"] = app.add_option_group("offline", "offline algorithms (--algo td3bc | iql)");
    corimp::forEachAgentTrainingOption(
        settings, [this](const corimp::AgentTrainingOption& option, auto& field) { add(option, field); });
    app.get_option("--algo")->check(CLI::IsMember(corimp::agentAlgorithms()));
    app.get_option("--missing-as")->check(CLI::IsMember({"none", "nan", "zero"}));
  }

  /// Sets the list settings from their flags' text; call it after parsing.
  void finishParse() {
    for (WidthsFlag& list : lists_) *list.field = corimp::parseWidths(list.text, list.flag);
  }

 private:
  using Flag = corimp::AgentTrainingOption::Flag;

  template <class T>
  void add(const corimp::AgentTrainingOption& option, T& field) {
    if (option.kind == Flag::None) return;
    CLI::App& group = *groups_.at(option.group);
    if constexpr (std::is_same_v<T, bool>) {
      if (option.kind == Flag::Negated) {
        group
            .add_flag_callback(
                option.flag, [&field] { field = false; }, option.help)
            ->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
      } else {
        group.add_flag(option.flag, field, option.help);
      }
    } else if constexpr (std::is_same_v<T, std::vector<int>>) {  // given as "256,256"
      lists_.push_back({corimp::joinedWidths(field), &field, option.flag});
      group.add_option(option.flag, lists_.back().text, option.help)->capture_default_str();
    } else {
      CLI::Option* flag = group.add_option(option.flag, field, option.help);
      if (option.kind == Flag::Required) {
        flag->required();
      } else {
        flag->capture_default_str();
      }
    }
  }

  std::map<std::string, CLI::App*> groups_;
  struct WidthsFlag {
    std::string text;  // what the flag sets; parsed into *field by finishParse
    std::vector<int>* field;
    std::string flag;
  };
  std::list<WidthsFlag> lists_;  // a list: flags hold the text's address
};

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
  SettingFlags flags(app, settings);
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
