#pragma once
// Which bags were recorded together: the converter merges the bags of one recording by record time (one
// bag of states and one of commands, or rosbag record --split parts) and starts a new grid, and episode,
// for each recording, so that the time between two recordings is neither resampled nor counted as lost.

#include <vector>

#include "corimp/stream/time_ns.h"

namespace corimp {

/// \brief The record times a bag spans.
struct RecordSpan {
  TimeNs begin = 0;
  TimeNs end = 0;
};

/// Per bag, the index of its recording, numbered in time order: bags whose spans overlap or follow each
/// other within `join_within` are one recording.
std::vector<int> recordingOfEachBag(const std::vector<RecordSpan>& spans, TimeNs join_within);

}  // namespace corimp
