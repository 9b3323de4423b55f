#pragma once
// The ros_params fuzz target: a YAML file of node params, as roslaunch would load it, read by every node.

#include <string>

namespace corimp::fuzz {

/// Loads `input` as <rosparam command="load"> would (rosparam_yaml.h) and runs each node's loadParams() on
/// it, without a master. Node N reads the file's section N if it has one (train.yaml's layout, loaded at
/// the root), else the whole file (a config loaded inside the <node> tag). Accepted if a node accepts it;
/// otherwise a corimp::Error listing each node's line. A node that rejects with anything but a
/// corimp::Error, or without a message, is a FuzzFailure.
void rosParamsTarget(const std::string& input, const std::string& scratch);

}  // namespace corimp::fuzz
