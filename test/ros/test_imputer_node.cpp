// ImputerNode end to end on ROS topics, in this process, under a clock the test sets: observed efforts
// pass through bit-exact on all three outputs, a stale channel and a NaN one get the Mean model's value,
// a joint absent from a JointState too, a missing set CORIMP was not trained for holds the last value,
// ticks come from the max_wait window and the watchdog when inputs are late or stop (and not before the
// first input), diagnostics are published, and nothing published is NaN. corimp_ctx repairs from the state
// (context_mode causal) or, one step late, from the transition (delayed); a model with a sigma head publishes
// its std, and max_std holds a channel less sure than that; a state older than max_context_age is not repaired
// from. Found by the live fault campaign
// (test/ros/fault_campaign.test): a clock that goes back, a storming channel, a late context message.
#include <gtest/gtest.h>
#include <ros/ros.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <limits>
#include <random>

#include "node_test_support.h"
#include "corimp/data/model_file.h"
#include "corimp/data/state_layout.h"
#include "corimp/impute/context_corimp_imputer.h"
#include "corimp/impute/imputer_factory.h"
#include "corimp/ros/imputer_node.h"

namespace corimp {
namespace {

const double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string scratchFile(const std::string& name) { return test::scratchFile("test_imputer_node", name); }
std::string meanModel() { return test::meanModelFile("test_imputer_node"); }
using test::advanceClock;
using test::spinUntil;

// CORIMP on a0, a1 free, a2 = (a0 + a1) / 2, a3 = (a0 - a1) / 2; trained missing set {2, 3}.
std::string linearCorimpModel() {
  const std::string path = scratchFile("corimp.h5");
  saveImputer(*test::linearCorimp(), path);
  return path;
}

/// One ImputerNode under test in namespace `ns`, with publishers for its inputs and recorders of its outputs.
class Harness {
 public:
  /// `moreParams` sets further node params before the node starts (context_topic: joint_states, ...).
  Harness(const std::string& ns, const std::string& model, const std::vector<std::string>& joints,
          const std::string& inputType, const std::function<void(ros::NodeHandle&)>& moreParams = nullptr)
      : nh_(ns), pnh_(ns + "/imputer"), joints_(joints), inputType_(inputType) {
    pnh_.setParam("model_file", model);
    pnh_.setParam("joints", joints);
    pnh_.setParam("input_type", inputType);
    std::vector<std::string> topics;
    for (const std::string& joint : joints) topics.push_back("in/" + joint);
    pnh_.setParam("effort_topics", topics);
    pnh_.setParam("rate", 100.0);
    pnh_.setParam("stale_after", 0.005);
    pnh_.setParam("max_wait", 0.0025);
    pnh_.setParam("diagnostics_period", 0.2);
    if (moreParams) moreParams(pnh_);
    const bool context = pnh_.hasParam("context_topic");
    node_ = std::make_unique<ImputerNode>(nh_, pnh_);
    EXPECT_TRUE(node_->initialize());
    for (const std::string& topic : topics) inputs_.push_back(nh_.advertise<std_msgs::Float64>(topic, 10));
    stateInput_ = nh_.advertise<sensor_msgs::JointState>("effort_states", 10);
    contextInput_ = nh_.advertise<sensor_msgs::JointState>("joint_states", 10);
    subs_.push_back(nh_.subscribe<corimp::RepairedEffort>("repaired_effort", 100, [this](const auto& msg) {
      repaired_.push_back(*msg);
      for (double e : msg->effort) nan_ = nan_ || !std::isfinite(e);
    }));
    subs_.push_back(nh_.subscribe<sensor_msgs::JointState>("repaired_joint_states", 100, [this](const auto& msg) {
      jointStates_.push_back(*msg);
      for (double e : msg->effort) nan_ = nan_ || !std::isfinite(e);
    }));
    commands_.resize(joints.size());
    for (std::size_t j = 0; j < joints.size(); ++j) {
      subs_.push_back(
          nh_.subscribe<std_msgs::Float64>("repaired/" + joints[j] + "/command", 100, [this, j](const auto& msg) {
            commands_[j].push_back(msg->data);
            nan_ = nan_ || !std::isfinite(msg->data);
          }));
    }
    subs_.push_back(nh_.subscribe<diagnostic_msgs::DiagnosticArray>("/diagnostics", 10, [this](const auto& msg) {
      for (const auto& status : msg->status)
        if (status.name == pnh_.getNamespace() + ": live repair") diagnostics_.push_back(status);
    }));
    EXPECT_TRUE(spinUntil([this, context] {
      bool ready = stateInput_.getNumSubscribers() > 0 || inputType_ != "joint_state";
      ready = ready && (contextInput_.getNumSubscribers() > 0 || !context);
      if (inputType_ == "float64")
        for (const auto& pub : inputs_) ready = ready && pub.getNumSubscribers() > 0;
      for (const auto& sub : subs_) ready = ready && sub.getNumPublishers() > 0;
      return ready;
    }));
  }

