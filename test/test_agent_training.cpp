// AgentTraining, the run train_agent and train_agent_node share, on a small Hopper-shaped dataset:
// the progress hook sees start, every evaluation and the end in step order; a stop request ends the
// run between two steps with a checkpoint and no final actor, and resume continues from that step,
// counting the training time before the stop, and IQL's cosine schedule stays that of the whole run
// across the resume; bad settings fail in the constructor, before any
// training. The settings list the tool's flags and the node's params come from names every setting
// once, and config/train.yaml documents each param; each setting's rule refuses the values outside it,
// naming param and flag, and takes those on its edges.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <set>
#include <type_traits>

#include "corimp/data/error.h"
#include "corimp/data/hdf5_dataset.h"
#include "corimp/data/model_file.h"
#include "corimp/data/text.h"
#include "corimp/rl/agent_training.h"
#include "corimp/sim/make_env.h"
#include "test_fixtures.h"

namespace corimp {
namespace {

namespace fs = std::filesystem;
using Event = TrainingLoopProgress::Event;

AgentTrainingSettings smallRun(const std::string& name) {
  const std::string dir = test::scratchDir(name);
  AgentTrainingSettings settings;
  settings.algo = "td3bc";
  settings.data = dir + "/gappy.hdf5";
  writeDataset(settings.data, test::gappyHopperDataset(600));
  settings.td3bc.hidden = 32;
  settings.td3bc_batch = 64;
  settings.loop.env_name = "hopper";
  settings.loop.out_dir = dir + "/run";
  settings.loop.total_steps = 60;
  settings.loop.eval_every = 20;
  settings.loop.eval_episodes = 1;
  settings.loop.checkpoint_every = 1000;
  settings.loop.progress_seconds = 1e9;  // no timed progress events: the sequence below is exact
  return settings;
}

struct Seen {
  Event event;
  std::int64_t step;
  std::int64_t evaluationStep;
};

TEST(AgentTraining, ReportsStartEveryEvaluationAndTheEnd) {
  AgentTrainingSettings settings = smallRun("agent_training_events");
  std::vector<Seen> seen;
  settings.loop.progress.report = [&](const TrainingLoopProgress& p) {
    seen.push_back({p.event, p.step, p.evaluation ? p.evaluation_step : -1});
    EXPECT_EQ(p.total_steps, 60);
  };
  const std::unique_ptr<MujocoEnv> env = makeEnv("hopper");
  AgentTraining training(settings, *env, nullptr);
  const AgentTrainingResult result = training.run();
  ASSERT_EQ(seen.size(), 5u);
  const std::vector<Event> events = {Event::Started, Event::Evaluation, Event::Evaluation, Event::Evaluation,
                                     Event::Finished};
  const std::vector<std::int64_t> steps = {0, 20, 40, 60, 60}, evaluated = {-1, 20, 40, 60, 60};
  for (std::size_t i = 0; i < seen.size(); ++i) {
    EXPECT_EQ(seen[i].event, events[i]) << i;
    EXPECT_EQ(seen[i].step, steps[i]) << i;
    EXPECT_EQ(seen[i].evaluationStep, evaluated[i]) << i;
  }
  EXPECT_FALSE(result.summary.stopped);
  EXPECT_EQ(result.summary_json["steps"], 60);
  EXPECT_EQ(result.summary_json["evaluations"], 3);
  EXPECT_TRUE(fs::exists(settings.loop.out_dir + "/summary.json"));
  EXPECT_TRUE(fs::exists(settings.loop.out_dir + "/actor_final.h5"));
}

TEST(AgentTraining, StopWritesACheckpointThatResumeContinues) {
  AgentTrainingSettings settings = smallRun("agent_training_stop");
  int polls = 0;
  settings.loop.progress.stop = [&] { return ++polls > 30; };  // polled once before each step
  std::vector<Event> events;
  settings.loop.progress.report = [&](const TrainingLoopProgress& p) { events.push_back(p.event); };
  const std::unique_ptr<MujocoEnv> env = makeEnv("hopper");
  double firstSeconds = 0.0;
  {
    AgentTraining training(settings, *env, nullptr);
    const AgentTrainingResult result = training.run();
    EXPECT_TRUE(result.summary.stopped);
    EXPECT_EQ(result.summary.steps, 30);
    EXPECT_TRUE(result.summary_json.is_null()) << "no final score for an unfinished run";
    firstSeconds = result.summary.wall_seconds;
  }
  EXPECT_EQ(events.back(), Event::Stopped);
  const std::string dir = settings.loop.out_dir;
  ModelState checkpoint = readModelFile(dir + "/checkpoint.h5");
  EXPECT_EQ(checkpoint.attribute("loop/step"), "30");
  const double savedSeconds = std::stod(checkpoint.attribute("loop/wall_seconds"));
  EXPECT_GT(savedSeconds, 0.0);
  EXPECT_LE(savedSeconds, firstSeconds);
  // A long first segment, so that the resumed run's total must include it.
  checkpoint.attributes["loop/wall_seconds"] = "1000";
  writeModelFile(dir + "/checkpoint.h5", checkpoint);
  EXPECT_FALSE(fs::exists(dir + "/actor_final.h5"));
  EXPECT_FALSE(fs::exists(dir + "/summary.json"));

  settings.loop.progress.stop = nullptr;
  settings.loop.resume = true;
  std::vector<std::int64_t> steps;
  settings.loop.progress.report = [&](const TrainingLoopProgress& p) { steps.push_back(p.step); };
  const auto resumedStart = std::chrono::steady_clock::now();
  AgentTraining resumed(settings, *env, nullptr);
  const AgentTrainingResult result = resumed.run();
  const double resumedSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - resumedStart).count();
  EXPECT_FALSE(result.summary.stopped);
  EXPECT_GE(result.summary.wall_seconds, 1000.0) << "the time before the stop counts";
  EXPECT_LE(result.summary.wall_seconds, 1000.0 + resumedSeconds);
  EXPECT_DOUBLE_EQ(result.summary_json["wall_seconds"].get<double>(), result.summary.wall_seconds);
  EXPECT_EQ(result.summary.steps, 60);
  EXPECT_EQ(steps, (std::vector<std::int64_t>{30, 40, 60, 60})) << "started at the checkpoint";
  EXPECT_EQ(result.summary_json["evaluations"], 3) << "evaluation 20 from before the stop, 40 and 60 after";
}

// IQL's actor learning rate follows one cosine over the run's --steps. A run stopped and resumed must
// see the rates an uninterrupted run sees, and a resume that changes the run's length is refused
// (it would jump the rate back up mid-run).
TEST(AgentTraining, IqlCosineScheduleStaysWholeAcrossResume) {
  const auto iqlRun = [](const std::string& name) {
    AgentTrainingSettings settings = smallRun(name);
    settings.algo = "iql";
    settings.iql.hidden = 32;
    settings.iql_batch = 64;
    return settings;
  };
  const auto actorRate = [](const TrainingLoopProgress& p) {
    for (const auto& [metric, value] : p.metrics)
      if (metric == "actor_lr") return value;
    return -1.0;
  };
  const std::unique_ptr<MujocoEnv> env = makeEnv("hopper");
  std::map<std::int64_t, double> whole, resumed;
  {
    AgentTrainingSettings settings = iqlRun("iql_schedule_whole");
    settings.loop.progress.report = [&](const TrainingLoopProgress& p) { whole[p.step] = actorRate(p); };
    AgentTraining(settings, *env, nullptr).run();
  }
  AgentTrainingSettings settings = iqlRun("iql_schedule_resumed");
  int polls = 0;
  settings.loop.progress.stop = [&] { return ++polls > 30; };
  ASSERT_TRUE(AgentTraining(settings, *env, nullptr).run().summary.stopped);
  settings.loop.progress.stop = nullptr;
  settings.loop.resume = true;
  settings.loop.total_steps = 80;  // a longer run than the checkpoint's schedule
  try {
    AgentTraining(settings, *env, nullptr).run();
    ADD_FAILURE() << "a resume that stretches the cosine schedule was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("schedule spans 60 steps, this run asks for 80"), std::string::npos)
        << e.what();
  }
  settings.loop.total_steps = 60;
  settings.loop.progress.report = [&](const TrainingLoopProgress& p) { resumed[p.step] = actorRate(p); };
  AgentTraining(settings, *env, nullptr).run();

  // The rate of update 60 is the cosine at 59 of 60 actor steps: (1 + cos(pi 59 / 60)) / 2 of 3e-4.
  EXPECT_NEAR(whole.at(60), 3e-4 * (1.0 + std::cos(M_PI * 59.0 / 60.0)) / 2.0, 1e-10);
  for (const std::int64_t step : {40, 60}) {
    ASSERT_TRUE(resumed.count(step)) << "no progress event at step " << step;
    EXPECT_EQ(resumed.at(step), whole.at(step)) << "actor learning rate at step " << step;
  }
}

TEST(AgentTraining, BadSettingsFailBeforeTraining) {
  const std::unique_ptr<MujocoEnv> hopper = makeEnv("hopper"), cheetah = makeEnv("halfcheetah");
  const auto message = [](AgentTrainingSettings settings, Env& env) {
    try {
      AgentTraining training(settings, env, nullptr);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  AgentTrainingSettings settings = smallRun("agent_training_bad");
  settings.algo = "ppo";
  EXPECT_NE(message(settings, *hopper).find("algorithm 'ppo'"), std::string::npos);
  settings = smallRun("agent_training_bad");
  settings.loop.eval_every = 0;
  EXPECT_NE(message(settings, *hopper).find("eval_every (--eval-every) must be positive, got 0"), std::string::npos);
  settings = smallRun("agent_training_bad");
  settings.loop.env_name = "halfcheetah";
  EXPECT_NE(message(settings, *cheetah).find("env halfcheetah has 17 x 6"), std::string::npos);
  settings = smallRun("agent_training_bad");
  settings.algo = "sac";
  EXPECT_NE(message(settings, *hopper).find("needs an env to train in"), std::string::npos);
  // A value its rule refuses fails before the dataset is read: this one does not exist.
  settings = smallRun("agent_training_bad");
  settings.td3bc.alpha = std::nanf("");
  settings.data = "/nonexistent/gappy.hdf5";
  EXPECT_EQ(message(settings, *hopper), "td3bc_alpha (--td3bc-alpha) must be a finite number, not negative, got nan");
}

/// Values that break `rule` for a field of type T: the edges just outside it and what a typo or a bad sum gives.
template <class T>
std::vector<T> valuesBreaking(AgentTrainingOption::Rule rule) {
  using Rule = AgentTrainingOption::Rule;
  if constexpr (std::is_same_v<T, std::vector<int>>) {
    return rule == Rule::Widths ? std::vector<T>{{}, {256, 0}, {-1}} : std::vector<T>{};
  } else if constexpr (std::is_floating_point_v<T>) {
    const T nan = std::numeric_limits<T>::quiet_NaN(), inf = std::numeric_limits<T>::infinity();
    if (rule == Rule::NonNegative) return {T(-1e-6), T(-1), nan, inf, -inf};
    if (rule == Rule::Fraction) return {T(-1e-6), T(1.5), nan, inf};
    return {};
  } else if constexpr (std::is_integral_v<T> && std::is_signed_v<T>) {
    if (rule == Rule::Count) return {0, -1, std::numeric_limits<T>::min()};
    if (rule == Rule::CountOrZero) return {-1, std::numeric_limits<T>::min()};
    return {};
  } else {
    return {};
  }
}

/// Values that keep `rule`, its edges included.
template <class T>
std::vector<T> valuesKeeping(AgentTrainingOption::Rule rule) {
  using Rule = AgentTrainingOption::Rule;
  if constexpr (std::is_same_v<T, std::vector<int>>) {
    return {{1}, {64, 32, 16}};
  } else if constexpr (std::is_floating_point_v<T>) {
    if (rule == Rule::Fraction) return {T(0), T(0.5), T(1)};
    return {T(0), T(1e-30), T(1e30)};
  } else if constexpr (std::is_integral_v<T> && !std::is_same_v<T, bool>) {
    if (rule == Rule::AnyInteger) return {std::numeric_limits<T>::min(), 0, std::numeric_limits<T>::max()};
    if (rule == Rule::CountOrZero) return {0, 1, std::numeric_limits<T>::max()};
    return {1, std::numeric_limits<T>::max()};
  } else {
    return {};
  }
}

// Every setting's rule, set by the table: each value just outside it is refused with one line naming the param, the
// flag train_agent takes, the rule and the value; the values on its edges and the defaults pass. The loop covers a
// setting added to the table too, and every kind of rule must be among the table's.
TEST(AgentTrainingOptions, EveryRuleRefusesItsBadValuesNamingParamAndFlag) {
  using Rule = AgentTrainingOption::Rule;
  AgentTrainingSettings settings;
  EXPECT_NO_THROW(checkAgentTrainingSettings(settings)) << "the defaults keep every rule";
  std::set<Rule> seen;
  forEachAgentTrainingOption(settings, [&](const AgentTrainingOption& option, auto& field) {
    using T = std::decay_t<decltype(field)>;
    seen.insert(option.rule);
    if constexpr (!std::is_same_v<T, bool> && !std::is_same_v<T, std::string>) {
      EXPECT_NE(option.rule, Rule::Unchecked) << option.param << ": a number without a rule";
    }
    const T kept = field;
    const std::string names = std::string(option.param) + (option.flag ? std::string(" (") + option.flag + ")" : "");
    for (const T& bad : valuesBreaking<T>(option.rule)) {
      field = bad;
      const std::string value = settingText(bad).empty() ? "nothing" : settingText(bad);
      try {
        checkAgentTrainingSettings(settings);
        ADD_FAILURE() << option.param << " took " << value;
      } catch (const Error& e) {
        const std::string what = e.what();
        EXPECT_EQ(what.rfind(names + " must ", 0), 0u) << what;
        EXPECT_NE(what.find(", got " + value), std::string::npos) << what;
        EXPECT_EQ(what.find('\n'), std::string::npos) << what;
      }
    }
    for (const T& good : valuesKeeping<T>(option.rule)) {
      field = good;
      EXPECT_NO_THROW(checkAgentTrainingSettings(settings)) << option.param << " = " << settingText(good);
    }
    field = kept;
  });
  for (const Rule rule : {Rule::Unchecked, Rule::Count, Rule::CountOrZero, Rule::AnyInteger, Rule::NonNegative,
                          Rule::Fraction, Rule::Widths})
    EXPECT_EQ(seen.count(rule), 1u) << "no setting has rule " << static_cast<int>(rule);
}

// Each rule's words, as train_agent, train_agent_node and an experiment file say them.
TEST(AgentTrainingOptions, EachRuleSaysWhatItAsks) {
  const auto message = [](const std::function<void(AgentTrainingSettings&)>& change) {
    AgentTrainingSettings settings;
    change(settings);
    try {
      checkAgentTrainingSettings(settings);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(message([](AgentTrainingSettings& s) { s.loop.total_steps = -5; }),
            "steps (--steps) must be positive, got -5");
  EXPECT_EQ(message([](AgentTrainingSettings& s) { s.td3bc_batch = 0; }),
            "td3bc_batch (--td3bc-batch) must be positive, got 0");
  EXPECT_EQ(message([](AgentTrainingSettings& s) { s.loop.warmup_steps = -1; }),
            "warmup (--warmup) must not be negative, got -1");
  EXPECT_EQ(message([](AgentTrainingSettings& s) { s.iql.beta = -2; }),
            "iql_beta (--iql-beta) must be a finite number, not negative, got -2");
  EXPECT_EQ(message([](AgentTrainingSettings& s) { s.loop.progress_seconds = -1; }),
            "progress_period must be a finite number, not negative, got -1")
      << "a node param has no flag to name";
  EXPECT_EQ(message([](AgentTrainingSettings& s) { s.iql.expectile = 1.5f; }),
            "iql_expectile (--iql-expectile) must be a number in [0, 1], got 1.5");
  EXPECT_EQ(message([](AgentTrainingSettings& s) { s.sac.hidden_sizes = {}; }),
            "sac_hidden (--sac-hidden) must list at least one layer width, each positive, got nothing");
  EXPECT_EQ(message([](AgentTrainingSettings& s) { s.loop.seed = std::numeric_limits<std::uint64_t>::max(); }),
            "no error");
  // The first break in the table's order is the one named.
  EXPECT_EQ(message([](AgentTrainingSettings& s) {
              s.iql_batch = 0;
              s.td3bc.discount = 2;
            }),
            "td3bc_discount (--td3bc-discount) must be a number in [0, 1], got 2");
}

TEST(AgentTrainingOptions, EverySettingOnceAndDocumentedInTrainYaml) {
  // The params config/train.yaml lists under agent_training, set or commented out.
  std::ifstream yaml(std::string(CORIMP_TEST_DIR) + "/../config/train.yaml");
  ASSERT_TRUE(yaml) << "config/train.yaml";
  std::set<std::string> documented;
  bool inAgentSection = false;
  for (std::string line; std::getline(yaml, line);) {
    if (!line.empty() && line[0] != ' ' && line[0] != '#') inAgentSection = line == "agent_training:";
    const std::size_t key = line.find_first_not_of(" #"), colon = line.find(':');
    if (inAgentSection && line.rfind("  ", 0) == 0 && key != std::string::npos && colon != std::string::npos &&
        line.find(' ', key) > colon)
      documented.insert(line.substr(key, colon - key));
  }
  AgentTrainingSettings settings;
  std::set<std::string> params, flags;
  std::set<const void*> fields;
  forEachAgentTrainingOption(settings, [&](const AgentTrainingOption& option, auto& field) {
    EXPECT_TRUE(params.insert(option.param).second) << "param " << option.param << " twice";
    EXPECT_TRUE(fields.insert(&field).second) << option.param << " sets a field another setting sets";
    EXPECT_EQ(documented.count(option.param), 1u) << option.param << " is not in config/train.yaml";
    EXPECT_EQ(option.flag == nullptr, option.kind == AgentTrainingOption::Flag::None) << option.param;
    if (option.flag != nullptr) {
      EXPECT_TRUE(flags.insert(option.flag).second) << "flag " << option.flag << " twice";
      EXPECT_EQ(std::string(option.flag).rfind("--", 0), 0u) << option.flag;
    }
  });
}

}  // namespace
}  // namespace corimp
