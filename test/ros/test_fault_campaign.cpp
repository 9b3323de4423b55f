// The live fault campaign: imputer_node at 1 kHz (started by fault_campaign.test) while fault_driver_node,
// started and SIGKILLed here, sends a rollout with every fault of its plan. Per fault kind: outputs lost,
// NaN/inf published, latency, RMSE of the repair against zero-fill, recovery and what /diagnostics said
// (metrics/fault_campaign_report.h says how each is counted). With sim_time:=true the whole system runs on
// `rosbag play --loop --clock`, so sim time also jumps back at every loop of the bag. input_type:=float64_multi_array
// sends the commands as one group command per step, with every fault meaning the same on the array.
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <sched.h>
#include <signal.h>
#include <time.h>

#include <cstdio>
#include <fstream>
#include <memory>

#include "corimp/data/hdf5_dataset.h"
#include "corimp/ros/fault_campaign_scorer.h"
#include "corimp/ros/fault_driver.h"
#include "node_process.h"

namespace corimp {
namespace {

void sleepUntilNs(std::int64_t ns) {
  const timespec at{static_cast<time_t>(ns / 1000000000), static_cast<long>(ns % 1000000000)};
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &at, nullptr) == EINTR) {
  }
}

std::string machine() {
  std::ifstream cpuinfo("/proc/cpuinfo");
  std::string line, model = "?";
  int avx512 = 0;
  while (std::getline(cpuinfo, line)) {
    if (model == "?" && line.rfind("model name", 0) == 0) model = line.substr(line.find(':') + 2);
    if (line.rfind("flags", 0) == 0 && line.find(" avx512f") != std::string::npos) ++avx512;
  }
  double load[3] = {0, 0, 0};
  getloadavg(load, 3);
  char text[256];
  std::snprintf(text, sizeof text, "%s, %ld cores (%d with avx512f), load average %.2f %.2f %.2f", model.c_str(),
                sysconf(_SC_NPROCESSORS_ONLN), avx512, load[0], load[1], load[2]);
  return text;
}

