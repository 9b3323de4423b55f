// No file hangs a tool: a read that does not finish ends the process with one line and exit 1 (the file
// that once hung impute_dataset --model for good inside libhdf5 included), and the model files we write
// keep their strings out of the global heap where that hang lives.
#include <gtest/gtest.h>
#include <H5Cpp.h>

#include <chrono>
#include <cstdlib>
#include <thread>

#include "corimp/data/model_file.h"
#include "corimp/data/read_watchdog.h"
#include "test_fixtures.h"

namespace corimp {
namespace {

using Clock = std::chrono::steady_clock;

TEST(ReadWatchdog, AReadThatFinishesInTimeCostsNothing) {
  const auto start = Clock::now();
  { const ReadWatchdog watchdog("some.h5", 30.0, 300.0); }
  EXPECT_LT(std::chrono::duration<double>(Clock::now() - start).count(), 1.0);  // no wait for the limit
}

TEST(ReadWatchdog, AReadThatSpinsEndsTheProcessWithOneLine) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_EXIT(
      {
        const ReadWatchdog watchdog("stuck.h5", 0.2, 60.0);
        volatile double sink = 0.0;  // a library call looping for good
        for (;;) sink = sink + 1.0;
      },
      ::testing::ExitedWithCode(1),
      "^stuck.h5: reading it did not finish in 0 s of CPU time \\(stuck inside the file library");
}

TEST(ReadWatchdog, AReadStarvedOfTheCpuIsNotStuckButOneWaitingForGoodIs) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  // asleep for 0.6 s, past a 0.2 s CPU limit: slow (a loaded machine), not stuck
  {
    const ReadWatchdog watchdog("starved.h5", 0.2, 60.0);
    std::this_thread::sleep_for(std::chrono::milliseconds(600));
  }
  EXPECT_EXIT(
      {
        const ReadWatchdog watchdog("blocked.h5", 10.0, 0.3);
        std::this_thread::sleep_for(std::chrono::seconds(5));
      },
      ::testing::ExitedWithCode(1), "^blocked.h5: reading it did not finish in 0 s \\(waiting inside the file library");
}

TEST(ReadWatchdog, TheFileThatHungLibhdf5IsOneLineAndExit1) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  // A mutated imputer model: H5Aread of its variable-length string attribute loops in H5HG_read for good.
  const std::string path = std::string(CORIMP_TEST_DIR) + "/fuzz/regressions/model/hang_global_heap.h5";
  EXPECT_EXIT(
      {
        setenv("CORIMP_READ_TIMEOUT", "1", 1);
        readModelFile(path);
        std::exit(0);  // a read that came back (with or without an Error) is not what this file does
      },
      ::testing::ExitedWithCode(1), "hang_global_heap.h5: reading it did not finish in 1 s of CPU time");
}

TEST(ReadWatchdog, TheTimeGrowsWithTheFileAndTheEnvironmentSetsTheBase) {
  const std::string path = std::string(CORIMP_TEST_DIR) + "/fuzz/regressions/model/hang_global_heap.h5";
  setenv("CORIMP_READ_TIMEOUT", "3", 1);
  EXPECT_GT(readTimeoutSeconds(path), 3.0);
  EXPECT_LT(readTimeoutSeconds(path), 3.1);  // a small file adds little
  setenv("CORIMP_READ_TIMEOUT", "not a number", 1);
  EXPECT_GE(readTimeoutSeconds("no such file"), 20.0);
  EXPECT_EQ(readTimeoutSeconds("no such file"), 20.0);
  unsetenv("CORIMP_READ_TIMEOUT");
}

TEST(ModelFile, StringAttributesAreFixedLengthAndRoundTrip) {
  const std::string path = test::scratchDir("model_strings") + "/model.h5";
  ModelState state;
  state.attributes = {{"method", "corimp_ctx"}, {"empty", ""}, {"context", "transition"}};
  state.arrays["weights"] = MatrixF::Ones(2, 3);
  writeModelFile(path, state);
  const H5::H5File file(path, H5F_ACC_RDONLY);
  const H5::Group root = file.openGroup("/");
  for (const auto& [name, value] : state.attributes) {
    const H5::Attribute attribute = root.openAttribute(name);
    EXPECT_FALSE(attribute.getStrType().isVariableStr()) << name;  // no global heap
  }
  EXPECT_EQ(readModelFile(path).attributes, state.attributes);
}

}  // namespace
}  // namespace corimp
