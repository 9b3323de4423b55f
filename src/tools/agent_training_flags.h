#pragma once
// train_agent's flags, one per corimp::forEachAgentTrainingOption setting: what train_agent parses its command
// line with, and what test_experiment_plan reads an experiment's train commands back with, so a plan cannot
// write a command train_agent would read differently.

#include <CLI/CLI.hpp>
#include <list>
#include <map>
#include <string>
#include <type_traits>
#include <vector>

#include "corimp/data/hdf5_dataset.h"
#include "corimp/data/text.h"
#include "corimp/rl/agent_training.h"

namespace corimp::tools {

/// \brief Registers every flag of the table on `app`, each setting its member of `settings`.
class AgentTrainingFlags {
 public:
  AgentTrainingFlags(CLI::App& app, AgentTrainingSettings& settings) {
    groups_[""] = &app;
    groups_["online"] = app.add_option_group("online", "online algorithms (--algo sac)");
    groups_["sac"] = app.add_option_group("sac", "SAC (--algo sac) hyper-parameters");
    groups_["td3bc"] = app.add_option_group("td3bc", "TD3+BC (--algo td3bc) hyper-parameters");
    groups_["iql"] = app.add_option_group("iql", "IQL (--algo iql) hyper-parameters");
    groups_["offline"] = app.add_option_group("offline", "offline algorithms (--algo td3bc | iql)");
    forEachAgentTrainingOption(settings,
                               [this](const AgentTrainingOption& option, auto& field) { add(option, field); });
    app.get_option("--algo")->check(CLI::IsMember(agentAlgorithms()));
    app.get_option("--missing-as")->check(CLI::IsMember(missingAsNames()));
  }

  /// Sets the list settings from their flags' text; call it after parsing.
  void finishParse() {
    for (WidthsFlag& list : lists_) *list.field = parseWidths(list.text, list.flag);
  }

 private:
  using Flag = AgentTrainingOption::Flag;

  template <class T>
  void add(const AgentTrainingOption& option, T& field) {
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
      lists_.push_back({joinedWidths(field), &field, option.flag});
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

}  // namespace corimp::tools
