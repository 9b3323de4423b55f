// One state layout: its columns, clip and text; the simulator's observation and the bag converter's columns of
// the same robot agree (config/converter_sim_*.yaml against each env), and a difference names its column.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "corimp/data/error.h"
#include "corimp/data/state_layout.h"
#include "corimp/sim/make_env.h"
#include "corimp/stream/converter_config.h"
#include "corimp/stream/converter_layout.h"

namespace corimp {
namespace {

const double kInf = std::numeric_limits<double>::infinity();

StateLayout hopperLike() { return makeStateLayout({"rootx", "rootz", "thigh"}, {"rootx"}, 10.0, "test"); }

TEST(StateLayout, ColumnsArePositionsLessExcludedThenVelocities) {
  const StateLayout layout = hopperLike();
  EXPECT_EQ(layout.columnNames(), (std::vector<std::string>{"position:rootz", "position:thigh", "velocity:rootx",
                                                            "velocity:rootz", "velocity:thigh"}));
  EXPECT_EQ(layout.width(), 5);
  EXPECT_EQ(layout.positionColumns(), (std::vector<int>{-1, 0, 1}));
  EXPECT_EQ(layout.velocityColumns(), (std::vector<int>{2, 3, 4}));
  EXPECT_EQ(layout.columnLimit(1), kInf);
  EXPECT_EQ(layout.columnLimit(2), 10.0);
  StateLayout converted = hopperLike();  // the converter's switches and extra topics
  converted.velocities = false;
  converted.extra = {"topic:/force"};
  EXPECT_EQ(converted.width(), static_cast<Eigen::Index>(converted.columnNames().size()));
  EXPECT_EQ(converted.width(), 3);
}

TEST(StateLayout, EncodeClipsOnlyVelocities) {
  const StateLayout layout = hopperLike();
  const double position[] = {99.0, 12.5, -0.25}, velocity[] = {-30.0, 3.0, 10.5};
  float row[5];
  layout.encode(position, velocity, row);
  EXPECT_EQ(row[0], 12.5f);  // positions are never clipped
  EXPECT_EQ(row[1], -0.25f);
  EXPECT_EQ(row[2], -10.0f);
  EXPECT_EQ(row[3], 3.0f);
  EXPECT_EQ(row[4], 10.0f);
}

TEST(StateLayout, TextRoundTripsAndBadTextIsOneLine) {
  for (const StateLayout& layout : {hopperLike(), makeStateLayout({"a", "b"}, {}, kInf, "test")}) {
    const StateLayout back = parseStateLayout(layout.toText(), "model.h5");
    EXPECT_EQ(back.columnNames(), layout.columnNames());
    EXPECT_EQ(firstDifference(back, "back", layout, "original"), "") << layout.toText();
  }
  EXPECT_THROW(parseStateLayout("{\"columns\": 3}", "m.h5"), Error);
  EXPECT_THROW(parseStateLayout(R"({"columns": ["velocity:a", "position:a"], "velocity_clip": null})", "m.h5"),
               Error);  // velocities before positions is no layout's order
  EXPECT_THROW(makeStateLayout({"a"}, {"b"}, kInf, "context"), Error);
  EXPECT_THROW(makeStateLayout({"a"}, {}, 0.0, "context"), Error);
}

TEST(StateLayout, TheFirstDifferenceNamesItsColumnOrTheClip) {
  const StateLayout model = hopperLike();
  StateLayout node = makeStateLayout({"rootx", "rootz", "thigh"}, {}, 10.0, "test");
  EXPECT_EQ(firstDifference(model, "the model", node, "the node"),
            "column 0 is 'position:rootz' in the model, 'position:rootx' in the node");
  node = makeStateLayout({"rootx", "rootz", "thigh"}, {"rootx"}, kInf, "test");
  EXPECT_EQ(firstDifference(model, "the model", node, "the node"),
            "velocities are clipped at 10 in the model, at none in the node");
  node = makeStateLayout({"rootx", "rootz"}, {"rootx"}, 10.0, "test");
  EXPECT_EQ(firstDifference(model, "the model", node, "the node"),
            "column 1 is 'position:thigh' in the model, 'velocity:rootx' in the node");
}

// The converter's configs for sim_node's robots describe each env's own observation: a dataset converted from a
// rosbag of sim_node and make_dataset's file of the same env lay their states out alike.
TEST(StateLayout, SimulatorAndConverterAgreeOnEachEnv) {
  for (const std::string env : {"halfcheetah", "hopper", "walker2d"}) {
    const auto sim = makeEnv(env);
    const ConverterConfig config =
        loadConverterConfig(std::string(CORIMP_TEST_DIR) + "/../config/converter_sim_" + env + ".yaml");
    const StateLayout converted = converterStateLayout(config);
    EXPECT_EQ(firstDifference(sim->stateLayout(), "the simulator", converted, "the converter"), "") << env;
    EXPECT_EQ(sim->stateLayout().width(), sim->observationDim()) << env;
  }
}

}  // namespace
}  // namespace corimp
