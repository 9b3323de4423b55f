#include "corimp/stream/joint_index.h"

#include <algorithm>

namespace corimp {

const std::vector<int>& JointIndex::of(const std::vector<std::string>& names) {
  if (computed_ && names == names_) return index_;
  computed_ = true;
  names_ = names;
  index_.assign(wanted_.size(), -1);
  for (std::size_t j = 0; j < wanted_.size(); ++j) {
    if (names.empty() && byIndex_) {
      index_[j] = static_cast<int>(j);
      continue;
    }
    const auto found = std::find(names.begin(), names.end(), wanted_[j]);
    if (found != names.end()) index_[j] = static_cast<int>(found - names.begin());
  }
  return index_;
}

void JointIndex::pick(const std::vector<std::string>& names, const std::vector<double>& values,
                      std::vector<double>& picked, std::vector<std::uint8_t>& present) {
  const std::vector<int>& index = of(names);
  for (std::size_t j = 0; j < wanted_.size(); ++j) {
    const int k = index[j];
    present[j] = k >= 0 && static_cast<std::size_t>(k) < values.size();
    picked[j] = present[j] ? values[k] : 0.0;
  }
}

std::string namelessJointStateError(const std::string& node, const std::string& topic) {
  return node + ": a JointState on '" + topic +
         "' has no names, so it holds none of the joints; set joints_by_index: true to read its fields in the order "
         "of joints";
}

}  // namespace corimp
