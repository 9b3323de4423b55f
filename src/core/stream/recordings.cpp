#include "corimp/stream/recordings.h"

#include <algorithm>
#include <numeric>

namespace corimp {

std::vector<int> recordingOfEachBag(const std::vector<RecordSpan>& spans, TimeNs join_within) {
  std::vector<size_t> by_begin(spans.size());
  std::iota(by_begin.begin(), by_begin.end(), size_t{0});
  std::stable_sort(by_begin.begin(), by_begin.end(),
                   [&](size_t a, size_t b) { return spans[a].begin < spans[b].begin; });
  std::vector<int> recording(spans.size(), 0);
  int current = -1;
  TimeNs current_end = 0;
  for (size_t b : by_begin) {
    const RecordSpan& span = spans[b];
    if (current < 0 || span.begin - current_end > join_within) {
      ++current;
      current_end = span.end;
    } else {
      current_end = std::max(current_end, span.end);
    }
    recording[b] = current;
  }
  return recording;
}

}  // namespace corimp
