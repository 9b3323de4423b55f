#include "corimp/stream/group_command.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "corimp/data/error.h"
#include "corimp/data/text.h"

namespace corimp {

GroupCommand::GroupCommand(std::vector<std::string> joints)
    : index_(std::move(joints)),
      values_(index_.wanted().size(), std::numeric_limits<double>::quiet_NaN()),
      present_(index_.wanted().size(), 0) {
  labels_.reserve(values_.size());
  dimSizes_.reserve(values_.size());
}

void GroupCommand::fill(std::uint32_t data_offset, const std::vector<double>& data) {
  const std::size_t n = values_.size();
  if (data_offset > data.size())
    throw Error("layout.data_offset is " + std::to_string(data_offset) + " but the array has " +
                std::to_string(data.size()) + " values");
  const std::size_t entries = data.size() - data_offset;
  const std::vector<int>& at = index_.of(labels_);
  const bool perEntryShape = labels_.size() == entries &&
                             std::all_of(dimSizes_.begin(), dimSizes_.end(), [](std::uint32_t s) { return s == 1; });
  // one dimension of size 1 over a one-value array is also the array's own description: labelled if it names a joint
  labelled_ = (perEntryShape && entries > 1) || std::any_of(at.begin(), at.end(), [](int k) { return k >= 0; });
  std::fill(values_.begin(), values_.end(), std::numeric_limits<double>::quiet_NaN());
  std::fill(present_.begin(), present_.end(), 0);
  if (!labelled_) {
    if (entries > n)
      throw Error("the array has " + std::to_string(entries) + " values, 'joints' lists " + std::to_string(n) + " (" +
                  joined(joints()) + "); send one value per joint in that order, or label each entry with its joint");
    for (std::size_t j = 0; j < entries; ++j) {
      values_[j] = data[data_offset + j];
      present_[j] = 1;
    }
    return;
  }
  if (!perEntryShape)
    throw Error("layout.dim names joints but is not one dimension of size 1 per value (" +
                std::to_string(labels_.size()) + " dimensions for " + std::to_string(entries) +
                " values); label each value's dimension with its joint");
  std::size_t named = 0;
  for (std::size_t j = 0; j < n; ++j) {
    if (at[j] < 0) continue;
    values_[j] = data[data_offset + at[j]];
    present_[j] = 1;
    ++named;
  }
  if (named == entries) return;
  // a label no joint took: unknown, or a joint's second label (JointIndex keeps the first)
  for (std::size_t d = 0; d < labels_.size(); ++d) {
    const auto joint = std::find(joints().begin(), joints().end(), labels_[d]);
    if (joint == joints().end())
      throw Error("layout.dim[" + std::to_string(d) + "] names joint '" + labels_[d] + "', which is not in 'joints' (" +
                  joined(joints()) + ")");
    if (at[joint - joints().begin()] != static_cast<int>(d))
      throw Error("layout.dim names joint '" + labels_[d] + "' twice");
  }
}

}  // namespace corimp
