// bag_to_hdf5 BAG... -o OUT.hdf5 --config converter.yaml: rosbags -> one D4RL-layout dataset.
#include <ros/init.h>

#include <cstdio>

#include "corimp/ros/bag_converter.h"
#include "tool_support.h"

// Ctrl-C ends the conversion through an exception, so the temporary output is removed.
int main(int argc, char** argv) {
  CLI::App app{"Convert rosbags (joint states, effort commands) to a D4RL-layout HDF5 dataset", "bag_to_hdf5"};
  std::vector<std::string> bags;
  std::string output, config_path, json_path;
  bool quiet = false;
  app.add_option("bags", bags, "ROS 1 bags, rosbag2 folders or .mcap / .db3 files, converted together in time order")
      ->required();
  app.add_option("-o,--output", output, "dataset to write (.hdf5); appears only when complete")->required();
  app.add_option("--config", config_path, "converter config (see config/converter.yaml)")->required();
  app.add_option("--json", json_path, "also write the conversion report as JSON to this file");
  app.add_flag("-q,--quiet", quiet, "no progress on stderr");
  // roslaunch appends __name:= and __log:= to a node's arguments; they are not bags.
  std::vector<std::string> args;
  ros::removeROSArgs(argc, argv, args);
  std::vector<char*> arg_pointers;
  for (std::string& arg : args) arg_pointers.push_back(arg.data());
  return corimp::tools::runTool(app, static_cast<int>(arg_pointers.size()), arg_pointers.data(), [&] {
    corimp::BagConverter converter(corimp::loadConverterConfig(config_path), bags);
    bool progress_shown = false;
    corimp::ProgressHooks<corimp::ConversionProgress> progress;
    if (!quiet)
      progress.report = [&progress_shown](const corimp::ConversionProgress& p) {
        progress_shown = true;
        const double rate = p.messages / p.elapsed_seconds;
        std::fprintf(stderr, "\rbag_to_hdf5: %lld / %lld msgs  %.0f msgs/s  ETA %.0f s   ",
                     static_cast<long long>(p.messages), static_cast<long long>(p.total_messages), rate,
                     (p.total_messages - p.messages) / rate);
      };
    progress.stop = [] { return corimp::tools::stopFlag().load(); };
    corimp::tools::installStopHandlers();
    const auto end_progress_line = [&] {
      if (progress_shown) std::fprintf(stderr, "\n");
    };
    corimp::ConversionReport report;
    try {
      report = converter.convert(output, progress);
    } catch (...) {
      end_progress_line();  // the error gets a line of its own
      throw;
    }
    end_progress_line();
    std::printf(
        "%s: %lld rows, %lld episodes from %lld messages of %lld recordings in %.2f s (%.0f msgs/s); dropped "
        "samples %lld, "
        "stale action entries %lld, missing rewards %lld, late messages %lld, discarded episodes %lld (%lld rows)\n",
        output.c_str(), static_cast<long long>(report.rows), static_cast<long long>(report.episodes),
        static_cast<long long>(report.messages), static_cast<long long>(report.recordings), report.seconds,
        report.messages / report.seconds, static_cast<long long>(report.dropped_samples),
        static_cast<long long>(report.stale_action_entries), static_cast<long long>(report.missing_rewards),
        static_cast<long long>(report.late_messages), static_cast<long long>(report.discarded_episodes),
        static_cast<long long>(report.discarded_rows));
    if (!json_path.empty()) {
      nlohmann::json json = {{"output", output},
                             {"rows", report.rows},
                             {"episodes", report.episodes},
                             {"messages", report.messages},
                             {"recordings", report.recordings},
                             {"seconds", report.seconds},
                             {"messages_per_second", report.messages / report.seconds},
                             {"dropped_samples", report.dropped_samples},
                             {"stale_action_entries", report.stale_action_entries},
                             {"missing_rewards", report.missing_rewards},
                             {"late_messages", report.late_messages},
                             {"discarded_episodes", report.discarded_episodes},
                             {"discarded_rows", report.discarded_rows},
                             {"metadata", report.metadata}};
      corimp::writeJsonFile(json_path, json);
    }
  });
}