  /// publishes `values[j]` on joint j's topic where `send[j]`
  void publish(const std::vector<double>& values, const std::vector<bool>& send) {
    for (std::size_t j = 0; j < values.size(); ++j) {
      if (!send[j]) continue;
      std_msgs::Float64 msg;
      msg.data = values[j];
      inputs_[j].publish(msg);
    }
  }
  /// `stamp`: the header stamp; zero = now
  void publishState(const std::vector<std::string>& names, const std::vector<double>& effort,
                    ros::Time stamp = ros::Time()) {
    sensor_msgs::JointState msg;
    msg.header.stamp = stamp.isZero() ? ros::Time::now() : stamp;
    msg.name = names;
    msg.effort = effort;
    stateInput_.publish(msg);
  }
  /// `stamp`: the header stamp; zero = now
  void publishContext(const std::vector<std::string>& names, const std::vector<double>& position,
                      const std::vector<double>& velocity, ros::Time stamp = ros::Time()) {
    sensor_msgs::JointState msg;
    msg.header.stamp = stamp.isZero() ? ros::Time::now() : stamp;
    msg.name = names;
    msg.position = position;
    msg.velocity = velocity;
    contextInput_.publish(msg);
  }
  /// waits for the next repaired message and its JointState and Float64 copies; returns it
  const corimp::RepairedEffort& next() {
    const std::size_t want = repaired_.size() + 1;
    EXPECT_TRUE(spinUntil([&] {
      bool all = repaired_.size() >= want && jointStates_.size() >= want;
      for (const auto& c : commands_) all = all && c.size() >= want;
      return all;
    })) << "no repaired message";
    if (repaired_.size() < want) repaired_.resize(want);
    const corimp::RepairedEffort& msg = repaired_[want - 1];
    // The JointState and the per-joint Float64 topics carry the same values.
    if (jointStates_.size() >= want) {
      EXPECT_EQ(jointStates_[want - 1].effort, msg.effort);
    }
    for (std::size_t j = 0; j < commands_.size() && commands_[j].size() >= want; ++j) {
      EXPECT_EQ(commands_[j][want - 1], msg.effort[j]);
    }
    return msg;
  }
  /// The first step: its first message ticks at once (no channel is live yet), the rest wait for
  /// max_wait; afterwards every channel counts as live. Forgets what was recorded.
  void startUp(const std::vector<double>& values) {
    publish(values, std::vector<bool>(values.size(), true));
    spinUntil([] { return false; }, 0.05);
    advanceClock(0.003);
    drain();
  }
  /// lets messages settle and forgets what was recorded so far
  void drain() {
    spinUntil([] { return false; }, 0.1);
    repaired_.clear();
    jointStates_.clear();
    for (auto& c : commands_) c.clear();
  }
  std::size_t repairedCount() const { return repaired_.size(); }
  const std::vector<corimp::RepairedEffort>& repaired() const { return repaired_; }
  const std::vector<sensor_msgs::JointState>& jointStates() const { return jointStates_; }
  bool sawNaN() const { return nan_; }
  const std::vector<diagnostic_msgs::DiagnosticStatus>& diagnostics() const { return diagnostics_; }
  /// spins until a /diagnostics status counts a non-zero `key`
  bool awaitNonZero(const std::string& key) const {
    return spinUntil([&] {
      for (const auto& status : diagnostics_)
        for (const auto& kv : status.values)
          if (kv.key == key && kv.value != "0") return true;
      return false;
    });
  }
  /// spins until a /diagnostics status message says `text` (at WARN or worse if `warning`)
  bool awaitMessage(const std::string& text, bool warning = false) const {
    return spinUntil([&] {
      for (const auto& status : diagnostics_)
        if (status.message.find(text) != std::string::npos && (!warning || status.level != 0)) return true;
      return false;
    });
  }

