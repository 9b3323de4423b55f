#pragma once
// Where each joint of interest sits in a JointState's name list, the lookup the live node and the rosbag
// converter both do per message.

#include <cstdint>
#include <string>
#include <vector>

namespace corimp {

/// \brief Per wanted joint, its position in a message's names; recomputed only when the names change
/// (JointState publishers rarely change them), so a lookup with the same names allocates nothing.
///
/// `byIndex`: a message without names (some arm drivers publish only the fields) holds the wanted joints in
/// their order, joint j at field j, as the converter's `joints_by_index` reads it. Without it such a message
/// has none of them.
class JointIndex {
 public:
  JointIndex() = default;
  explicit JointIndex(std::vector<std::string> wanted, bool byIndex = false)
      : wanted_(std::move(wanted)), byIndex_(byIndex) {}

  /// \name Real-Time Safe Functions (while `names` stay those of the last call)
  ///@{
  /// per wanted joint, its index in `names`, or -1 if absent
  const std::vector<int>& of(const std::vector<std::string>& names);
  /// per wanted joint, its entry of `values` (a field of a message whose names are `names`) in `picked`, and in
  /// `present` whether the message had one (where it had not, `picked` holds 0); both hold wanted().size()
  void pick(const std::vector<std::string>& names, const std::vector<double>& values, std::vector<double>& picked,
            std::vector<std::uint8_t>& present);
  ///@}

  const std::vector<std::string>& wanted() const { return wanted_; }
  /// the names of the last call (for messages)
  const std::vector<std::string>& names() const { return names_; }

 private:
  std::vector<std::string> wanted_;
  bool byIndex_ = false;
  std::vector<std::string> names_;  ///< the names `index_` was computed for
  std::vector<int> index_;
  bool computed_ = false;
};

/// The error line of a node that meets a nameless JointState on `topic` without joints_by_index.
std::string namelessJointStateError(const std::string& node, const std::string& topic);

}  // namespace corimp