TEST(FaultCampaign, EveryFaultRecoveredWithoutLossOrNaN) {
  ros::NodeHandle nh;
  ros::NodeHandle pnh("~");
  double seconds = 12.0;
  std::string report, imputer = "/imputer_node";
  pnh.param("seconds", seconds, seconds);
  pnh.param("report", report, report);  // writes <report>.md and <report>.json
  pnh.param("imputer", imputer, imputer);
  // The driver's params (config/fault_driver.yaml, loaded under /fault_driver by the .test) hold the plan.
  const std::string driverName = "fault_driver";
  ros::NodeHandle driverParams("/" + driverName);
  double rate = 1000.0;
  std::vector<std::string> joints;
  std::string dataset;
  driverParams.getParam("rate", rate);
  ASSERT_TRUE(driverParams.getParam("joints", joints));
  ASSERT_TRUE(driverParams.getParam("dataset", dataset));
  const std::int64_t periodNs = std::llround(1e9 / rate);
  const int steps = static_cast<int>(std::llround(seconds * rate));
  // step 0 a few seconds from now: the driver's start and its connections come first
  const std::int64_t startNs = steadyNanoseconds() + 4000000000;
  driverParams.setParam("steps", steps);
  driverParams.setParam("start_time", static_cast<double>(startNs) * 1e-9);
  ParamReader planParams(driverParams);
  const FaultSchedule schedule(readFaultPlan(planParams, joints.size()));
  const ActionSource input = readOutputType(planParams);
  const Transitions data = readDataset(dataset);

  ros::AsyncSpinner spinner(1);
  spinner.start();
  FaultCampaignScorer scorer(nh, joints, "repaired_effort", "fault_campaign/sent", imputer + ": live repair");
  scorer.reserve(static_cast<std::size_t>(steps));
  const std::string log = std::string(std::getenv("ROS_LOG_DIR") ? std::getenv("ROS_LOG_DIR") : "/tmp") +
                          "/fault_driver_" + std::to_string(getpid());
  int restarts = 0;
  auto driver = std::make_unique<test::NodeProcess>(CORIMP_FAULT_DRIVER_NODE, driverName, log + ".log");
  ASSERT_TRUE(driver->started());
  for (const FaultEvent& event : schedule.events()) {
    if (event.kind != FaultKind::PublisherRestart) continue;
    sleepUntilNs(startNs + event.begin * periodNs);
    driver->signal(SIGKILL);
    driver->wait(5.0);
    sleepUntilNs(startNs + event.end * periodNs);
    driver = std::make_unique<test::NodeProcess>(CORIMP_FAULT_DRIVER_NODE, driverName,
                                                 log + "." + std::to_string(++restarts) + ".log");
  }
  sleepUntilNs(startNs + steps * periodNs + 500000000);
  EXPECT_EQ(driver->wait(10.0), 0) << driver->output();
  CampaignRecord record = scorer.finish();
  spinner.stop();
  ASSERT_EQ(scorer.error(), "");

  record.schedule = &schedule;
  record.truth = &data.actions;
  record.startNs = startNs;
  record.rate = rate;
  record.input = input;
  std::uint64_t seqBackwards = 0;  // the node's seq restarts only if the node does
  for (std::size_t i = 1; i < record.outputs.size(); ++i)
    seqBackwards += record.outputs[i].seq < record.outputs[i - 1].seq;
  const std::vector<FaultRow> rows = reportFaultCampaign(record);
  // The node, the clock and this test (the driver too) run as the .test's rt_prefix says.
  const bool realtime = sched_getscheduler(0) == SCHED_FIFO;
  char header[512];
  std::snprintf(
      header, sizeof header, "imputer_node at %.0f Hz for %.0f s, %s, %s, %s, seed %llu; %s\n\n", rate, seconds,
      input == ActionSource::Float64MultiArray ? "a Float64MultiArray group command per step" : "a Float64 per joint",
      ros::Time::isSimTime() ? "sim time (rosbag play --loop --clock)" : "wall time",
      realtime ? "control path under SCHED_FIFO 20" : "normal scheduling",
      static_cast<unsigned long long>(schedule.config().seed), machine().c_str());
  const std::string table = faultTableMarkdown(rows);
  std::printf("\n%s%s\n", header, table.c_str());
  if (!report.empty()) {
    std::ofstream(report + ".md") << header << table;
    std::ofstream(report + ".json") << faultTableJson(rows) << "\n";
    // the raw record, for a look at one step: every output, every step sent, every status
    std::ofstream outputs(report + "-outputs.csv");
    outputs << "received_ns,seq";
    for (const std::string& joint : joints) outputs << ",tag_" << joint << ",effort_" << joint;
    outputs << "\n";
    outputs.precision(17);
    for (const CampaignOutput& out : record.outputs) {
      outputs << out.receivedNs << "," << out.seq;
      for (std::size_t j = 0; j < out.tags.size(); ++j) outputs << "," << out.tags[j] << "," << out.effort[j];
      outputs << "\n";
    }
    std::ofstream sent(report + "-sent.csv");
    sent << "step,sent_ns,finite\n";
    for (const CampaignSentStep& s : record.sent) sent << s.step << "," << s.sentNs << "," << s.finite << "\n";
    std::ofstream statuses(report + "-statuses.csv");
    // the group command counters: -1 on Float64 input
    statuses << "received_ns,level,message,repeated_group_commands,bad_group_commands\n";
    for (const CampaignStatus& s : record.statuses)
      statuses << s.receivedNs << "," << s.level << ",\"" << s.message << "\"," << s.repeatedGroupCommands << ","
               << s.badGroupCommands << "\n";
    std::ofstream(report + "-start.txt") << "start_ns " << startNs << "\nrate " << rate << "\n";
  }

  EXPECT_EQ(seqBackwards, 0u) << "imputer_node restarted";
  if (input == ActionSource::Float64MultiArray) {
    // the driver's arrays, NaN entries and labelled layouts alike, must all read: one that does not is a step lost
    ASSERT_FALSE(record.statuses.empty());
    EXPECT_EQ(record.statuses.back().badGroupCommands, 0) << "imputer_node could not read some group commands";
  }
  ASSERT_GT(record.outputs.size(), static_cast<std::size_t>(steps / 2));
  // Whatever the load: no NaN, observed values bit-exact, nothing lost on the wire, every fault named.
  // Without real-time scheduling, lost steps and recovery (a run of whole steps, an OK status) say how busy
  // the machine was: reported, not judged. With it, every fault recovers, and lost steps (the node running,
  // stalled, or two steps merged) stay rare: none in a quiet machine's 60 s runs (bench/fault_campaign.sh), but
  // a loaded CI machine may still stall the node for longer than its queues hold.
  if (!realtime) std::printf("not real-time (no CAP_SYS_NICE?): lost steps and recovery are reported only\n");
  // Lost steps while the node ran are the node's doing; stalled and merged ones are the machine's (a VM's
  // hypervisor can deschedule even a SCHED_FIFO thread: one CI run lost 16 steps of 10909 that way), so
  // they get a looser bound, and the message says which it was.
  std::uint64_t lost = 0, stalledOrMerged = 0, sent = 0;
  std::string breakdown;
  for (const FaultRow& row : rows) {
    if (row.kind == FaultKind::ClockJump) continue;  // its steps are in the other rows too
    lost += row.lostSteps;
    stalledOrMerged += row.stalledSteps + row.mergedSteps;
    sent += row.sentSteps;
    breakdown += std::string(" ") + toString(row.kind) + ": " + std::to_string(row.lostSteps) + " lost, " +
                 std::to_string(row.stalledSteps) + " stalled, " + std::to_string(row.mergedSteps) + " merged;";
  }
  if (realtime) {
    EXPECT_LE(lost, sent / 1000) << "steps lost while the node ran, of " << sent << " sent:" << breakdown;
    EXPECT_LE(stalledOrMerged, sent / 200) << "steps stalled or merged, of " << sent << " sent:" << breakdown;
  }
  for (const FaultRow& row : rows) {
    const std::string kind = toString(row.kind);
    EXPECT_GT(row.outputs, 0u) << kind;
    EXPECT_EQ(row.lostInTransport, 0u) << kind << ": outputs published but never received";
    EXPECT_EQ(row.nonFinite, 0u) << kind << ": NaN/inf published";
    EXPECT_EQ(row.passThroughErrors, 0u) << kind << ": observed values not passed through bit-exact";
    if (row.kind == FaultKind::None) continue;
    if (realtime) {
      EXPECT_EQ(row.recovered, row.injected) << kind;
    }
    EXPECT_EQ(row.explained, row.injected) << kind << ": /diagnostics did not name every fault";
  }
}

}  // namespace
}  // namespace corimp

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_fault_campaign");
  return RUN_ALL_TESTS();
}
