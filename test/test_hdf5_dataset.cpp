// D4RL HDF5 files: round trip, the append writer, atomic output, derived next_observations,
// --missing-as for files without a mask, and clear errors for bad files.
#include <gtest/gtest.h>
#include <H5Cpp.h>

#include <filesystem>
#include <fstream>

#include "corimp/data/error.h"
#include "corimp/data/hdf5_dataset.h"
#include "test_fixtures.h"

namespace corimp {
namespace {

namespace fs = std::filesystem;

void expectSame(const Transitions& a, const Transitions& b) {
  EXPECT_EQ(a.observations, b.observations);
  EXPECT_EQ(a.actions, b.actions);
  EXPECT_EQ(a.rewards, b.rewards);
  EXPECT_EQ(a.terminals, b.terminals);
  EXPECT_EQ(a.timeouts, b.timeouts);
  EXPECT_EQ(a.next_observations, b.next_observations);
  EXPECT_EQ(a.action_mask, b.action_mask);
  EXPECT_EQ(a.metadata, b.metadata);
}

TEST(Hdf5Dataset, RoundTripIsExactWithAndWithoutGzip) {
  const std::string dir = test::scratchDir("roundtrip");
  Transitions data = test::syntheticDataset(5, 40, 7, 3);
  data.action_mask(3, 1) = 0;
  data.actions(3, 1) = 0.0f;
  data.qpos = MatrixF::Random(data.rows(), 4);
  data.qvel = MatrixF::Random(data.rows(), 4);
  for (int gzip : {0, 4}) {
    const std::string path = dir + "/d" + std::to_string(gzip) + ".hdf5";
    writeDataset(path, data, {gzip, 64});
    DatasetReadReport report;
    const Transitions back = readDataset(path, MissingAs::None, &report);
    expectSame(data, back);
    EXPECT_EQ(data.qpos, back.qpos);
    EXPECT_EQ(data.qvel, back.qvel);
    EXPECT_TRUE(report.had_mask);
    EXPECT_FALSE(report.derived_next_observations);
  }
}

TEST(Hdf5Dataset, MissingEntriesAreWrittenAsZeroUnlessTheDataIsRepaired) {
  const std::string dir = test::scratchDir("zeros");
  Transitions data = test::syntheticDataset(1, 10, 2, 2);
  data.action_mask(4, 0) = 0;
  data.actions(4, 0) = 0.75f;  // a stale value the caller did not clear
  writeDataset(dir + "/corrupt.hdf5", data);
  EXPECT_EQ(readDataset(dir + "/corrupt.hdf5").actions(4, 0), 0.0f);
  data.metadata["imputed_by"] = "mean";
  writeDataset(dir + "/repaired.hdf5", data);
  EXPECT_EQ(readDataset(dir + "/repaired.hdf5").actions(4, 0), 0.75f);
}

TEST(Hdf5Dataset, AppendWriterMatchesOneShotWriteForAnyChunking) {
  const std::string dir = test::scratchDir("append");
  const Transitions data = test::syntheticDataset(4, 25, 3, 2);
  for (Eigen::Index step : {1, 7, 33, 100}) {
    const std::string path = dir + "/a" + std::to_string(step) + ".hdf5";
    DatasetWriter writer(path, 3, 2, {0, 16});
    for (Eigen::Index first = 0; first < data.rows(); first += step) {
      const Eigen::Index count = std::min(step, data.rows() - first);
      Transitions rows;
      rows.observations = data.observations.middleRows(first, count);
      rows.actions = data.actions.middleRows(first, count);
      rows.rewards = data.rewards.segment(first, count);
      rows.terminals = data.terminals.segment(first, count);
      rows.timeouts = data.timeouts.segment(first, count);
      rows.next_observations = data.next_observations.middleRows(first, count);
      rows.action_mask = data.action_mask.middleRows(first, count);
      writer.append(rows);
    }
    EXPECT_FALSE(fs::exists(path)) << "the file must not appear before finish()";
    EXPECT_EQ(writer.rows(), data.rows());
    writer.finish(data.metadata);
    expectSame(data, readDataset(path));
  }
}

TEST(Hdf5Dataset, UnfinishedWriterLeavesNothingBehind) {
  const std::string dir = test::scratchDir("unfinished");
  {
    DatasetWriter writer(dir + "/x.hdf5", 3, 2);
    writer.append(test::syntheticDataset(1, 10, 3, 2));
  }
  EXPECT_TRUE(fs::is_empty(dir));
}

TEST(Hdf5Dataset, FailedWriteKeepsThePreviousFile) {
  const std::string dir = test::scratchDir("keep");
  const std::string path = dir + "/d.hdf5";
  const Transitions good = test::syntheticDataset(1, 10, 3, 2);
  writeDataset(path, good);
  Transitions bad = good;
  bad.observations(2, 1) = std::nanf("");
  EXPECT_THROW(writeDataset(path, bad), Error);
  expectSame(good, readDataset(path));
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator{}), 1);
}

