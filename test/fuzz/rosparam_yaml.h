#pragma once
// A YAML file as roslaunch's <rosparam command="load" file="..."/> puts it on the parameter server, without
// a master: PyYAML's typing of plain scalars (YAML 1.1: yes/no are booleans, 1e5 is a string), then what
// XML-RPC can carry (no null, integers of 32 bits), a map's keys joined into names ("a/b" nests).

#include <xmlrpcpp/XmlRpcValue.h>

#include <string>

namespace corimp::fuzz {

/// The struct the server would hold in the namespace the file is loaded into. Throws corimp::Error naming
/// `source` where roslaunch would refuse the file (bad YAML, not a map, a null, an integer beyond 32 bits, a
/// key that is not a name or leaves the namespace). Not covered: rosparam's !degrees / !radians and
/// deg()/rad() angles, YAML merge keys.
XmlRpc::XmlRpcValue rosparamTree(const std::string& text, const std::string& source);

}  // namespace corimp::fuzz
