#pragma once
// A std_msgs/Float64MultiArray group command as a controller sends one: `data` in joint order, or labelled with
// one dimension of size 1 per joint (what GroupCommand reads a label from).

#include <std_msgs/Float64MultiArray.h>

#include <string>
#include <vector>

namespace corimp::test {

inline std_msgs::Float64MultiArray groupCommand(std::vector<double> data, std::vector<std::string> labels = {}) {
  std_msgs::Float64MultiArray message;
  for (const std::string& label : labels) {
    std_msgs::MultiArrayDimension dim;
    dim.label = label;
    dim.size = 1;
    dim.stride = 1;
    message.layout.dim.push_back(dim);
  }
  message.data = std::move(data);
  return message;
}

}  // namespace corimp::test
