// MujocoEnv against Gym's locomotion rules: sizes, reward terms, termination, time limit, reset noise,
// action clipping, determinism and random-policy returns, on our models in models/ (test_gym_golden
// compares whole trajectories with Gym's own XML).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <random>
#include <string>

#include "corimp/data/error.h"
#include "corimp/sim/locomotion_task.h"
#include "corimp/sim/make_env.h"
#include "corimp/sim/mujoco_env.h"
#include "test_fixtures.h"

namespace corimp {
namespace {

using test::errorOf;

VectorF randomAction(std::mt19937_64& rng, int dim, float low = -1.0f, float high = 1.0f) {
  std::uniform_real_distribution<float> uniform(low, high);
  VectorF action(dim);
  for (int i = 0; i < dim; ++i) action[i] = uniform(rng);
  return action;
}

// Mean undiscounted return of a uniformly random policy over `episodes` full episodes.
double randomPolicyReturn(MujocoEnv& env, int episodes, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  double total = 0.0;
  for (int e = 0; e < episodes; ++e) {
    env.reset(seed + e);
    StepResult result;
    do {
      env.step(randomAction(rng, env.actionDim()), result);
      total += result.reward;
    } while (!result.terminated && !result.truncated);
  }
  return total / episodes;
}

TEST(MujocoEnv, SizesMatchGym) {
  struct Expected {
    const char* name;
    int obs, act, nq, nv;
    double dt;
  };
  for (const Expected& x : {Expected{"halfcheetah", 17, 6, 9, 9, 0.05}, Expected{"hopper", 11, 3, 6, 6, 0.008},
                            Expected{"walker2d", 17, 6, 9, 9, 0.008}}) {
    SCOPED_TRACE(x.name);
    auto env = makeEnv(x.name);
    EXPECT_EQ(env->name(), x.name);
    EXPECT_EQ(env->observationDim(), x.obs);
    EXPECT_EQ(env->actionDim(), x.act);
    EXPECT_EQ(env->qpos().size(), x.nq);
    EXPECT_EQ(env->qvel().size(), x.nv);
    EXPECT_NEAR(env->dt(), x.dt, 1e-12);
    EXPECT_EQ(env->reset(0).size(), x.obs);
    EXPECT_TRUE(env->actionLow().isConstant(-1.0f));
    EXPECT_TRUE(env->actionHigh().isConstant(1.0f));
  }
}

// MuJoCo reports warnings through this hook (load-time ones also go to the error buffer).
int g_warnings = 0;
void countWarning(const char*) { ++g_warnings; }

TEST(MujocoEnv, ModelsLoadAndStepWithoutWarnings) {
  g_warnings = 0;
  void (*previous)(const char*) = mju_user_warning;
  mju_user_warning = countWarning;
  for (const std::string& name : locomotionTaskNames()) {
    SCOPED_TRACE(name);
    auto env = makeEnv(name);
    std::mt19937_64 rng(7);
    env->reset(7);
    StepResult result;
    for (int t = 0; t < 500; ++t) {
      env->step(randomAction(rng, env->actionDim()), result);
      if (result.terminated) env->reset(t);
    }
    EXPECT_EQ(env->warningCount(), 0);
  }
  mju_user_warning = previous;
  EXPECT_EQ(g_warnings, 0);
}

TEST(MujocoEnv, BodyInertiaIsThatOfMujoco20) {
  // MuJoCo < 2.1.2 (what D4RL ran) gave a capsule of radius r and length L the mass and inertia of a
  // cylinder of length L + r. Hopper masses of that era, as published: 3.53429174, 3.92699082,
  // 2.71433605, 5.0893801 kg (torso, thigh, leg, foot); tolerance 1e-6 kg (printed digits).
  const mjModel& hopper = makeEnv("hopper")->model();
  const double expected[] = {3.53429174, 3.92699082, 2.71433605, 5.0893801};
  for (int b = 1; b <= 4; ++b) EXPECT_NEAR(hopper.body_mass[b], expected[b - 1], 1e-6) << b;
  // Thigh: r = 0.05, L = 0.45, so a cylinder of length 0.5: I_axis = m r²/2, I_across = m (3r² + H²)/12.
  const double m = hopper.body_mass[2];
  EXPECT_NEAR(hopper.body_inertia[3 * 2 + 0], m * (3 * 0.05 * 0.05 + 0.5 * 0.5) / 12, 1e-9);
  EXPECT_NEAR(hopper.body_inertia[3 * 2 + 2], m * 0.05 * 0.05 / 2, 1e-9);

  // Walker2d feet: r = 0.06, L = 0.2, density 1000: 1000 π r² (L + r).
  const mjModel& walker = makeEnv("walker2d")->model();
  EXPECT_NEAR(walker.body_mass[4], 1000 * M_PI * 0.06 * 0.06 * 0.26, 1e-6);
  EXPECT_NEAR(walker.body_mass[7], walker.body_mass[4], 1e-12);

  // HalfCheetah keeps Gym's settotalmass of 14 kg.
  EXPECT_NEAR(mj_getTotalmass(&makeEnv("halfcheetah")->model()), 14.0, 1e-9);
}

TEST(MujocoEnv, BadModelFilesGiveErrorsNamingTheFile) {
  LocomotionTask missing = hopperTask();
  missing.model_path = "/nonexistent/hopper.xml";
  EXPECT_NE(errorOf([&] { MujocoEnv env(missing); }).find("/nonexistent/hopper.xml"), std::string::npos);

  const std::string broken_path = testing::TempDir() + "corimp_broken_model.xml";
  std::ofstream(broken_path) << "<mujoco><worldbody><body><geom type='capsule'/></body></worldbody>";
  LocomotionTask broken = hopperTask();
  broken.model_path = broken_path;
  const std::string message = errorOf([&] { MujocoEnv env(broken); });
  EXPECT_NE(message.find(broken_path), std::string::npos);
  EXPECT_EQ(message.find('\n'), std::string::npos) << "errors are one line";

  // The cheetah model is a valid file but not a hopper.
  LocomotionTask mismatched = hopperTask();
  mismatched.model_path = halfCheetahTask().model_path;
  EXPECT_NE(errorOf([&] { MujocoEnv env(mismatched); }).find("expected nq=6 nv=6 nu=3"), std::string::npos);
}

TEST(MujocoEnv, UnknownNameListsValidNames) {
  const std::string message = errorOf([] { makeEnv("ant"); });
  EXPECT_NE(message.find("'ant'"), std::string::npos);
  EXPECT_NE(message.find("halfcheetah, hopper, walker2d"), std::string::npos);
}

TEST(MujocoEnv, ObservationIsQposWithoutRootXThenClippedQvel) {
  for (const std::string& name : locomotionTaskNames()) {
    SCOPED_TRACE(name);
    auto env = makeEnv(name);
    env->reset(3);
    // Velocities beyond ±10 show whether the task clips them (Hopper, Walker2d) or not (HalfCheetah).
    VectorD qpos = env->qpos();
    VectorD qvel = VectorD::LinSpaced(env->qvel().size(), -30.0, 30.0);
    env->setState(qpos, qvel);
    VectorF obs;
    env->observe(obs);
    const double clip = name == "halfcheetah" ? INFINITY : 10.0;
    const int positions = static_cast<int>(qpos.size()) - 1;
    for (int i = 0; i < positions; ++i) EXPECT_EQ(obs[i], static_cast<float>(qpos[i + 1])) << i;
    for (int i = 0; i < qvel.size(); ++i) {
      EXPECT_EQ(obs[positions + i], static_cast<float>(std::clamp(qvel[i], -clip, clip))) << i;
    }
  }
}

TEST(MujocoEnv, RewardTermsRecomputedFromState) {
  // reward = w_fwd (x_after − x_before)/dt + alive − w_ctrl |a|², to double rounding (1e-9).
  for (const std::string& name : locomotionTaskNames()) {
    SCOPED_TRACE(name);
    auto env = makeEnv(name);
    const LocomotionTask& task = env->task();
    std::mt19937_64 rng(11);
    env->reset(11);
    for (int t = 0; t < 20; ++t) {
      const VectorF action = randomAction(rng, env->actionDim());
      const double x_before = env->qpos()[0];
      const StepResult result = env->step(action);
      const double x_after = env->qpos()[0];
      EXPECT_EQ(env->rootX(), x_after);
      const double action_sq = action.cast<double>().squaredNorm();
      const double expected =
          (x_after - x_before) / env->dt() + task.healthy_reward - task.ctrl_cost_weight * action_sq;
      EXPECT_NEAR(result.reward, expected, 1e-9) << "step " << t;
      if (result.terminated) break;
    }
  }
  EXPECT_EQ(halfCheetahTask().ctrl_cost_weight, 0.1);
  EXPECT_EQ(halfCheetahTask().healthy_reward, 0.0);
  EXPECT_EQ(hopperTask().ctrl_cost_weight, 1e-3);
  EXPECT_EQ(walker2dTask().healthy_reward, 1.0);
}

TEST(MujocoEnv, ActionsAreClippedBeforeControlAndCost) {
  // An action of ±5 must act (and cost) exactly like ±1 from the same state.
  for (const std::string& name : locomotionTaskNames()) {
    SCOPED_TRACE(name);
    auto wide = makeEnv(name);
    auto unit = makeEnv(name);
    wide->reset(5);
    unit->reset(5);
    std::mt19937_64 rng(5);
    for (int t = 0; t < 10; ++t) {
      const VectorF action = randomAction(rng, wide->actionDim(), -5.0f, 5.0f);
      const StepResult a = wide->step(action);
      const StepResult b = unit->step(action.cwiseMax(-1.0f).cwiseMin(1.0f));
      EXPECT_EQ(a.reward, b.reward);
      EXPECT_EQ(a.observation, b.observation);
      if (a.terminated) break;
    }
  }
}

TEST(MujocoEnv, BadActionsAndOrderGiveErrors) {
  auto env = makeEnv("hopper");
  EXPECT_NE(errorOf([&] { env->step(VectorF::Zero(3)); }).find("call reset()"), std::string::npos);
  env->reset(0);
  EXPECT_NE(errorOf([&] { env->step(VectorF::Zero(6)); }).find("expected 3"), std::string::npos);
  VectorF nan_action = VectorF::Zero(3);
  nan_action[1] = NAN;
  EXPECT_NE(errorOf([&] { env->step(nan_action); }).find("action[1]"), std::string::npos);
  EXPECT_NE(errorOf([&] { env->setState(VectorD::Zero(5), VectorD::Zero(6)); }).find("expected 6 / 6"),
            std::string::npos);
}

TEST(MujocoEnv, HopperTerminationRules) {
  auto env = makeEnv("hopper");
  env->reset(1);
  EXPECT_TRUE(env->healthy());
  const VectorD qpos0 = env->qpos();
  const VectorD qvel0 = env->qvel();
  // Each case breaks one rule of Gym's Hopper: height > 0.7, |angle| < 0.2, |state[2:]| < 100.
  auto healthyWith = [&](int index, double value, bool velocity) {
    VectorD qpos = qpos0, qvel = qvel0;
    (velocity ? qvel : qpos)[index] = value;
    env->setState(qpos, qvel);
    return env->healthy();
  };
  EXPECT_TRUE(healthyWith(1, 0.71, false));
  EXPECT_FALSE(healthyWith(1, 0.69, false));
  EXPECT_TRUE(healthyWith(1, 5.0, false)) << "no upper height limit";
  EXPECT_TRUE(healthyWith(2, 0.19, false));
  EXPECT_FALSE(healthyWith(2, 0.21, false));
  EXPECT_FALSE(healthyWith(2, -0.21, false));
  EXPECT_FALSE(healthyWith(3, 101.0, false)) << "a joint angle outside ±100";
  EXPECT_TRUE(healthyWith(0, 99.0, true)) << "root x velocity counts, 99 is inside";
  EXPECT_FALSE(healthyWith(0, 101.0, true)) << "unclipped velocities are checked";
  EXPECT_FALSE(healthyWith(4, -NAN, true));
  EXPECT_TRUE(healthyWith(0, 1e6, false)) << "root x itself is not checked";

  // Stepping from a fallen state terminates, pays the alive bonus, and ends the episode.
  env->reset(1);
  VectorD fallen = qpos0;
  fallen[1] = 0.5;
  env->setState(fallen, qvel0);
  const double x_before = env->rootX();
  const StepResult result = env->step(VectorF::Zero(3));
  EXPECT_TRUE(result.terminated);
  EXPECT_FALSE(result.truncated);
  EXPECT_NEAR(result.reward, (env->rootX() - x_before) / env->dt() + 1.0, 1e-9);
  EXPECT_THROW(env->step(VectorF::Zero(3)), Error);
}

TEST(MujocoEnv, Walker2dTerminationRules) {
  auto env = makeEnv("walker2d");
  env->reset(2);
  EXPECT_TRUE(env->healthy());
  const VectorD qpos0 = env->qpos();
  const VectorD qvel0 = env->qvel();
  auto healthyWith = [&](int index, double value, bool velocity) {
    VectorD qpos = qpos0, qvel = qvel0;
    (velocity ? qvel : qpos)[index] = value;
    env->setState(qpos, qvel);
    return env->healthy();
  };
  EXPECT_TRUE(healthyWith(1, 0.81, false));
  EXPECT_FALSE(healthyWith(1, 0.79, false));
  EXPECT_TRUE(healthyWith(1, 1.99, false));
  EXPECT_FALSE(healthyWith(1, 2.01, false));
  EXPECT_TRUE(healthyWith(2, 0.99, false));
  EXPECT_FALSE(healthyWith(2, 1.01, false));
  EXPECT_FALSE(healthyWith(2, -1.01, false));
  EXPECT_TRUE(healthyWith(3, 0.5, true) && healthyWith(0, 500.0, true)) << "no state-range rule";
}

TEST(MujocoEnv, RandomPolicyFallsAndCheetahNeverTerminates) {
  // A uniformly random policy topples Hopper and Walker2d long before 1000 steps.
  for (const char* name : {"hopper", "walker2d"}) {
    SCOPED_TRACE(name);
    auto env = makeEnv(name);
    std::mt19937_64 rng(3);
    env->reset(3);
    StepResult result;
    do {
      env->step(randomAction(rng, env->actionDim()), result);
    } while (!result.terminated && !result.truncated);
    EXPECT_TRUE(result.terminated);
    EXPECT_LT(env->elapsedSteps(), 1000);
    EXPECT_FALSE(env->healthy());
  }
  // HalfCheetah on its back is still running.
  auto cheetah = makeEnv("halfcheetah");
  cheetah->reset(3);
  VectorD flipped = cheetah->qpos();
  flipped[2] = M_PI;
  cheetah->setState(flipped, cheetah->qvel());
  EXPECT_FALSE(cheetah->step(VectorF::Zero(6)).terminated);
}

TEST(MujocoEnv, TimeLimitTruncatesAtStep1000) {
  auto env = makeEnv("halfcheetah");
  env->reset(4);
  StepResult result;
  for (int t = 1; t <= 1000; ++t) {
    env->step(VectorF::Zero(6), result);
    ASSERT_FALSE(result.terminated);
    ASSERT_EQ(result.truncated, t == 1000) << "step " << t;
  }
  EXPECT_EQ(env->elapsedSteps(), 1000);
  EXPECT_THROW(env->step(VectorF::Zero(6)), Error);
  env->reset(5);
  EXPECT_EQ(env->elapsedSteps(), 0);
  EXPECT_NO_THROW(env->step(VectorF::Zero(6)));
}

TEST(MujocoEnv, ResetNoiseFollowsGym) {
  // Hopper / Walker2d: U(±5e-3) on qpos and qvel; HalfCheetah: U(±0.1) on qpos, 0.1·N(0,1) on qvel.
  for (const std::string& name : locomotionTaskNames()) {
    SCOPED_TRACE(name);
    auto env = makeEnv(name);
    const mjModel& model = env->model();
    const double scale = env->task().reset_noise_scale;
    double qvel_sq = 0.0, qvel_max = 0.0;
    int count = 0;
    for (std::uint64_t seed = 0; seed < 200; ++seed) {
      env->reset(seed);
      for (int i = 0; i < model.nq; ++i) EXPECT_LE(std::abs(env->qpos()[i] - model.qpos0[i]), scale);
      for (int i = 0; i < model.nv; ++i) {
        qvel_sq += env->qvel()[i] * env->qvel()[i];
        qvel_max = std::max(qvel_max, std::abs(env->qvel()[i]));
        ++count;
      }
    }
    const double qvel_std = std::sqrt(qvel_sq / count);
    if (name == "halfcheetah") {
      EXPECT_NEAR(qvel_std, 0.1, 0.01);  // 1800 normal draws: std error of the std ≈ 0.0017
      EXPECT_GT(qvel_max, 0.2) << "Gaussian tails reach past 2 sigma";
    } else {
      EXPECT_NEAR(qvel_std, scale / std::sqrt(3.0), 0.1 * scale);  // std of U(±s) is s/√3
      EXPECT_LE(qvel_max, scale);
    }
  }
  // rootz starts at its ref of 1.25 for the hopper.
  EXPECT_NEAR(makeEnv("hopper")->model().qpos0[1], 1.25, 1e-12);
}

TEST(MujocoEnv, SameSeedSameTrajectoryDifferentSeedDifferent) {
  for (const std::string& name : locomotionTaskNames()) {
    SCOPED_TRACE(name);
    auto a = makeEnv(name);
    auto b = makeEnv(name);
    EXPECT_EQ(a->reset(42), b->reset(42));
    EXPECT_NE(a->reset(42), b->reset(43));
    a->reset(42);
    b->reset(42);
    std::mt19937_64 rng(42);
    for (int t = 0; t < 200; ++t) {
      const VectorF action = randomAction(rng, a->actionDim());
      const StepResult ra = a->step(action);
      const StepResult rb = b->step(action);
      ASSERT_EQ(ra.observation, rb.observation) << "step " << t;
      ASSERT_EQ(ra.reward, rb.reward);
      ASSERT_EQ(ra.terminated, rb.terminated);
      if (ra.terminated) break;
    }
    // A reused env replays the episode exactly (nothing of the previous episode leaks into it).
    const double first = randomPolicyReturn(*a, 1, 9);
    EXPECT_EQ(randomPolicyReturn(*a, 1, 9), first);
  }
}

TEST(MujocoEnv, InPlaceStepReusesTheObservationBuffer) {
  // After the first step sizes it, step(action, result) writes into the same storage every time.
  auto env = makeEnv("halfcheetah");
  env->reset(6);
  StepResult result;
  const VectorF action = VectorF::Constant(6, 0.3f);
  env->step(action, result);
  const float* storage = result.observation.data();
  for (int t = 0; t < 50; ++t) {
    env->step(action, result);
    ASSERT_EQ(result.observation.data(), storage) << "step " << t;
  }
  VectorF direct;
  env->observe(direct);
  EXPECT_EQ(direct, result.observation);
}

TEST(MujocoEnv, MovedEnvKeepsItsState) {
  MujocoEnv original(hopperTask());
  const VectorF obs = original.reset(8);
  MujocoEnv moved(std::move(original));
  VectorF now;
  moved.observe(now);
  EXPECT_EQ(now, obs);
  EXPECT_FALSE(moved.step(VectorF::Zero(3)).truncated);
}

TEST(MujocoEnv, RandomPolicyReturnIsWhatTheEnvsProduce) {
  // A uniform random policy on [-1, 1], measured over many episodes of these envs (other seeds than
  // below): halfcheetah −274 ± 71 per episode (200 episodes), hopper 19.0 ± 18.0 (2000 episodes,
  // 22.6 steps long), walker2d 1.9 ± 5.7 (2000, 20.4 steps). The bounds are those means ± 4 standard
  // errors of the 20-episode means taken here, so a change of the reward, the alive bonus or the
  // health rule moves a return out of them. (D4RL's random references,
  // halfcheetah −280.18, hopper −20.27, walker2d 1.63, come from its own random policy, not this one.)
  auto cheetah = makeEnv("halfcheetah");
  const double cheetah_return = randomPolicyReturn(*cheetah, 20, 100);
  EXPECT_GT(cheetah_return, -338.0);
  EXPECT_LT(cheetah_return, -210.0);
  auto hopper = makeEnv("hopper");
  const double hopper_return = randomPolicyReturn(*hopper, 20, 100);
  EXPECT_GT(hopper_return, 3.0);
  EXPECT_LT(hopper_return, 35.0);
  auto walker = makeEnv("walker2d");
  const double walker_return = randomPolicyReturn(*walker, 20, 100);
  EXPECT_GT(walker_return, -3.2);
  EXPECT_LT(walker_return, 7.0);
  std::printf("random-policy return: halfcheetah %.1f, hopper %.1f, walker2d %.1f\n", cheetah_return, hopper_return,
              walker_return);
}

}  // namespace
}  // namespace corimp
