#pragma once
// One std_msgs/Float64MultiArray group command (ros_control's JointGroupEffortController: every joint's effort in
// one message per step) read into one value per joint, the rule the live node, the dropper and the converter share.

#include <cstdint>
#include <string>
#include <vector>

#include "corimp/stream/joint_index.h"

namespace corimp {

/// \brief Reads a group command's entries into `joints` order; NaN where the message gives a joint no value.
///
/// The entries are data[data_offset:]. They hold the joints in one of two layouts:
/// - **in `joints` order** (what JointGroupEffortController takes, which ignores the layout): layout.dim empty, or
///   describing the one-dimensional array itself (e.g. `[{label: x, size: 3, stride: 3}]`). A shorter array leaves
///   the joints past its end without a value; a longer one is an error.
/// - **labelled**: one dimension per entry, each of size 1 and labelled with the entry's joint name (the form
///   channel_dropper_node writes when it omits entries). A joint no label names has no value; a label that is not
///   in `joints`, or names a joint twice, is an error. A layout is labelled if it has that shape (more than one
///   entry) or any of its labels is a joint name.
/// In both, a NaN or inf entry is the joint's value as given: the caller treats it as missing.
class GroupCommand {
 public:
  explicit GroupCommand(std::vector<std::string> joints);

  /// \name Real-Time Safe Functions (while the labels stay those of the last message, as JointIndex)
  ///@{
  /// Reads one message: `Dimensions` is a sequence of std_msgs MultiArrayDimension (ROS 1 or bag2's ROS 2 one,
  /// with `label` and `size`). Throws Error saying what is wrong (`values()` is then unspecified).
  template <class Dimensions>
  void read(const Dimensions& dim, std::uint32_t data_offset, const std::vector<double>& data) {
    dimSizes_.resize(dim.size());
    labels_.resize(dim.size());
    for (std::size_t d = 0; d < dim.size(); ++d) {
      labels_[d].assign(dim[d].label);  // reuses the string's storage
      dimSizes_[d] = dim[d].size;
    }
    fill(data_offset, data);
  }
  ///@}

  /// per joint, the value of the last message read (NaN: none)
  const std::vector<double>& values() const { return values_; }
  /// per joint, 1 if the last message carried an entry for it (NaN or not)
  const std::vector<std::uint8_t>& present() const { return present_; }
  /// whether the last message was labelled
  bool labelled() const { return labelled_; }
  const std::vector<std::string>& joints() const { return index_.wanted(); }

 private:
  void fill(std::uint32_t data_offset, const std::vector<double>& data);

  JointIndex index_;                 ///< the joints' positions among the labels
  std::vector<std::string> labels_;  ///< the last message's dimension labels
  std::vector<std::uint32_t> dimSizes_;
  std::vector<double> values_;
  std::vector<std::uint8_t> present_;
  bool labelled_ = false;
};

}  // namespace corimp
