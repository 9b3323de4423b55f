// ParamReader on a tree held in memory (no master): the values converted as roscpp's param::get converts
// them, the errors it names, and the unknown-key check over nested namespaces. test_bad_params runs the
// same reader against a real parameter server.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "corimp/data/error.h"
#include "corimp/ros/param_reader.h"
#include "test_fixtures.h"

namespace corimp {
namespace {

using test::errorOf;
using XmlRpc::XmlRpcValue;

XmlRpcValue list(const std::vector<XmlRpcValue>& items) {
  XmlRpcValue array;
  array.setSize(static_cast<int>(items.size()));
  for (std::size_t i = 0; i < items.size(); ++i) array[static_cast<int>(i)] = items[i];
  return array;
}

TEST(ParamReader, ReadsTypedValuesAndKeepsTheDefaultsOfUnsetOnes) {
  XmlRpcValue tree;
  tree["topic"] = std::string("effort");
  tree["enabled"] = true;
  tree["rate"] = 100;  // an int serves as a double
  tree["joints"] = list({std::string("a"), std::string("b")});
  ParamReader params(tree, "/node");
  std::string topic, unset = "kept";
  bool enabled = false;
  double rate = 0;
  std::vector<std::string> joints;
  params.read("topic", topic);
  params.read("enabled", enabled);
  params.read("rate", rate);
  params.read("joints", joints);
  params.read("unset", unset);
  EXPECT_EQ(topic, "effort");
  EXPECT_TRUE(enabled);
  EXPECT_EQ(rate, 100.0);
  EXPECT_EQ(joints, (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(unset, "kept");
  EXPECT_EQ(params.summary(), "topic=effort enabled=1 rate=100 joints=[a,b] unset=kept");
  EXPECT_NO_THROW(params.rejectUnknown());
}

TEST(ParamReader, RoundsADoubleGivenForAnIntAndTruncatesOneInAList) {
  XmlRpcValue tree;
  tree["up"] = 2.5;
  tree["down"] = 2.4;
  tree["negative"] = -2.5;
  tree["dims"] = list({2.7, true, 3});
  ParamReader params(tree, "/node");
  int up = 0, down = 0, negative = 0;
  std::vector<int> dims;
  params.read("up", up);
  params.read("down", down);
  params.read("negative", negative);
  params.read("dims", dims);
  EXPECT_EQ(up, 3);
  EXPECT_EQ(down, 2);
  EXPECT_EQ(negative, -3);  // roscpp: fmod(-2.5, 1) < 0.5, so floor
  EXPECT_EQ(dims, (std::vector<int>{2, 1, 3}));
}

TEST(ParamReader, NamesTheParamOfTheWrongTypeOrBeyondAnInt) {
  XmlRpcValue tree;
  tree["queue_size"] = std::string("ten");
  tree["seed"] = 1e308;
  tree["dims"] = list({1, std::string("two")});
  tree["steps"] = -4;
  tree["mode"] = std::string("fast");
  ParamReader params(tree, "/node");
  int queue_size = 0, seed = 0;
  std::int64_t steps = 0;
  std::vector<int> dims;
  EXPECT_EQ(errorOf([&] { params.read("queue_size", queue_size); }), "param 'queue_size' is not an integer");
  EXPECT_EQ(errorOf([&] { params.read("seed", seed); }), "param 'seed' is 1e+308, beyond the range of an integer");
  EXPECT_EQ(errorOf([&] { params.read("dims", dims); }), "param 'dims' is not a list of integers");
  EXPECT_EQ(errorOf([&] { params.read("steps", steps); }), "param 'steps' must not be negative, got -4");
  EXPECT_EQ(errorOf([&] {
              params.choice<int>("mode", "slow", {{"slow", 0}, {"safe", 1}});
            }),
            "param 'mode' is 'fast', expected one of slow, safe");
}

TEST(ParamReader, RejectsAParamNoReadAskedForInANestedNamespaceToo) {
  XmlRpcValue tree;
  tree["rate"] = 1.0;
  tree["gait"]["frequency"] = 2.0;
  ParamReader params(tree, "/node");
  double rate = 0, gait = 0;
  params.read("rate", rate);
  EXPECT_EQ(errorOf([&] { params.rejectUnknown(); }), "param 'gait/frequency' is not a setting of this node (a typo?)");
  EXPECT_EQ(errorOf([&] { params.read("gait", gait); }), "param 'gait' is not a number");
}

TEST(ParamReader, TakesOnlyAMapOfNames) {
  EXPECT_EQ(errorOf([] { ParamReader(XmlRpcValue(3), "/node"); }), "/node: the params must be a map of names");
}

}  // namespace
}  // namespace corimp