// A file written like D4RL's v0 datasets: no next_observations, no mask, no timeouts.
std::string writeBareFile(const std::string& path, const MatrixF& observations, const MatrixF& actions,
                          const std::vector<std::uint8_t>& timeouts) {
  H5::H5File file(path, H5F_ACC_TRUNC);
  const auto put = [&](const std::string& key, const MatrixF& m) {
    const hsize_t dims[2] = {hsize_t(m.rows()), hsize_t(m.cols())};
    file.createDataSet(key, H5::PredType::IEEE_F32LE, H5::DataSpace(2, dims))
        .write(m.data(), H5::PredType::NATIVE_FLOAT);
  };
  put("observations", observations);
  put("actions", actions);
  const hsize_t n[1] = {hsize_t(observations.rows())};
  const std::vector<float> rewards(observations.rows(), 1.0f);
  file.createDataSet("rewards", H5::PredType::IEEE_F32LE, H5::DataSpace(1, n))
      .write(rewards.data(), H5::PredType::NATIVE_FLOAT);
  const std::vector<std::uint8_t> terminals(observations.rows(), 0);
  file.createDataSet("terminals", H5::PredType::STD_U8LE, H5::DataSpace(1, n))
      .write(terminals.data(), H5::PredType::NATIVE_UINT8);
  if (!timeouts.empty())
    file.createDataSet("timeouts", H5::PredType::STD_U8LE, H5::DataSpace(1, n))
        .write(timeouts.data(), H5::PredType::NATIVE_UINT8);
  return path;
}

TEST(Hdf5Dataset, NextObservationsAreDerivedLikeQlearningDataset) {
  const std::string dir = test::scratchDir("derive");
  MatrixF obs(5, 1);
  obs << 0, 1, 2, 3, 4;
  const std::string path = writeBareFile(dir + "/bare.hdf5", obs, MatrixF::Ones(5, 2), {0, 1, 0, 0, 0});
  DatasetReadReport report;
  const Transitions data = readDataset(path, MissingAs::None, &report);
  EXPECT_TRUE(report.derived_next_observations);
  EXPECT_FALSE(report.had_mask);
  EXPECT_EQ(data.next_observations(0, 0), 1);  // obs[i+1]
  EXPECT_EQ(data.next_observations(1, 0), 1);  // timeout: next state unknown, keeps obs[i]
  EXPECT_EQ(data.next_observations(2, 0), 3);
  EXPECT_EQ(data.next_observations(4, 0), 4);  // last row: unknown
  EXPECT_EQ(data.action_mask, ActionMask::Ones(5, 2));
}

TEST(Hdf5Dataset, MissingAsChoosesHowAFileWithoutMaskMarksGaps) {
  const std::string dir = test::scratchDir("missing_as");
  MatrixF actions(3, 2);
  actions << 0.5f, std::nanf(""), 0.0f, 0.25f, 0.1f, 0.2f;
  const std::string path = writeBareFile(dir + "/nan.hdf5", MatrixF::Zero(3, 1), actions, {});
  const Transitions as_nan = readDataset(path, MissingAs::Nan);
  ActionMask expected(3, 2);
  expected << 1, 0, 1, 1, 1, 1;
  EXPECT_EQ(as_nan.action_mask, expected);
  EXPECT_EQ(as_nan.actions(0, 1), 0.0f) << "missing entries are returned as 0.0, never NaN";
  try {
    readDataset(path, MissingAs::None);
    FAIL() << "NaN actions without a mask must be refused under --missing-as none";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("--missing-as nan"), std::string::npos) << e.what();
  }
  actions(0, 1) = 0.3f;
  const std::string zero_path = writeBareFile(dir + "/zero.hdf5", MatrixF::Zero(3, 1), actions, {});
  expected << 1, 1, 0, 1, 1, 1;
  EXPECT_EQ(readDataset(zero_path, MissingAs::Zero).action_mask, expected);
}

void expectError(const std::string& path, const std::string& fragment) {
  try {
    readDataset(path);
    FAIL() << "expected an error containing '" << fragment << "' for " << path;
  } catch (const Error& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find(fragment), std::string::npos) << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << "one line: " << message;
  }
}

TEST(Hdf5Dataset, BadFilesGiveOneLineErrorsNamingTheProblem) {
  const std::string dir = test::scratchDir("bad");
  expectError(dir + "/absent.hdf5", "no such file");
  expectError(dir, "is a directory");
  {
    std::ofstream text(dir + "/text.hdf5");
    text << "not hdf5";
  }
  expectError(dir + "/text.hdf5", "not an HDF5 file");
  { H5::H5File file(dir + "/nokey.hdf5", H5F_ACC_TRUNC); }
  expectError(dir + "/nokey.hdf5", "missing key 'observations'");
  writeBareFile(dir + "/short.hdf5", MatrixF::Zero(4, 2), MatrixF::Zero(3, 2), {});
  expectError(dir + "/short.hdf5", "'actions' has 3 rows");
  MatrixF obs = MatrixF::Zero(3, 2);
  obs(1, 1) = std::nanf("");
  writeBareFile(dir + "/nan_obs.hdf5", obs, MatrixF::Zero(3, 2), {});
  expectError(dir + "/nan_obs.hdf5", "'observations' holds NaN or inf at row 1");
  Transitions data = test::syntheticDataset(1, 6, 2, 2);
  writeDataset(dir + "/mask.hdf5", data);
  {
    H5::H5File file(dir + "/mask.hdf5", H5F_ACC_RDWR);
    file.unlink("action_mask");
    const hsize_t dims[2] = {6, 3};
    const std::vector<std::uint8_t> ones(18, 1);
    file.createDataSet("action_mask", H5::PredType::STD_U8LE, H5::DataSpace(2, dims))
        .write(ones.data(), H5::PredType::NATIVE_UINT8);
  }
  expectError(dir + "/mask.hdf5", "'action_mask' has shape (6, 3), expected (6, 2)");
}

TEST(Hdf5Dataset, WriterRefusesADirectoryAndAMissingParent) {
  const std::string dir = test::scratchDir("targets");
  const Transitions data = test::syntheticDataset(1, 5, 2, 2);
  EXPECT_THROW(writeDataset(dir, data), Error);
  EXPECT_THROW(writeDataset(dir + "/no/such/dir/x.hdf5", data), Error);
}

}  // namespace
}  // namespace corimp
