#include "corimp/stream/context_row.h"

#include <cmath>

namespace corimp {

ContextRow::ContextRow(StateLayout layout, bool byIndex)
    : layout_(std::move(layout)),
      index_(layout_.joints, byIndex),
      position_(layout_.joints.size(), 0.0),
      velocity_(layout_.joints.size(), 0.0) {}

void ContextRow::take(const std::vector<std::string>& names, const std::vector<double>& position,
                      const std::vector<double>& velocity) {
  const std::vector<int>& index = index_.of(names);
  const auto field = [](const std::vector<double>& values, int k, double& last) {
    if (k >= 0 && static_cast<std::size_t>(k) < values.size() && std::isfinite(values[k])) last = values[k];
  };
  for (std::size_t i = 0; i < position_.size(); ++i) {
    field(position, index[i], position_[i]);
    field(velocity, index[i], velocity_[i]);
  }
}

void ContextRow::write(float* row) const { layout_.encode(position_.data(), velocity_.data(), row); }

}  // namespace corimp
