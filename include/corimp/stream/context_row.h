#pragma once
// The robot's state as the live repair's context row, built from JointState messages the way bag_to_hdf5 builds
// its observations (data/state_layout), so a model sees live the rows it was fitted on.

#include <string>
#include <vector>

#include "corimp/data/state_layout.h"
#include "corimp/stream/joint_index.h"

namespace corimp {

/// \brief The last finite position and velocity of each of a layout's joints, encoded as its state row.
///
/// A joint or field a message lacks (or holds NaN for) keeps its last value, 0 before any, as the converter keeps
/// it: a joint a dropper left out of its message has not gone to 0.
class ContextRow {
 public:
  ContextRow() = default;
  /// `byIndex`: a JointState without names holds the layout's joints in order (JointIndex)
  explicit ContextRow(StateLayout layout, bool byIndex = false);

  /// \name Real-Time Safe Functions (while `names` stay those of the last call)
  ///@{
  /// takes a JointState's fields: `names`, and `position` and `velocity` in its order (either may be short)
  void take(const std::vector<std::string>& names, const std::vector<double>& position,
            const std::vector<double>& velocity);
  /// the row of width() columns
  void write(float* row) const;
  ///@}

  std::size_t width() const { return static_cast<std::size_t>(layout_.width()); }
  const StateLayout& layout() const { return layout_; }

 private:
  StateLayout layout_;
  JointIndex index_;
  std::vector<double> position_, velocity_;  ///< per layout joint
};

}  // namespace corimp
