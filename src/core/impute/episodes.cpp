#include "corimp/impute/episodes.h"

#include "corimp/data/error.h"

namespace corimp {

std::vector<std::pair<Eigen::Index, Eigen::Index>> Episodes::ranges(Eigen::Index rows) const {
  std::vector<std::pair<Eigen::Index, Eigen::Index>> out;
  if (rows == 0) return out;
  if (starts.empty()) return {{0, rows}};
  if (starts.front() != 0) throw Error("episodes: the first episode must start at row 0");
  for (std::size_t k = 0; k < starts.size(); ++k) {
    const Eigen::Index end = k + 1 < starts.size() ? starts[k + 1] : rows;
    if (end <= starts[k] || end > rows)
      throw Error("episodes: starts must ascend within the " + std::to_string(rows) + " rows");
    out.emplace_back(starts[k], end);
  }
  return out;
}

Episodes episodesOf(const Transitions& data) {
  Episodes episodes;
  for (Eigen::Index i = 0; i < data.rows(); ++i)
    if (i == 0 || data.terminals[i - 1] || data.timeouts[i - 1]) episodes.starts.push_back(i);
  return episodes;
}

}  // namespace corimp
