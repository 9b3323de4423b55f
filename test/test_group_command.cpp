// GroupCommand: a std_msgs/Float64MultiArray group command read into joint order, in both layouts, and the bad
// messages refused with one line.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "allocation_counter.h"
#include "corimp/data/error.h"
#include "corimp/stream/group_command.h"

namespace corimp {
namespace {

struct Dim {  // the fields of std_msgs/MultiArrayDimension GroupCommand reads
  std::string label;
  std::uint32_t size = 0;
};

const double kNaN = std::numeric_limits<double>::quiet_NaN();

std::vector<Dim> labels(const std::vector<std::string>& names) {
  std::vector<Dim> dims;
  for (const std::string& name : names) dims.push_back({name, 1});
  return dims;
}

std::string errorOf(GroupCommand& command, const std::vector<Dim>& dims, const std::vector<double>& data,
                    std::uint32_t offset = 0) {
  try {
    command.read(dims, offset, data);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(GroupCommand, UnlabelledArrayIsInJointOrder) {
  GroupCommand command({"a", "b", "c"});
  command.read(std::vector<Dim>{}, 0, {1.0, 2.0, 3.0});
  EXPECT_FALSE(command.labelled());
  EXPECT_EQ(command.values(), (std::vector<double>{1.0, 2.0, 3.0}));
  EXPECT_EQ(command.present(), (std::vector<std::uint8_t>{1, 1, 1}));
  // a dimension describing the array itself (the rosbags-rs fixture's) is no labelling
  command.read(std::vector<Dim>{{"x", 3}}, 0, {1.11, 2.22, 3.33});
  EXPECT_FALSE(command.labelled());
  EXPECT_EQ(command.values(), (std::vector<double>{1.11, 2.22, 3.33}));
}

TEST(GroupCommand, ShorterArrayAndNanMarkMissing) {
  GroupCommand command({"a", "b", "c"});
  command.read(std::vector<Dim>{}, 0, {1.0, kNaN});
  EXPECT_EQ(command.values()[0], 1.0);
  EXPECT_TRUE(std::isnan(command.values()[1]));
  EXPECT_TRUE(std::isnan(command.values()[2]));
  EXPECT_EQ(command.present(), (std::vector<std::uint8_t>{1, 1, 0}));  // NaN sent, c not sent
  command.read(std::vector<Dim>{}, 0, {});
  EXPECT_EQ(command.present(), (std::vector<std::uint8_t>{0, 0, 0}));
}

TEST(GroupCommand, DataOffsetSkipsPadding) {
  GroupCommand command({"a", "b"});
  command.read(std::vector<Dim>{}, 2, {9.0, 9.0, 4.0, 5.0});
  EXPECT_EQ(command.values(), (std::vector<double>{4.0, 5.0}));
}

TEST(GroupCommand, LabelledEntriesFindTheirJoints) {
  GroupCommand command({"a", "b", "c"});
  command.read(labels({"c", "a"}), 0, {3.0, 1.0});
  EXPECT_TRUE(command.labelled());
  EXPECT_EQ(command.values()[0], 1.0);
  EXPECT_TRUE(std::isnan(command.values()[1]));
  EXPECT_EQ(command.values()[2], 3.0);
  EXPECT_EQ(command.present(), (std::vector<std::uint8_t>{1, 0, 1}));
  // one labelled entry is labelled too: its label is a joint
  command.read(labels({"b"}), 0, {2.0});
  EXPECT_EQ(command.present(), (std::vector<std::uint8_t>{0, 1, 0}));
  EXPECT_EQ(command.values()[1], 2.0);
}

TEST(GroupCommand, BadMessagesAreOneLine) {
  GroupCommand command({"a", "b"});
  EXPECT_EQ(errorOf(command, {}, {1.0, 2.0, 3.0}),
            "the array has 3 values, 'joints' lists 2 (a,b); send one value per joint in that order, or label each "
            "entry with its joint");
  EXPECT_EQ(errorOf(command, labels({"a", "z"}), {1.0, 2.0}),
            "layout.dim[1] names joint 'z', which is not in 'joints' (a,b)");
  EXPECT_EQ(errorOf(command, labels({"x", "y"}), {1.0, 2.0}),
            "layout.dim[0] names joint 'x', which is not in 'joints' (a,b)");
  EXPECT_EQ(errorOf(command, labels({"a", "a"}), {1.0, 2.0}), "layout.dim names joint 'a' twice");
  EXPECT_EQ(errorOf(command, {{"a", 2}}, {1.0, 2.0}),
            "layout.dim names joints but is not one dimension of size 1 per value (1 dimensions for 2 values); label "
            "each value's dimension with its joint");
  EXPECT_EQ(errorOf(command, {}, {1.0}, 3), "layout.data_offset is 3 but the array has 1 values");
  // and a good message after them reads as usual
  command.read(labels({"b", "a"}), 0, {2.0, 1.0});
  EXPECT_EQ(command.values(), (std::vector<double>{1.0, 2.0}));
}

TEST(GroupCommand, SameLabelsReadWithoutAllocating) {
  GroupCommand command({"a", "b", "c"});
  const std::vector<Dim> dims = labels({"c", "b", "a"});
  const std::vector<double> data = {3.0, 2.0, 1.0};
  command.read(dims, 0, data);
  test::expectCounterSeesAllocations();
  EXPECT_EQ(test::allocationsDuring([&] {
              for (int i = 0; i < 100; ++i) command.read(dims, 0, data);
            }),
            0);
  EXPECT_EQ(command.values(), (std::vector<double>{1.0, 2.0, 3.0}));
}

}  // namespace
}  // namespace corimp
