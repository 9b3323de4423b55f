// AgentTraining, the run train_agent and train_agent_node share, on a small Hopper-shaped dataset:
// the progress hook sees start, every evaluation and the end in step order; a stop request ends the
// run between two steps with a checkpoint and no final actor, and resume continues from that step,
// counting the training time before the stop, and IQL's cosine schedule stays that of the whole run
// across the resume; bad settings fail in the constructor, before any
// training. The settings list the tool's flags and the node's params come from names every setting
// once, and config/train.yaml documents each param.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>

#include "corimp/data/error.h"
#include "corimp/data/hdf5_dataset.h"
#include "corimp/data/model_file.h"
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
  EXPECT_NE(message(settings, *hopper).find("eval_every must be positive"), std::string::npos);
  settings = smallRun("agent_training_bad");
  settings.loop.env_name = "halfcheetah";
  EXPECT_NE(message(settings, *cheetah).find("env halfcheetah has 17 x 6"), std::string::npos);
  settings = smallRun("agent_training_bad");
  settings.algo = "sac";
  EXPECT_NE(message(settings, *hopper).find("needs an env to train in"), std::string::npos);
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
