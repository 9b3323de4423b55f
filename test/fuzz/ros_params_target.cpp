#include "ros_params_target.h"

#include <ros/console.h>
#include <ros/master.h>
#include <ros/ros.h>

#include <fstream>
#include <functional>
#include <iterator>
#include <new>
#include <typeinfo>
#include <vector>

#include "corimp/data/error.h"
#include "corimp/data/text.h"
#include "corimp/ros/agent_training_node.h"
#include "corimp/ros/channel_dropper.h"
#include "corimp/ros/experiment_node.h"
#include "corimp/ros/imputer_node.h"
#include "corimp/ros/imputer_training_node.h"
#include "corimp/ros/param_reader.h"
#include "corimp/ros/repair_monitor.h"
#include "corimp/ros/sim_bridge.h"
#include "fuzz_targets.h"
#include "rosparam_yaml.h"

namespace corimp::fuzz {
namespace {

/// The FATAL lines logged: where the training nodes' loadParams() says why it returned false.
class FatalLines : public ros::console::LogAppender {
 public:
  void log(ros::console::Level level, const char* text, const char*, const char*, int) override {
    if (level == ros::console::levels::Fatal) lines.emplace_back(text);
  }
  std::vector<std::string> lines;
};

/// roscpp started without a master: NodeHandles (which the node classes take) need ros::init and start,
/// and start registers two services with the master. Its address is a closed port on this machine and
/// the retries are cut short, so that fails at once; the params come from the tree, never from a server.
FatalLines& startRosWithoutMaster() {
  static FatalLines* fatal = [] {
    ros::master::setRetryTimeout(ros::WallDuration(0, 1));
    ros::M_string remappings{{"__master", "http://127.0.0.1:1/"}, {"__ip", "127.0.0.1"}};
    ros::init(remappings, "corimp_fuzz_params", ros::init_options::NoSigintHandler | ros::init_options::NoRosout);
    ros::start();
    auto* appender = new FatalLines;
    ros::console::register_appender(appender);
    return appender;
  }();
  return *fatal;
}

/// A node's loadParams() on a ParamReader: true when it accepted, false (after a FATAL line) or an
/// exception when it rejected.
using LoadParams = std::function<bool(ParamReader&)>;

template <class Node>
LoadParams throwing() {
  return [](ParamReader& params) {
    Node node(ros::NodeHandle(), ros::NodeHandle(params.ns()));
    node.loadParams(params);
    return true;
  };
}

template <class Node>
LoadParams returning() {
  return [](ParamReader& params) {
    Node node(ros::NodeHandle(), ros::NodeHandle(params.ns()));
    return node.loadParams(params);
  };
}

struct NodeUnderTest {
  std::string name;  ///< as the launch files name it: its private namespace
  LoadParams load;
};

const std::vector<NodeUnderTest>& nodes() {
  static const std::vector<NodeUnderTest> all = {
      {"imputer_node", throwing<ImputerNode>()},
      {"channel_dropper", throwing<ChannelDropper>()},
      {"sim_node", throwing<SimBridge>()},
      {"repair_monitor", throwing<RepairMonitor>()},
      {"imputer_training", returning<ImputerTrainingNode>()},
      {"agent_training", returning<AgentTrainingNode>()},
      {"experiment", throwing<ExperimentNode>()},
  };
  return all;
}

/// "<node>: <line>" for the rejection's line; a FuzzFailure if it is empty or spans lines.
std::string rejection(const std::string& node, const std::string& line) {
  if (line.empty()) throw FuzzFailure(node + " rejected the params without a message");
  if (line.find('\n') != std::string::npos) throw FuzzFailure(node + " logged a FATAL over lines: " + oneLine(line));
  return node + ": " + line;
}

}  // namespace

void rosParamsTarget(const std::string& input, const std::string&) {
  FatalLines& fatal = startRosWithoutMaster();
  std::ifstream file(input, std::ios::binary);
  const std::string text((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
  const XmlRpc::XmlRpcValue tree = rosparamTree(text, input);
  std::vector<std::string> rejections;
  bool accepted = false;
  for (const NodeUnderTest& node : nodes()) {
    const bool own_section = tree.hasMember(node.name) && tree[node.name].getType() == XmlRpc::XmlRpcValue::TypeStruct;
    ParamReader params(own_section ? tree[node.name] : tree, "/" + node.name);
    fatal.lines.clear();
    try {
      if (node.load(params)) {
        accepted = true;
        continue;
      }
      if (fatal.lines.empty()) throw FuzzFailure(node.name + " returned false without a FATAL line");
      rejections.push_back(rejection(node.name, fatal.lines.back()));
    } catch (const Error& e) {
      rejections.push_back(rejection(node.name, oneLine(e.what())));  // as loadParamsOrFatal prints it
    } catch (const FuzzFailure&) {
      throw;
    } catch (const std::bad_alloc&) {
      throw;
    } catch (const std::exception& e) {
      throw FuzzFailure(node.name + " rejected the params with a " + typeid(e).name() +
                        ", not a corimp::Error: " + oneLine(e.what()));
    }
  }
  if (!accepted) throw Error("no node takes these params (" + joined(rejections, " | ") + ")");
}

}  // namespace corimp::fuzz
