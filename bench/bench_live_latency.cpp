// bench_live_latency: end-to-end latency of imputer_node — the last input message of a step published
// here -> the RepairedEffort received here (two local TCP hops plus the tick) — at 100 Hz and 1 kHz for 6
// and 12 channels, with a third of the channels NaN every step so the model runs on every tick. Reports
// p50 / p99 / max, the node's CPU use, and the node's own receive -> publish latency (from /diagnostics).
// Peers in the same run: imputer_node with the zero model (the pipeline without the network) and
// topic_tools' C++ relay of one Float64 (the ROS transport floor). Starts its own rosmaster. --rates,
// --channels and --methods pick cases; --imputer-node measures another build (before/after a change);
// --fifo-priority runs everything under SCHED_FIFO, so a loaded machine's other work does not set the tail.
// --context-modes adds corimp_ctx fed a JointState state before each step's efforts: causal (latency from
// the step's last effort, as above) and delayed (each row goes out when the next step's state arrives, so
// its latency runs from that state's publication). --inputs float64_multi_array measures the same models fed one
// std_msgs/Float64MultiArray group command per step instead of a Float64 per channel; every row also gives the
// RMSE of the repaired (NaN) entries against the values a full step would have carried, which must not depend on
// the input type.
#include <diagnostic_msgs/DiagnosticArray.h>
#include <ros/ros.h>
#include <sched.h>
#include <signal.h>
#include <std_msgs/Float64.h>
#include <std_msgs/Float64MultiArray.h>
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <mutex>
#include <nlohmann/json.hpp>
#include <sensor_msgs/JointState.h>
#include <sstream>
#include <thread>

#include "bench_util.h"
#include "corimp/RepairedEffort.h"
#include "corimp/impute/imputer_factory.h"

