#pragma once
// Where the episodes of a dataset begin. Rows of a D4RL file are consecutive steps at a fixed rate
// until a terminal or timeout: imputers that use time (hold_last, interpolate, corimp_seq) read a
// channel's neighbours in time from the rows around it, never across an episode's end.

#include <vector>

#include "corimp/data/matrix.h"
#include "corimp/data/transitions.h"

namespace corimp {

/// \brief The first row of every episode, ascending; empty = all rows are one episode.
struct Episodes {
  std::vector<Eigen::Index> starts;

  /// The [begin, end) rows of every episode of a `rows`-row dataset; throws Error if `starts` is not
  /// ascending from 0 within the rows.
  std::vector<std::pair<Eigen::Index, Eigen::Index>> ranges(Eigen::Index rows) const;
};

/// The episodes of `data`: a new one after every terminal or timeout.
Episodes episodesOf(const Transitions& data);

}  // namespace corimp
