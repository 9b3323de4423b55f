// D4RL normalised score: 0 at the random reference, 100 at the expert reference, linear between.
#include <gtest/gtest.h>

#include <string>

#include "corimp/data/error.h"
#include "corimp/metrics/d4rl_score.h"

namespace corimp {
namespace {

TEST(D4rlScore, ReferencesAreD4rls) {
  EXPECT_EQ(d4rlReference("halfcheetah").random_return, -280.178953);
  EXPECT_EQ(d4rlReference("halfcheetah").expert_return, 12135.0);
  EXPECT_EQ(d4rlReference("hopper").random_return, -20.272305);
  EXPECT_EQ(d4rlReference("hopper").expert_return, 3234.3);
  EXPECT_EQ(d4rlReference("walker2d").random_return, 1.629008);
  EXPECT_EQ(d4rlReference("walker2d").expert_return, 4592.3);
}

TEST(D4rlScore, ZeroAtRandomHundredAtExpert) {
  for (const std::string& env : d4rlTasks()) {
    SCOPED_TRACE(env);
    const D4rlReference ref = d4rlReference(env);
    EXPECT_NEAR(d4rlNormalizedScore(env, ref.random_return), 0.0, 1e-12);
    EXPECT_NEAR(d4rlNormalizedScore(env, ref.expert_return), 100.0, 1e-12);
    EXPECT_NEAR(d4rlNormalizedScore(env, 0.5 * (ref.random_return + ref.expert_return)), 50.0, 1e-9);
  }
  // A published number: TD3+BC hopper-medium 59.3 corresponds to a return of about 1910.
  EXPECT_NEAR(d4rlNormalizedScore("hopper", 1909.9), 59.3, 0.01);
}

TEST(D4rlScore, UnknownEnvListsValidNames) {
  try {
    d4rlNormalizedScore("ant", 0.0);
    FAIL() << "expected Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("'ant'"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("halfcheetah, hopper, walker2d"), std::string::npos);
  }
}

}  // namespace
}  // namespace corimp