 private:
  ros::NodeHandle nh_;
  ros::NodeHandle pnh_;
  std::vector<std::string> joints_;
  std::string inputType_;
  std::unique_ptr<ImputerNode> node_;
  std::vector<ros::Publisher> inputs_;
  ros::Publisher stateInput_;
  ros::Publisher contextInput_;
  std::vector<ros::Subscriber> subs_;
  std::vector<corimp::RepairedEffort> repaired_;
  std::vector<sensor_msgs::JointState> jointStates_;
  std::vector<std::vector<double>> commands_;
  std::vector<diagnostic_msgs::DiagnosticStatus> diagnostics_;
  bool nan_ = false;
};

// RepairedEffort's bool[] fields are std::vector<uint8_t> in C++.
std::vector<std::uint8_t> flags(const std::vector<std::uint8_t>& bits) { return bits; }

TEST(ImputerNode, Float64InputsStaleNaNAndWatchdog) {
  Harness h("float64_case", meanModel(), {"j0", "j1", "j2"}, "float64");
  const std::vector<bool> all = {true, true, true};
  h.startUp({0.0, 0.0, 0.0});

  // All three arrive: one tick right after the last, every value bit-exact (0.1, 1/3 are not floats).
  advanceClock(0.01);
  h.publish({0.1, 1.0 / 3.0, -0.7}, all);
  const corimp::RepairedEffort& full = h.next();
  EXPECT_EQ(full.effort, (std::vector<double>{0.1, 1.0 / 3.0, -0.7}));
  EXPECT_EQ(full.observed, flags({1, 1, 1}));
  EXPECT_EQ(full.imputed, flags({0, 0, 0}));
  EXPECT_EQ(full.name, (std::vector<std::string>{"j0", "j1", "j2"}));

  // j1's message is lost: the tick waits max_wait (of wall time: the transport's, whatever the sim clock
  // does), then j1 is stale and gets its mean 0.5.
  advanceClock(0.01);
  const ros::WallTime sent = ros::WallTime::now();
  h.publish({0.2, 0.0, 0.3}, {true, false, true});
  const corimp::RepairedEffort& stale = h.next();
  EXPECT_GE((ros::WallTime::now() - sent).toSec(), 0.0025) << "ticked before max_wait";
  EXPECT_EQ(stale.effort, (std::vector<double>{0.2, 0.5, 0.3}));
  EXPECT_EQ(stale.observed, flags({1, 0, 1}));
  EXPECT_EQ(stale.imputed, flags({0, 1, 0}));

  // j2 carries NaN: a tick as soon as all arrived, j2 missing and filled with -0.25.
  advanceClock(0.007);
  h.publish({0.25, 0.75, kNaN}, all);
  const corimp::RepairedEffort& nan = h.next();
  EXPECT_EQ(nan.effort, (std::vector<double>{0.25, 0.75, -0.25}));
  EXPECT_EQ(nan.observed, flags({1, 1, 0}));
  EXPECT_EQ(nan.imputed, flags({0, 0, 1}));

  // Inputs stop: the watchdog still ticks (1.5 / rate later), every channel stale, all means.
  advanceClock(0.02);
  const corimp::RepairedEffort& silent = h.next();
  EXPECT_EQ(silent.effort, (std::vector<double>{0.5, 0.5, -0.25}));
  EXPECT_EQ(silent.observed, flags({0, 0, 0}));
  EXPECT_EQ(silent.imputed, flags({1, 1, 1}));

  EXPECT_TRUE(spinUntil([&] { return !h.diagnostics().empty(); }));
  const diagnostic_msgs::DiagnosticStatus& status = h.diagnostics().back();
  std::vector<std::string> keys;
  for (const auto& kv : status.values) keys.push_back(kv.key);
  for (const char* key : {"ticks", "fallback ticks", "latency mean s", "latency max s", "j1 drop rate"})
    EXPECT_NE(std::find(keys.begin(), keys.end(), key), keys.end()) << key;
  EXPECT_FALSE(h.sawNaN());
}

TEST(ImputerNode, JointStateInputAbsentJoint) {
  Harness h("joint_state_case", meanModel(), {"j0", "j1", "j2"}, "joint_state");
  // Before any input, the watchdog publishes nothing (no command for a robot not yet commanded).
  advanceClock(0.05);
  spinUntil([] { return false; }, 0.05);
  EXPECT_EQ(h.repairedCount(), 0u);
  // Names in another order, j1 absent: j0 and j2 pass through by name, j1 gets its mean.
  advanceClock(0.01);
  // stamped by its sender's clock, here 3 s behind ours: the repair carries that stamp, not the tick's time
  const ros::Time sent = ros::Time::now() - ros::Duration(3.0);
  h.publishState({"j2", "other", "j0"}, {-0.3, 9.0, 0.1}, sent);
  const corimp::RepairedEffort& absent = h.next();
  EXPECT_EQ(absent.header.stamp, sent);
  EXPECT_EQ(h.jointStates().back().header.stamp, sent);
  EXPECT_EQ(absent.effort, (std::vector<double>{0.1, 0.5, -0.3}));
  EXPECT_EQ(absent.observed, flags({1, 0, 1}));
  EXPECT_EQ(absent.imputed, flags({0, 1, 0}));
  // An effort array shorter than the name list: the joints without an effort are absent too.
  advanceClock(0.01);
  h.publishState({"j0", "j1", "j2"}, {0.4});
  const corimp::RepairedEffort& shorter = h.next();
  EXPECT_EQ(shorter.effort, (std::vector<double>{0.4, 0.5, -0.25}));
  EXPECT_EQ(shorter.observed, flags({1, 0, 0}));
  EXPECT_FALSE(h.sawNaN());
}

TEST(ImputerNode, CorimpUnknownMissingSetFallsBackToHoldLastValue) {
  Harness h("corimp_case", linearCorimpModel(), {"a0", "a1", "a2", "a3"}, "float64");
  const std::vector<bool> all = {true, true, true, true};
  h.startUp({0.0, 0.0, 0.0, 0.0});
  advanceClock(0.01);
  h.publish({0.6, 0.2, 0.4, 0.2}, all);
  EXPECT_EQ(h.next().effort, (std::vector<double>{0.6, 0.2, 0.4, 0.2}));

  // The trained missing set {a2, a3}: the model's values.
  advanceClock(0.01);
  h.publish({-0.4, 0.2, kNaN, kNaN}, all);
  const corimp::RepairedEffort& trained = h.next();
  EXPECT_NEAR(trained.effort[2], -0.1, 0.05);
  EXPECT_NEAR(trained.effort[3], -0.3, 0.05);
  EXPECT_EQ(trained.imputed, flags({0, 0, 1, 1}));

  // a0 is a model input and drops (NaN): it holds -0.4, and a2 comes from the model given the held a0.
  advanceClock(0.01);
  h.publish({kNaN, 0.6, kNaN, 0.1}, all);
  const corimp::RepairedEffort& fallback = h.next();
  EXPECT_EQ(fallback.effort[0], -0.4);
  EXPECT_NEAR(fallback.effort[2], 0.1, 0.05);
  EXPECT_EQ(fallback.effort[1], 0.6);
  EXPECT_EQ(fallback.effort[3], 0.1);
  EXPECT_EQ(fallback.observed, flags({0, 1, 0, 1}));
  EXPECT_EQ(fallback.imputed, flags({1, 0, 1, 0}));
  EXPECT_TRUE(h.awaitNonZero("fallback ticks")) << "diagnostics do not count the fallback";
  EXPECT_FALSE(h.sawNaN());
}

// corimp_ctx on joints j0..j2 whose efforts follow the joint state. Its context is what the node builds from
// joint_states with context_joints [base, j0, j1, j2] and context_exclude_positions [base]: positions of j0..j2,
// then velocities of base, j0..j2 (7 columns). state: a_j = tanh(p_j + v_j - v_base / 2) from s_t alone (context
// 'state', for context_mode causal); transition: a_j = tanh(p'_j - p_j + v'_j) from (s_t, s_{t+1}) (14 columns,
// context 'transition', for context_mode delayed). `uncertainty` gaussian adds the sigma head (noise of std 0.05 on
// the efforts gives it something to measure).
std::string contextModel(bool transition = false, const std::string& uncertainty = "none") {
  std::mt19937 rng(5);
  std::normal_distribution<float> normal(0.0f, 0.5f);
  const Eigen::Index rows = 4000, columns = transition ? 14 : 7;
  MatrixF actions(rows, 3), context(rows, columns);
  ActionMask mask = ActionMask::Ones(rows, 3);
  for (Eigen::Index i = 0; i < rows; ++i) {
    for (Eigen::Index k = 0; k < columns; ++k) context(i, k) = normal(rng);
    for (int j = 0; j < 3; ++j) {
      actions(i, j) = transition ? std::tanh(context(i, 7 + j) - context(i, j) + context(i, 11 + j))
                                 : std::tanh(context(i, j) + context(i, 4 + j) - 0.5f * context(i, 3));
    }
    if (i % 2 == 0) mask(i, 2) = 0;
  }
  if (uncertainty != "none") actions += 0.05f * MatrixF::NullaryExpr(rows, 3, [&] { return normal(rng) * 2.0f; });
  actions = (mask.array() != 0).select(actions, 0.0f);
  ImputerSettings options;
  options.uncertainty = uncertainty;
  options.seed = 2;
  options.context_hidden = 32;
  options.context_batch = 128;
  options.max_epochs = 40;
  options.patience = 10;
  ContextCorimpImputer imputer(contextCorimpConfig(options));
  imputer.fit(actions, mask, context);
  const std::string path =
      scratchFile(std::string(transition ? "corimp_ctx_transition" : "corimp_ctx") + "_" + uncertainty + ".h5");
  saveImputer(imputer, path, {{"context", transition ? "transition" : "state"}});
  return path;
}

void contextParams(ros::NodeHandle& pnh) {
  pnh.setParam("context_topic", "joint_states");
  pnh.setParam("context_joints", std::vector<std::string>{"base", "j0", "j1", "j2"});
  pnh.setParam("context_exclude_positions", std::vector<std::string>{"base"});
}

// The state row the node builds from a joint_states message with names j2, base, j0, j1 (see contextModel).
RowVectorF stateRow(const std::vector<double>& p, const std::vector<double>& v) {
  RowVectorF row(7);
  row << float(p[2]), float(p[3]), float(p[0]), float(v[1]), float(v[2]), float(v[3]), float(v[0]);
  return row;
}

// What `model` fills j2 with, given `context`, in the step the context tests send: j0 0.25 and j1 -0.5 observed.
float modelJ2(const Imputer& model, const RowVectorF& context) {
  RowVectorF row(3);
  row << 0.25f, -0.5f, 0.0f;
  RowMask observed(3);
  observed << 1, 1, 0;
  model.imputeRow(row, observed, context);
  return row[2];
}

TEST(ImputerNode, CorimpCtxRepairsFromTheJointStateContext) {
  const std::string model = contextModel();
  Harness h("context_case", model, {"j0", "j1", "j2"}, "float64", [](ros::NodeHandle& pnh) {
    contextParams(pnh);
    pnh.setParam("max_context_age", 0.015);
  });
  const std::unique_ptr<Imputer> reference = loadImputer(model);
  h.startUp({0.0, 0.0, 0.0});
  // Two joint states (names in another order) and for each a step with j2 dropped: the node's value must
  // be the model's for the context in the documented layout, and the context must matter.
  const std::vector<std::vector<double>> positions = {{0.3, 99.0, -0.2, 0.4}, {-0.5, 99.0, 0.1, 0.6}};
  const std::vector<std::vector<double>> velocities = {{0.2, -0.4, 0.1, 0.3}, {-0.3, 0.5, -0.6, 0.2}};
  std::vector<double> repaired;
  for (std::size_t c = 0; c < positions.size(); ++c) {
    const std::vector<double>& p = positions[c];  // names j2, base, j0, j1
    const std::vector<double>& v = velocities[c];
    advanceClock(0.01);
    h.publishContext({"j2", "base", "j0", "j1"}, p, v);
    spinUntil([] { return false; }, 0.05);  // another connection than the efforts': let it arrive first
    h.publish({0.25, -0.5, kNaN}, {true, true, true});
    const corimp::RepairedEffort& msg = h.next();
    EXPECT_NEAR(msg.effort[2], modelJ2(*reference, stateRow(p, v)), 1e-6) << "context " << c;
    EXPECT_EQ(msg.imputed, flags({0, 0, 1}));
    repaired.push_back(msg.effort[2]);
  }
  EXPECT_GT(std::abs(repaired[0] - repaired[1]), 0.1) << "the repair ignores the context";
  // The state stops: once it is older than max_context_age, j2 gets stale_context_fallback's 0.0 rather than a
  // repair from a state the robot has left (the efforts still within wait_window, so each is waited for).
  advanceClock(0.02);
  h.drain();  // the watchdog's ticks
  h.publish({0.25, -0.5, kNaN}, {true, true, true});
  const corimp::RepairedEffort& stale = h.next();
  EXPECT_EQ(stale.effort, (std::vector<double>{0.25, -0.5, 0.0}));
  EXPECT_EQ(stale.imputed, flags({0, 0, 1}));
  EXPECT_TRUE(h.awaitNonZero("fallback ticks stale context"));
  EXPECT_FALSE(h.sawNaN());
}

// `model` with the state layout it records set to contextParams' joints, `excluded` positions and `clip`.
std::string withStateLayout(const std::string& model, const std::vector<std::string>& excluded, double clip,
                            const std::string& name) {
  ModelState state = readModelFile(model);
  state.attributes["state_layout"] = makeStateLayout({"base", "j0", "j1", "j2"}, excluded, clip, "test").toText();
  const std::string path = scratchFile(name);
  writeModelFile(path, state);
  return path;
}

// A model records the layout of the states it was fitted on (make_dataset's env, a converted bag's config): the
// node takes its velocity clip (param context_velocity_clip unset) and clips the state row as the dataset's rows
// were, so the live repair is the offline one for the same step, velocities beyond the clip included.
TEST(ImputerNode, TheModelsStateLayoutClipsTheLiveStateAsTheDatasetWas) {
  const std::string model = withStateLayout(contextModel(), {"base"}, 0.35, "corimp_ctx_clipped.h5");
  Harness h("layout_case", model, {"j0", "j1", "j2"}, "float64", contextParams);
  const std::unique_ptr<Imputer> reference = loadImputer(model);
  h.startUp({0.0, 0.0, 0.0});
  const std::vector<double> p = {0.3, 99.0, -0.2, 0.4}, v = {0.2, -0.9, 0.1, 1.4};  // names j2, base, j0, j1
  std::vector<double> clipped;
  for (double x : v) clipped.push_back(std::clamp(x, -0.35, 0.35));
  advanceClock(0.01);
  h.publishContext({"j2", "base", "j0", "j1"}, p, v);
  spinUntil([] { return false; }, 0.05);
  h.publish({0.25, -0.5, kNaN}, {true, true, true});
  const corimp::RepairedEffort& msg = h.next();
  const float offline = modelJ2(*reference, stateRow(p, clipped));
  EXPECT_NEAR(msg.effort[2], offline, 1e-6);
  EXPECT_GT(std::abs(offline - modelJ2(*reference, stateRow(p, v))), 1e-3) << "the clip changes nothing here";
}

// A model whose states were laid out otherwise is refused at start, though its width is the node's (7 columns):
// another joint's position left out, or another velocity clip.
TEST(ImputerNode, AModelFittedOnStatesLaidOutOtherwiseIsRefused) {
  const std::string fitted = contextModel();
  ros::NodeHandle nh("refused_layout"), pnh("refused_layout/imputer");
  pnh.setParam("joints", std::vector<std::string>{"j0", "j1", "j2"});
  pnh.setParam("effort_topics", std::vector<std::string>{"in/j0", "in/j1", "in/j2"});
  contextParams(pnh);
  pnh.setParam("model_file", withStateLayout(fitted, {"j0"}, 10.0, "corimp_ctx_j0_excluded.h5"));
  EXPECT_FALSE(ImputerNode(nh, pnh).initialize());  // column 0: 'position:base' in the model, 'position:j0' here
  pnh.setParam("model_file", withStateLayout(fitted, {"base"}, 10.0, "corimp_ctx_clip10.h5"));
  pnh.setParam("context_velocity_clip", 0.5);
  EXPECT_FALSE(ImputerNode(nh, pnh).initialize());  // clipped at 10 in the model, at 0.5 here
  pnh.setParam("context_velocity_clip", 10.0);
  EXPECT_TRUE(ImputerNode(nh, pnh).initialize());
}

TEST(ImputerNode, DelayedModePublishesEachRowWhenTheNextStateArrives) {
  const std::string model = contextModel(true);
  Harness h("delayed_case", model, {"j0", "j1", "j2"}, "float64", [](ros::NodeHandle& pnh) {
    contextParams(pnh);  // context_mode unset: the model's, delayed for a transition model
  });
  const std::unique_ptr<Imputer> reference = loadImputer(model);
  const std::vector<std::string> names = {"j2", "base", "j0", "j1"};
  const std::vector<std::vector<double>> positions = {{0.3, 99.0, -0.2, 0.4}, {-0.5, 99.0, 0.1, 0.6}};
  const std::vector<std::vector<double>> velocities = {{0.2, -0.4, 0.1, 0.3}, {-0.3, 0.5, -0.6, 0.2}};
  h.startUp({0.0, 0.0, 0.0});
  // Let the start-up's rows (no state: held) go out and the watchdog tick, so the steps' clock moves stay inside
  // the next watchdog period; step t's state comes later than max_wait after that tick, so it is not its s_t.
  advanceClock(0.02);
  spinUntil([] { return false; }, 0.05);
  advanceClock(0.005);
  // Step t: its state, then its efforts with j2 NaN. Nothing goes out until the next state.
  h.publishContext(names, positions[0], velocities[0]);
  h.drain();
  const ros::Time tickTime = ros::Time::now();
  h.publish({0.25, -0.5, kNaN}, {true, true, true});
  spinUntil([] { return false; }, 0.1);
  EXPECT_EQ(h.repairedCount(), 0u) << "published before s_{t+1} arrived";
  // s_{t+1}: row t goes out, stamped with its tick, repaired from (s_t, s_{t+1}).
  advanceClock(0.01);
  h.publishContext(names, positions[1], velocities[1]);
  const corimp::RepairedEffort& msg = h.next();
  EXPECT_EQ(msg.header.stamp, tickTime);
  RowVectorF context(14);
  context << stateRow(positions[0], velocities[0]), stateRow(positions[1], velocities[1]);
  EXPECT_NEAR(msg.effort[2], modelJ2(*reference, context), 1e-6);
  EXPECT_EQ(msg.effort[0], 0.25);
  EXPECT_EQ(msg.imputed, flags({0, 0, 1}));
  EXPECT_EQ(msg.std, (std::vector<double>{0.0, 0.0, 0.0})) << "this model gives no standard deviations";
  // Step t+1's efforts, then its s_{t+2} is lost: the watchdog (1.5 / rate after the tick) publishes the row
  // with j2 held (0.25 / -0.5 observed, j2's last observed value 0.0 from the start-up step), a fallback.
  spinUntil([] { return false; }, 0.05);
  h.publish({0.3, 0.1, kNaN}, {true, true, true});
  spinUntil([] { return false; }, 0.1);
  advanceClock(0.016);
  const corimp::RepairedEffort& held = h.next();
  EXPECT_EQ(held.effort, (std::vector<double>{0.3, 0.1, 0.0}));
  EXPECT_EQ(held.imputed, flags({0, 0, 1}));
  EXPECT_TRUE(h.awaitNonZero("fallback ticks no transition"))
      << "diagnostics do not count the row without a transition";
  EXPECT_FALSE(h.sawNaN());
}

// A corimp_ctx with a sigma head: RepairedEffort.std holds its sigma on the filled channel and 0 on the observed
// ones; a max_std below that sigma holds the channel's last observed value instead, a fallback.
TEST(ImputerNode, PublishesTheModelsStdAndAppliesMaxStd) {
  const std::string model = contextModel(false, "gaussian");
  const std::unique_ptr<Imputer> reference = loadImputer(model);
  ASSERT_TRUE(reference->givesStd());
  const std::vector<std::string> names = {"j2", "base", "j0", "j1"};
  const std::vector<double> p = {0.3, 99.0, -0.2, 0.4}, v = {0.2, -0.4, 0.1, 0.3};
  RowVectorF row(3), sigma(3);
  row << 0.25f, -0.5f, 0.0f;
  RowMask observed(3);
  observed << 1, 1, 0;
  reference->imputeRowWithStd(row, observed, stateRow(p, v), sigma);
  ASSERT_GT(sigma[2], 0.0f);
  for (const bool gated : {false, true}) {
    const std::string ns = gated ? "max_std_case" : "std_case";
    Harness h(ns, model, {"j0", "j1", "j2"}, "float64", [&](ros::NodeHandle& pnh) {
      contextParams(pnh);
      if (gated) pnh.setParam("max_std", 0.5 * static_cast<double>(sigma[2]));  // default high_std_fallback: hold
    });
    h.startUp({0.0, 0.0, 0.0});
    advanceClock(0.01);
    h.publishContext(names, p, v);
    spinUntil([] { return false; }, 0.05);
    h.publish({0.1, 0.2, 0.4}, {true, true, true});  // j2's last observed value: 0.4
    EXPECT_EQ(h.next().std, (std::vector<double>{0.0, 0.0, 0.0}));
    advanceClock(0.01);
    h.publish({0.25, -0.5, kNaN}, {true, true, true});
    const corimp::RepairedEffort& msg = h.next();
    EXPECT_EQ(msg.imputed, flags({0, 0, 1}));
    EXPECT_EQ(msg.std[0], 0.0);
    EXPECT_EQ(msg.std[1], 0.0);
    EXPECT_NEAR(msg.std[2], sigma[2], 1e-6) << "the model's sigma, also where max_std replaced the value";
    if (!gated) {
      EXPECT_NEAR(msg.effort[2], row[2], 1e-6);
      continue;
    }
    EXPECT_EQ(msg.effort[2], 0.4) << "held: its last observed value";
    EXPECT_TRUE(h.awaitNonZero("fallback ticks max_std")) << "diagnostics do not count the max_std fallback";
    EXPECT_FALSE(h.sawNaN());
  }
}

TEST(ImputerNode, ALateContextMessageStampedEarlierIsIgnored) {
  const std::string model = contextModel();
  Harness h("late_context_case", model, {"j0", "j1", "j2"}, "float64", contextParams);
  const std::unique_ptr<Imputer> reference = loadImputer(model);
  h.startUp({0.0, 0.0, 0.0});
  advanceClock(0.01);
  // The current state, then an older one (stamped 20 ms earlier) that arrives after it.
  const std::vector<double> p = {0.3, 99.0, -0.2, 0.4}, v = {0.2, -0.4, 0.1, 0.3};  // names j2, base, j0, j1
  h.publishContext({"j2", "base", "j0", "j1"}, p, v);
  h.publishContext({"j2", "base", "j0", "j1"}, {-0.5, 99.0, 0.1, 0.6}, {-0.3, 0.5, -0.6, 0.2},
                   ros::Time::now() - ros::Duration(0.02));
  spinUntil([] { return false; }, 0.05);
  h.publish({0.25, -0.5, kNaN}, {true, true, true});
  const corimp::RepairedEffort& msg = h.next();
  EXPECT_NEAR(msg.effort[2], modelJ2(*reference, stateRow(p, v)), 1e-6) << "the repair used the late, older state";
  EXPECT_TRUE(h.awaitMessage("context out of order: 1 ignored")) << "diagnostics do not say the late state was ignored";
}

TEST(ImputerNode, AStormingChannelTicksOncePerStep) {
  // max_wait 6 ms (of the 10 ms period): a loaded machine delaying one of a step's messages past the default
  // 2.5 ms would split that step in two, which is the delay's doing, not the storm's
  Harness h("storm_case", meanModel(), {"j0", "j1", "j2"}, "float64", [](ros::NodeHandle& pnh) {
    pnh.setParam("max_wait", 0.006);
    pnh.setParam("stale_after", 0.008);
  });
  h.startUp({0.0, 0.0, 0.0});
  // j0 sends five messages a step, after the others, 0.3 ms apart (within max_wait, far enough apart for its
  // queue to keep them all); the first steps teach the node that it storms
  const auto step = [&h](double value) {
    advanceClock(0.01);
    h.publish({0.0, value, -value}, {false, true, true});
    for (int i = 0; i < 5; ++i) {
      ros::WallDuration(0.0003).sleep();
      ros::spinOnce();
      h.publish({value, 0.0, 0.0}, {true, false, false});
    }
    spinUntil([] { return false; }, 0.05);  // a max_wait window opened, if any, is over
  };
  step(0.1);
  step(0.2);
  h.drain();
  for (int k = 0; k < 5; ++k) step(0.1 * k);
  EXPECT_EQ(h.repairedCount(), 5u) << "one output per step, whatever the storm";
  EXPECT_TRUE(h.awaitMessage("storm: j0")) << "diagnostics do not name the storm";
  EXPECT_FALSE(h.sawNaN());
}

TEST(ImputerNode, TwoStepsThatArriveTogetherAreTwoOutputs) {
  // A sender catching up sends two steps at once, and roscpp hands each topic's queue over whole: both values
  // of j0, then both of j1, then j2's. Each step is one output, in order, every channel observed.
  Harness h("merged_case", meanModel(), {"j0", "j1", "j2"}, "float64");
  h.startUp({0.0, 0.0, 0.0});
  const std::vector<bool> one = {true, false, false}, two = {false, true, false}, three = {false, false, true};
  for (int k = 0; k < 3; ++k) {
    advanceClock(0.01);
    const double a = 0.1 * (k + 1), b = 10.0 + a;
    for (const auto& channel : {one, two, three}) {
      h.publish({a, a + 1, a + 2}, channel);
      h.publish({b, b + 1, b + 2}, channel);
    }
    ASSERT_TRUE(spinUntil([&] { return h.repairedCount() >= 2u * (k + 1); })) << "a step was lost";
    const corimp::RepairedEffort& first = h.repaired()[2 * k];
    EXPECT_EQ(first.effort, (std::vector<double>{a, a + 1, a + 2})) << "step " << k;
    EXPECT_EQ(first.observed, flags({1, 1, 1}));
    const corimp::RepairedEffort& second = h.repaired()[2 * k + 1];
    EXPECT_EQ(second.effort, (std::vector<double>{b, b + 1, b + 2})) << "step " << k;
    EXPECT_EQ(second.observed, flags({1, 1, 1}));
  }
  spinUntil([] { return false; }, 0.05);
  EXPECT_EQ(h.repairedCount(), 6u) << "a step ticked twice";
}

TEST(ImputerNode, AClockThatGoesBackStartsOver) {
  Harness h("clock_case", meanModel(), {"j0", "j1", "j2"}, "float64");
  const std::vector<bool> all = {true, true, true};
  h.startUp({0.0, 0.0, 0.0});
  advanceClock(0.01);
  h.publish({0.1, 0.2, 0.3}, all);
  EXPECT_EQ(h.next().observed, flags({1, 1, 1}));

  // Sim time goes back 5 s (a bag looping) and j1 stops: its last message is now 5 s in the future, which
  // must not make it look fresh (it would pass 0.2 through as observed until the clock caught up).
  ros::Time::setNow(ros::Time::now() - ros::Duration(5.0));
  h.publish({0.4, 0.0, 0.6}, {true, false, true});
  const corimp::RepairedEffort& after = h.next();
  EXPECT_EQ(after.effort, (std::vector<double>{0.4, 0.5, 0.6}));
  EXPECT_EQ(after.observed, flags({1, 0, 1}));

  // Back again while nothing arrives: the watchdog's deadline is in the future, and must still come.
  ros::Time::setNow(ros::Time::now() - ros::Duration(5.0));
  spinUntil([] { return false; }, 0.05);
  advanceClock(0.016);
  const corimp::RepairedEffort& silent = h.next();
  EXPECT_EQ(silent.observed, flags({0, 0, 0}));
  // and once a period from then on
  advanceClock(0.0101);
  EXPECT_EQ(h.next().observed, flags({0, 0, 0}));
  EXPECT_TRUE(h.awaitMessage("clock jumped back 5 s", true)) << "diagnostics do not say the clock went back";
  EXPECT_FALSE(h.sawNaN());
}

TEST(ImputerNode, ContextLayoutOtherThanTheModelsIsFatal) {
  const std::string model = contextModel();
  for (const bool withContext : {false, true}) {
    const std::string ns = withContext ? "/layout_case_a" : "/layout_case_b";
    ros::NodeHandle nh(ns), pnh(ns + "/imputer");
    pnh.setParam("model_file", model);
    pnh.setParam("joints", std::vector<std::string>{"j0", "j1", "j2"});
    pnh.setParam("effort_topics", std::vector<std::string>{"in/j0", "in/j1", "in/j2"});
    // with the context topic but without the excluded base position: 8 columns, the model takes 7
    if (withContext) {
      pnh.setParam("context_topic", "joint_states");
      pnh.setParam("context_joints", std::vector<std::string>{"base", "j0", "j1", "j2"});
    }
    ImputerNode node(nh, pnh);
    EXPECT_FALSE(node.initialize()) << (withContext ? "8 context columns" : "no context topic");
  }
}

}  // namespace
}  // namespace corimp

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_imputer_node");
  ros::NodeHandle nh;
  ros::Time::setNow(ros::Time(10.0));  // simulated time (use_sim_time in the .test): the test moves the clock
  return RUN_ALL_TESTS();
}
