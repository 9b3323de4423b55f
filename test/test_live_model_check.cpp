// Which model files the live node refuses at start, and the one line that says why: joints other than the
// node's, states laid out otherwise (the first differing column named), a state model in delayed mode and a
// transition model in causal mode, a delayed node without a context model. And the velocity clip it takes.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "corimp/data/error.h"
#include "corimp/stream/live_model_check.h"

namespace corimp {
namespace {

/// a corimp_ctx-like model of joints j0..j2, fitted on states of base, j0..j2 less base's position (7 columns)
ModelState contextModel(double velocityClip, double contextDim = 7.0) {
  ModelState model;
  model.attributes["method"] = "corimp_ctx";
  model.attributes["joint_names"] = "j0,j1,j2";
  model.attributes["context"] = "state";
  model.setNumber("context_dim", contextDim);
  model.attributes["state_layout"] =
      makeStateLayout({"base", "j0", "j1", "j2"}, {"base"}, velocityClip, "the test's model").toText();
  return model;
}

LiveModelInputs nodeInputs(ContextMode mode = ContextMode::Causal) {
  LiveModelInputs inputs;
  inputs.modelFile = "ctx.h5";
  inputs.joints = {"j0", "j1", "j2"};
  inputs.contextTopic = "joint_states";
  inputs.layout = makeStateLayout({"base", "j0", "j1", "j2"}, {"base"}, INFINITY, "the node's");
  inputs.mode = mode;
  return inputs;
}

/// the message checkLiveModel refuses with ("" if it accepts)
std::string refusal(const ModelState& model, const LiveModelInputs& inputs) {
  try {
    checkLiveModel(model, inputs);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(LiveModelCheck, TheNodeTakesTheModelsVelocityClipUnlessItSetsOne) {
  EXPECT_EQ(checkLiveModel(contextModel(10.0), nodeInputs()).layout.velocity_clip, 10.0);
  LiveModelInputs inputs = nodeInputs();
  inputs.velocityClip = 0.5;
  EXPECT_NE(refusal(contextModel(10.0), inputs).find("velocity"), std::string::npos) << "another clip was taken";
  inputs.velocityClip = 10.0;
  EXPECT_EQ(refusal(contextModel(10.0), inputs), "");
  ModelState unrecorded = contextModel(10.0);
  unrecorded.attributes.erase("state_layout");  // older files: the width is all there is to check
  EXPECT_TRUE(std::isinf(checkLiveModel(unrecorded, nodeInputs()).layout.velocity_clip));
}

TEST(LiveModelCheck, OtherJointsOrStatesLaidOutOtherwiseAreRefusedByName) {
  LiveModelInputs inputs = nodeInputs();
  inputs.joints = {"j0", "jX", "j2"};
  EXPECT_NE(refusal(contextModel(10.0), inputs).find("does not match the joints of model ctx.h5 (j0,j1,j2)"),
            std::string::npos);
  // j0's position left out instead of base's: the same 7 columns, the first one differs
  inputs = nodeInputs();
  inputs.layout = makeStateLayout({"base", "j0", "j1", "j2"}, {"j0"}, INFINITY, "the node's");
  const std::string why = refusal(contextModel(10.0), inputs);
  EXPECT_NE(why.find("laid out otherwise"), std::string::npos) << why;
  EXPECT_NE(why.find("position:j0"), std::string::npos) << "the differing column is not named: " << why;
}

TEST(LiveModelCheck, TheContextColumnsMustBeTheModeOnes) {
  EXPECT_EQ(refusal(contextModel(10.0), nodeInputs()), "");
  const std::string transitionInCausal = refusal(contextModel(10.0, 14.0), nodeInputs());
  EXPECT_NE(transitionInCausal.find("That is a transition model (s_t, s_{t+1}): set context_mode delayed"),
            std::string::npos)
      << transitionInCausal;
  const std::string stateInDelayed = refusal(contextModel(10.0), nodeInputs(ContextMode::Delayed));
  EXPECT_NE(stateInDelayed.find("That is a state model (s_t): set context_mode causal"), std::string::npos)
      << stateInDelayed;
  EXPECT_EQ(refusal(contextModel(10.0, 14.0), nodeInputs(ContextMode::Delayed)), "");
  ModelState mean;
  mean.attributes["method"] = "mean";
  EXPECT_NE(refusal(mean, nodeInputs(ContextMode::Delayed)).find("(method mean) takes no context"), std::string::npos);
  EXPECT_EQ(refusal(mean, nodeInputs()), "") << "a model without context in causal mode";
}

TEST(LiveModelCheck, CorimpSeqRunsInTheModeItsTimeViewIsFor) {
  ModelState past = contextModel(10.0), nextStep = contextModel(10.0);
  past.attributes["method"] = nextStep.attributes["method"] = "corimp_seq";
  past.attributes["time_view"] = "past";
  nextStep.attributes["time_view"] = "next_step";  // its context is s_t at each step: 7 columns in delayed mode too
  EXPECT_EQ(refusal(past, nodeInputs()), "");
  EXPECT_EQ(refusal(nextStep, nodeInputs(ContextMode::Delayed)), "");
  EXPECT_NE(refusal(nextStep, nodeInputs()).find("set context_mode delayed, or fit with --time-view past"),
            std::string::npos);
  EXPECT_NE(refusal(past, nodeInputs(ContextMode::Delayed)).find("--time-view next_step for delayed"),
            std::string::npos);
}

TEST(LiveModelCheck, UnsetTheModeIsTheOneTheModelWasFittedFor) {
  LiveModelInputs inputs = nodeInputs();
  inputs.mode.reset();  // context_mode: model
  ModelState state = contextModel(10.0), transition = contextModel(10.0, 14.0), past = contextModel(10.0),
             nextStep = contextModel(10.0);
  transition.attributes["context"] = "transition";
  past.attributes["time_view"] = "past";
  nextStep.attributes["time_view"] = "next_step";
  EXPECT_EQ(checkLiveModel(state, inputs).mode, ContextMode::Causal);
  EXPECT_EQ(checkLiveModel(transition, inputs).mode, ContextMode::Delayed);
  EXPECT_EQ(checkLiveModel(past, inputs).mode, ContextMode::Causal);
  EXPECT_EQ(checkLiveModel(nextStep, inputs).mode, ContextMode::Delayed);
  inputs.contextTopic.clear();
  EXPECT_NE(refusal(transition, inputs).find("context_mode 'delayed' (model ctx.h5's) needs 'context_topic'"),
            std::string::npos)
      << refusal(transition, inputs);
}

}  // namespace
}  // namespace corimp