namespace {

using Clock = std::chrono::steady_clock;

pid_t spawn(const std::vector<std::string>& argv) {
  const pid_t pid = fork();
  if (pid == 0) {
    std::vector<char*> args;
    for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    execv(args[0], args.data());
    _exit(127);
  }
  return pid;
}

void stop(pid_t pid) {
  kill(pid, SIGINT);
  for (int i = 0; i < 100; ++i) {
    if (waitpid(pid, nullptr, WNOHANG) == pid) return;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  kill(pid, SIGKILL);
  waitpid(pid, nullptr, 0);
}

/// user + system CPU seconds of process `pid` so far
double cpuSeconds(pid_t pid) {
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  std::string text((std::istreambuf_iterator<char>(stat)), std::istreambuf_iterator<char>());
  std::istringstream fields(text.substr(text.rfind(')') + 2));
  std::string skip;
  for (int i = 0; i < 11; ++i) fields >> skip;  // fields 3..13
  double utime = 0, stime = 0;
  fields >> utime >> stime;
  return (utime + stime) / static_cast<double>(sysconf(_SC_CLK_TCK));
}

struct Result {
  std::string subject;
  double rate = 0;
  int channels = 0;
  std::size_t samples = 0;
  std::size_t sent = 0;
  std::size_t extra = 0;                                   // outputs answering no step
  double p50 = 0, p99 = 0, max = 0;                        // microseconds
  double cpu = 0;                                          // percent of one core
  double nodeMean = 0, nodeMax = 0;                        // microseconds, the node's own receive -> publish
  double rmse = 0;                                         // of the repaired entries, over the answered steps
  std::vector<std::pair<std::size_t, double>> samples_us;  // (step, latency) in order of arrival
};

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return std::nan("");
  const std::size_t k = static_cast<std::size_t>(q * static_cast<double>(v.size() - 1) + 0.5);
  std::nth_element(v.begin(), v.begin() + static_cast<long>(k), v.end());
  return v[k];
}

/// channel j's value in every step but channel 0's (which carries the step): what a repaired entry is scored on
double sentValue(std::size_t channel) { return 0.1 * static_cast<double>(channel); }

/// One measurement: `channels` Float64 inputs (or with `array`, one Float64MultiArray of them) at `rate` for
/// `seconds` into a freshly started process; with a `contextMode` (causal | delayed), each step's JointState state
/// first.
Result measure(const std::string& subject, const std::vector<std::string>& command, const std::string& name,
               double rate, int channels, int missing, double seconds, bool relay, const std::string& contextMode = "",
               bool array = false) {
  ros::NodeHandle nh;
  const std::string ns = "/" + name;
  std::vector<ros::Publisher> inputs;
  std::vector<std::string> topics, joints;
  for (int j = 0; j < channels; ++j) {
    joints.push_back("j" + std::to_string(j));
    topics.push_back(ns + "/in/j" + std::to_string(j));
  }
  ros::param::set(ns + "/joints", joints);
  ros::param::set(ns + "/effort_topics", topics);
  ros::param::set(ns + "/rate", rate);
  ros::param::set(ns + "/diagnostics_period", 0.5);
  ros::param::set(ns + "/repaired_topic", ns + "/repaired");
  if (array) {
    ros::param::set(ns + "/input_type", std::string("float64_multi_array"));
    ros::param::set(ns + "/effort_array_topic", ns + "/in_array");
  }
  const bool withState = !contextMode.empty();
  const bool delayed = contextMode == "delayed";
  if (withState) {
    ros::param::set(ns + "/context_topic", ns + "/state");
    ros::param::set(ns + "/context_mode", contextMode);
  }
  const pid_t pid = spawn(command);

  std::mutex mutex;
  std::vector<Clock::time_point> sentAt;                  // per step, when its last input was published
  std::vector<std::uint8_t> answered;                     // per step, whether its first output has been timed
  std::vector<std::pair<std::size_t, double>> latencies;  // (step, us)
  std::size_t extra = 0;                                  // outputs not answering a step (watchdog ticks, repeats)
  double nodeMean = 0, nodeMax = 0;
  double squaredError = 0;  // of the repaired entries of answered steps
  std::size_t repairedEntries = 0;
  const auto record = [&](std::size_t step, bool fresh, const corimp::RepairedEffort* repaired) {
    const auto now = Clock::now();
    std::lock_guard<std::mutex> lock(mutex);
    if (!fresh || step >= sentAt.size() || answered[step] || sentAt[step] == Clock::time_point::max()) {
      ++extra;
      return;
    }
    answered[step] = 1;
    latencies.emplace_back(step, std::chrono::duration<double, std::micro>(now - sentAt[step]).count());
    for (std::size_t j = 0; repaired && j < repaired->effort.size(); ++j) {
      if (!repaired->imputed[j]) continue;
      const double error = repaired->effort[j] - sentValue(j);
      squaredError += error * error;
      ++repairedEntries;
    }
  };
  ros::Subscriber sub;
  const ros::TransportHints hints = ros::TransportHints().tcpNoDelay();
  // The step index travels in the value of channel 0, so each output is matched to its own step; an
  // output whose channel 0 was not observed (a watchdog tick) answers no step.
  if (relay) {
    sub = nh.subscribe<std_msgs::Float64>(
        ns + "/out", 1000,
        [&](const std_msgs::Float64::ConstPtr& msg) { record(static_cast<std::size_t>(msg->data), true, nullptr); },
        ros::VoidConstPtr(), hints);
  } else {
    sub = nh.subscribe<corimp::RepairedEffort>(
        ns + "/repaired", 1000,
        [&](const corimp::RepairedEffort::ConstPtr& msg) {
          record(static_cast<std::size_t>(msg->effort[0] * 1e6 + 0.5), msg->observed[0] != 0, msg.get());
        },
        ros::VoidConstPtr(), hints);
  }
  ros::Subscriber diag = nh.subscribe<diagnostic_msgs::DiagnosticArray>("/diagnostics", 10, [&](const auto& msg) {
    for (const auto& status : msg->status) {
      if (status.name != ns + ": live repair") continue;
      for (const auto& kv : status.values) {
        std::lock_guard<std::mutex> lock(mutex);
        if (kv.key == "latency mean s") nodeMean = std::max(nodeMean, std::stod(kv.value) * 1e6);
        if (kv.key == "latency max s") nodeMax = std::max(nodeMax, std::stod(kv.value) * 1e6);
      }
    }
  });
  for (int j = 0; j < (relay ? 1 : array ? 0 : channels); ++j)
    inputs.push_back(nh.advertise<std_msgs::Float64>(relay ? ns + "/in" : topics[j], 1000));
  ros::Publisher arrayPub;
  std_msgs::Float64MultiArray group;
  if (array) {
    arrayPub = nh.advertise<std_msgs::Float64MultiArray>(ns + "/in_array", 1000);
    group.data.assign(static_cast<std::size_t>(channels), 0.0);
  }
  ros::Publisher statePub;
  sensor_msgs::JointState state;
  if (withState) {
    statePub = nh.advertise<sensor_msgs::JointState>(ns + "/state", 1000);
    state.name = joints;
    state.position.assign(static_cast<std::size_t>(channels), 0.0);
    state.velocity.assign(static_cast<std::size_t>(channels), 0.0);
  }
  // Wait for the connections both ways, then a second of warm-up that is not recorded.
  const auto ready = Clock::now() + std::chrono::seconds(20);
  while (Clock::now() < ready) {
    bool ok = sub.getNumPublishers() > 0 && (!withState || statePub.getNumSubscribers() > 0) &&
              (!array || arrayPub.getNumSubscribers() > 0);
    for (const auto& pub : inputs) ok = ok && pub.getNumSubscribers() > 0;
    if (ok) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  const auto period = std::chrono::nanoseconds(static_cast<long>(1e9 / rate));
  const std::size_t warmup = static_cast<std::size_t>(rate);
  const std::size_t steps = warmup + static_cast<std::size_t>(rate * seconds);
  {
    std::lock_guard<std::mutex> lock(mutex);
    sentAt.assign(steps, Clock::time_point::max());
    answered.assign(steps, 0);
  }
  double cpuStart = 0;
  auto due = Clock::now();
  std_msgs::Float64 msg;
  for (std::size_t step = 0; step < steps && ros::ok(); ++step) {
    if (step == warmup) {
      cpuStart = cpuSeconds(pid);
      std::lock_guard<std::mutex> lock(mutex);
      latencies.clear();
      extra = 0;
      squaredError = 0;
      repairedEntries = 0;
    }
    std::this_thread::sleep_until(due);
    due += period;
    if (withState) {
      // the step's state before its efforts, as a controller reads its state before it commands
      for (int j = 0; j < channels; ++j) {
        state.position[static_cast<std::size_t>(j)] = 0.01 * static_cast<double>((step + j) % 100);
        state.velocity[static_cast<std::size_t>(j)] = -0.01 * static_cast<double>((step + 2 * j) % 100);
      }
      if (delayed && step > 0) {
        std::lock_guard<std::mutex> lock(mutex);
        sentAt[step - 1] = Clock::now();  // this state completes the previous step's row
      }
      statePub.publish(state);
    }
    // channel 0 carries the step (x 1e-6 stays inside the action range); the last `missing` are NaN
    const auto value = [&](std::size_t j) {
      const bool nan = static_cast<int>(j) >= channels - missing && !relay;
      return j == 0 ? static_cast<double>(step) * (relay ? 1.0 : 1e-6)
                    : (nan ? std::numeric_limits<double>::quiet_NaN() : sentValue(j));
    };
    if (array) {
      for (std::size_t j = 0; j < group.data.size(); ++j) group.data[j] = value(j);
      if (!delayed) {
        std::lock_guard<std::mutex> lock(mutex);
        sentAt[step] = Clock::now();
      }
      arrayPub.publish(group);
    }
    for (std::size_t j = 0; j < inputs.size(); ++j) {
      msg.data = value(j);
      if (j + 1 == inputs.size() && !delayed) {
        std::lock_guard<std::mutex> lock(mutex);
        sentAt[step] = Clock::now();
      }
      inputs[j].publish(msg);
    }
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(600));  // last outputs and a diagnostics status
  const double cpu = cpuSeconds(pid) - cpuStart;
  stop(pid);
  Result r;
  r.subject = subject;
  r.rate = rate;
  r.channels = relay ? 1 : channels;
  std::lock_guard<std::mutex> lock(mutex);
  std::vector<double> us;
  for (const auto& sample : latencies) us.push_back(sample.second);
  r.samples = us.size();
  r.extra = extra;
  r.sent = steps - warmup - (delayed ? 1 : 0);  // the last step's row waits for a state that never comes
  r.p50 = percentile(us, 0.50);
  r.p99 = percentile(us, 0.99);
  r.max = us.empty() ? std::nan("") : *std::max_element(us.begin(), us.end());
  r.samples_us = std::move(latencies);
  r.cpu = 100.0 * cpu / seconds;
  r.nodeMean = nodeMean;
  r.nodeMax = nodeMax;
  r.rmse = repairedEntries ? std::sqrt(squaredError / static_cast<double>(repairedEntries)) : std::nan("");
  return r;
}

/// A model over `channels` dims taking `contextColumns` context columns, saved in `dir`.
std::string writeModel(const std::string& dir, const std::string& method, int channels, int missing,
                       int contextColumns = 0) {
  // The paper's CORIMP (2 x 1024), corimp_ctx's 2 x 256, for the latency; one epoch on random rows: the
  // weights do not matter here.
  corimp::ImputerSettings options;
  options.max_epochs = 1;
  options.patience = 1;
  auto imputer = corimp::makeImputer(method, options);
  const Eigen::Index rows = 64;
  corimp::MatrixF actions = corimp::MatrixF::Random(rows, channels) * 0.5f;
  corimp::ActionMask mask = corimp::ActionMask::Ones(rows, channels);
  for (Eigen::Index i = 0; i < rows; i += 2) mask.row(i).tail(missing).setZero();
  imputer->fit(actions, mask, corimp::MatrixF::Random(rows, contextColumns));
  const std::string path =
      dir + "/" + method + "_" + std::to_string(channels) + "_" + std::to_string(contextColumns) + ".h5";
  corimp::saveImputer(*imputer, path);
  return path;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"imputer_node end-to-end latency at 100 Hz and 1 kHz, 6 and 12 channels, against peers",
               "bench_live_latency"};
  double seconds = 5.0;
  std::string json_path;
  std::vector<double> rates = {100.0, 1000.0};
  std::vector<int> channelCounts = {6, 12};
  std::vector<std::string> methods = {"corimp", "zero"};
  app.add_option("--seconds", seconds, "measured seconds per case (after 1 s of warm-up)")->default_val(5.0);
  app.add_option("--json", json_path, "also write the results as JSON to this file");
  std::string samples_dir;
  app.add_option("--samples-dir", samples_dir, "also write every latency sample, one CSV (step,latency_us) per case");
  app.add_option("--rates", rates, "input rates in Hz")->delimiter(',')->default_str("100,1000");
  app.add_option("--channels", channelCounts, "channel counts")->delimiter(',')->default_str("6,12");
  app.add_option("--methods", methods, "models imputer_node loads (any impute_dataset method)")
      ->delimiter(',')
      ->default_str("corimp,zero");
  std::vector<std::string> inputTypes = {"float64", "float64_multi_array"};
  app.add_option("--inputs", inputTypes,
                 "input types of the method rows: a Float64 per channel, one Float64MultiArray per step")
      ->delimiter(',')
      ->default_str("float64,float64_multi_array")
      ->check(CLI::IsMember({"float64", "float64_multi_array"}));
  std::vector<std::string> contextModes = {"causal", "delayed"};
  app.add_option("--context-modes", contextModes,
                 "also corimp_ctx with a state topic in these context modes (causal, delayed; none = skip)")
      ->delimiter(',')
      ->default_str("causal,delayed")
      ->check(CLI::IsMember({"causal", "delayed", "none"}));
  std::string imputerNode = CORIMP_IMPUTER_NODE;
  app.add_option("--imputer-node", imputerNode, "imputer_node executable to measure (another build of it)")
      ->default_str(CORIMP_IMPUTER_NODE);
  int priority = 0;
  app.add_option("--fifo-priority", priority,
                 "run this bench and the measured processes under SCHED_FIFO at this priority (as a robot runs its "
                 "control path), so other load on the machine does not decide the tail; 0 = normal scheduling")
      ->default_val(0)
      ->check(CLI::Range(0, 99));
  CLI11_PARSE(app, argc, argv);
  corimp::bench::printMachine();

  const int port = 11800 + static_cast<int>(getpid() % 100);
  const std::string master = "http://127.0.0.1:" + std::to_string(port);
  setenv("ROS_MASTER_URI", master.c_str(), 1);
  setenv("ROS_IP", "127.0.0.1", 0);
  const pid_t masterPid = spawn({"/usr/bin/python3", "/usr/bin/rosmaster", "--core", "-p", std::to_string(port)});
  std::this_thread::sleep_for(std::chrono::seconds(2));
  if (priority > 0) {
    // Before ros::init and the spawns: roscpp's threads and the measured processes inherit the policy.
    const sched_param parameter{priority};
    if (sched_setscheduler(0, SCHED_FIFO, &parameter) != 0) {
      std::perror("bench_live_latency: --fifo-priority: sched_setscheduler");
      stop(masterPid);
      return 1;
    }
  }
  ros::init(argc, argv, "bench_live_latency", ros::init_options::NoSigintHandler);
  ros::AsyncSpinner spinner(2);
  spinner.start();

  const std::string dir = std::filesystem::temp_directory_path() / ("corimp_bench_live_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  std::vector<Result> results;
  int id = 0;
  for (double rate : rates) {
    for (int channels : channelCounts) {
      const int missing = channels / 3;
      for (const std::string& method : methods) {
        const std::string model = writeModel(dir, method, channels, missing);
        for (const std::string& input : inputTypes) {
          const std::string name = "imputer_" + std::to_string(id++);
          const bool array = input == "float64_multi_array";
          // stale_after / max_wait as config/imputer.yaml's defaults for this rate
          results.push_back(measure((array ? "array " : "imputer_node ") + method,
                                    {imputerNode, "__name:=" + name, "_model_file:=" + model}, name, rate, channels,
                                    missing, seconds, false, "", array));
        }
      }
      for (const std::string& mode : contextModes) {
        if (mode == "none") continue;
        // the state is each joint's position and velocity: 2 x channels columns, twice that for the transition
        const int stateColumns = 2 * channels;
        const std::string name = "imputer_" + std::to_string(id++);
        const std::string model =
            writeModel(dir, "corimp_ctx", channels, missing, mode == "delayed" ? 2 * stateColumns : stateColumns);
        results.push_back(measure("corimp_ctx " + mode, {imputerNode, "__name:=" + name, "_model_file:=" + model}, name,
                                  rate, channels, missing, seconds, false, mode));
      }
    }
    const std::string name = "relay_" + std::to_string(id++);
    results.push_back(measure(
        "topic_tools relay", {"/usr/lib/topic_tools/relay", "/" + name + "/in", "/" + name + "/out", "__name:=" + name},
        name, rate, 1, 0, seconds, true));
  }
  spinner.stop();
  ros::shutdown();
  stop(masterPid);
  std::filesystem::remove_all(dir);

  std::printf("%-22s %7s %4s %11s %6s %9s %9s %9s %7s %10s %10s %9s\n", "subject", "rate Hz", "ch", "answered", "extra",
              "p50 us", "p99 us", "max us", "cpu %", "node mean", "node max", "rmse");
  nlohmann::json json = nlohmann::json::array();
  for (std::size_t i = 0; i < results.size() && !samples_dir.empty(); ++i) {
    std::filesystem::create_directories(samples_dir);
    std::ofstream csv(samples_dir + "/case" + std::to_string(i) + ".csv");
    csv << "# " << results[i].subject << ", " << results[i].rate << " Hz, " << results[i].channels
        << " channels\nstep,latency_us\n";
    for (const auto& [step, us] : results[i].samples_us) csv << step << "," << us << "\n";
  }
  for (const Result& r : results) {
    std::printf("%-22s %7.0f %4d %5zu/%-5zu %6zu %9.1f %9.1f %9.1f %7.1f %10.1f %10.1f %9.5f\n", r.subject.c_str(),
                r.rate, r.channels, r.samples, r.sent, r.extra, r.p50, r.p99, r.max, r.cpu, r.nodeMean, r.nodeMax,
                r.rmse);
    json.push_back({{"subject", r.subject},
                    {"rate_hz", r.rate},
                    {"channels", r.channels},
                    {"answered", r.samples},
                    {"sent", r.sent},
                    {"extra_outputs", r.extra},
                    {"p50_us", r.p50},
                    {"p99_us", r.p99},
                    {"max_us", r.max},
                    {"cpu_percent", r.cpu},
                    {"node_latency_mean_us", r.nodeMean},
                    {"node_latency_max_us", r.nodeMax},
                    {"rmse", r.rmse},
                    {"fifo_priority", priority}});
  }
  double load[3] = {0, 0, 0};
  getloadavg(load, 3);
  std::printf(
      "p99 target at 1 kHz: < 1000 us. corimp_ctx delayed: from the publication of the next step's state\n"
      "(which completes the row) to the row's arrival; the others from the step's last effort ('array': the\n"
      "step's one Float64MultiArray). rmse: the repaired entries against the values a full step carries.\n"
      "answered = steps whose first output arrived (latency samples);\n"
      "extra = outputs answering no step (watchdog ticks when inputs were late). 'node' = imputer_node's own\n"
      "receive -> publish, worst mean/max of its diagnostics windows. The relay peer forwards one channel\n"
      "without TCP_NODELAY on its input. Load average at the end: %.2f on %ld cores; scheduling: %s.\n",
      load[0], sysconf(_SC_NPROCESSORS_ONLN),
      priority > 0 ? ("SCHED_FIFO " + std::to_string(priority)).c_str() : "normal");
  if (!json_path.empty()) std::ofstream(json_path) << json.dump(2) << "\n";
  return 0;
}
