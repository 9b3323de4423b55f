#include "corimp/metrics/fault_campaign_report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <nlohmann/json.hpp>

#include "corimp/data/error.h"
#include "corimp/missing/step_tag.h"

namespace corimp {
namespace {

constexpr std::int64_t kNever = std::numeric_limits<std::int64_t>::max();

/// Which rows each step belongs to: the fault whose window holds it (or None), and the clock-jump row.
class StepRows {
 public:
  StepRows(const CampaignRecord& record, const CampaignReportSettings& settings, std::vector<FaultRow>& rows)
      : record_(record), steps_(record.schedule->config().steps), event_(steps_, -1), jump_(steps_, 0) {
    const auto& events = record.schedule->events();
    auto rowOf = [&rows](FaultKind kind) {
      for (std::size_t r = 0; r < rows.size(); ++r)
        if (rows[r].kind == kind) return static_cast<int>(r);
      rows.push_back(FaultRow{});
      rows.back().kind = kind;
      return static_cast<int>(rows.size() - 1);
    };
    noneRow_ = rowOf(FaultKind::None);
    for (FaultKind kind : record.schedule->config().kinds) rowOf(kind);
    std::vector<std::uint8_t> sent(steps_, 0);
    for (const CampaignSentStep& s : record.sent)
      if (s.step >= 0 && s.step < steps_) sent[s.step] = 1;
    for (std::size_t i = 0; i < events.size(); ++i) {
      const FaultEvent& e = events[i];
      // a fault is injected by the steps the driver sends during it (a restart by the kill itself)
      const bool injected =
          e.kind == FaultKind::PublisherRestart ||
          std::any_of(sent.begin() + std::clamp<std::int64_t>(e.begin, 0, steps_),
                      sent.begin() + std::clamp<std::int64_t>(e.end, 0, steps_), [](std::uint8_t s) { return s != 0; });
      ++(injected ? rows[rowOf(e.kind)].injected : rows[rowOf(e.kind)].unsent);
      injected_.push_back(injected);
      const std::int64_t next = i + 1 < events.size() ? events[i + 1].begin : steps_;
      windowEnd_.push_back(std::min(next, e.end + tail(e, settings)));
      for (std::int64_t s = e.begin; s < windowEnd_.back(); ++s) event_[s] = static_cast<int>(i);
      eventRow_.push_back(rowOf(e.kind));
    }
    // Jumps before the first step the node cannot have seen (it reads the clock when a message comes). A jump
    // whose window the campaign's end cuts short is not scored: the bag's loops fall anywhere in the campaign,
    // and one in its last moments leaves the node no time to be named or to show a recovery.
    for (std::int64_t ns : record.clockJumpsNs)
      if (stepAt(ns) >= 0 && stepAt(ns) + settings.clock_jump_window <= steps_) jumpsNs_.push_back(ns);
    if (!jumpsNs_.empty()) {
      jumpRow_ = rowOf(FaultKind::ClockJump);
      for (std::int64_t ns : jumpsNs_) {
        ++rows[jumpRow_].injected;
        const std::int64_t first = stepAt(ns);
        for (std::int64_t s = first; s < std::min(steps_, first + settings.clock_jump_window); ++s) jump_[s] = 1;
      }
    }
  }

  /// the restart's window holds its whole reconnection; the others' their tail
  static std::int64_t tail(const FaultEvent& e, const CampaignReportSettings& settings) {
    return e.kind == FaultKind::PublisherRestart ? kNever / 4 : settings.tail;
  }
  std::int64_t stepAt(std::int64_t ns) const {
    return static_cast<std::int64_t>(std::floor(static_cast<double>(ns - record_.startNs) * record_.rate * 1e-9));
  }
  std::int64_t nsAt(double step) const {
    return record_.startNs + static_cast<std::int64_t>(step / record_.rate * 1e9);
  }
  /// calls f(row index) for each row `step` counts in
  template <class F>
  void forEach(std::int64_t step, F&& f) const {
    const bool inside = step >= 0 && step < steps_;
    f(inside && event_[step] >= 0 ? eventRow_[event_[step]] : noneRow_);
    if (inside && jump_[step]) f(jumpRow_);
  }
  std::int64_t windowEnd(std::size_t event) const { return windowEnd_[event]; }
  int eventRow(std::size_t event) const { return eventRow_[event]; }
  /// whether the driver sent a step of `event` (else it is not scored)
  bool injected(std::size_t event) const { return injected_[event] != 0; }
  int jumpRow() const { return jumpRow_; }
  /// the clock jumps within the campaign
  const std::vector<std::int64_t>& jumpsNs() const { return jumpsNs_; }
  std::int64_t steps() const { return steps_; }

 private:
  const CampaignRecord& record_;
  std::int64_t steps_;
  std::vector<int> event_;          ///< per step: the event whose window holds it, or -1
  std::vector<std::uint8_t> jump_;  ///< per step: 1 inside a clock jump's window
  std::vector<std::int64_t> windowEnd_;
  std::vector<int> eventRow_;
  std::vector<std::uint8_t> injected_;  ///< per event: StepRows::injected
  std::vector<std::int64_t> jumpsNs_;
  int noneRow_ = 0;
  int jumpRow_ = -1;
};

double truthAt(const MatrixF& truth, std::int64_t step, std::size_t channel) {
  return static_cast<double>(truth(static_cast<Eigen::Index>(step % truth.rows()), static_cast<Eigen::Index>(channel)));
}

/// whether statuses[i] names the fault diagnosticsWord() gives `word` for
bool statusNames(const std::vector<CampaignStatus>& statuses, std::size_t i, const char* word) {
  if (std::strcmp(word, kRepeatedGroupCommands) != 0) return statuses[i].message.find(word) != std::string::npos;
  return i > 0 && statuses[i - 1].repeatedGroupCommands >= 0 &&
         statuses[i].repeatedGroupCommands > statuses[i - 1].repeatedGroupCommands;
}

std::string formatted(const char* format, double a, double b = 0.0) {
  char text[64];
  std::snprintf(text, sizeof text, format, a, b);
  return text;
}

}  // namespace

double FaultRow::percentileUs(double q) const {
  if (latencyUs.empty()) return std::nan("");
  std::vector<double> sorted = latencyUs;
  const std::size_t k = static_cast<std::size_t>(q * static_cast<double>(sorted.size() - 1) + 0.5);
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<long>(k), sorted.end());
  return sorted[k];
}

double FaultRow::rmseRepaired() const {
  return imputedEntries ? std::sqrt(sseRepaired / static_cast<double>(imputedEntries)) : std::nan("");
}
double FaultRow::rmseZero() const {
  return imputedEntries ? std::sqrt(sseZero / static_cast<double>(imputedEntries)) : std::nan("");
}
double FaultRow::rmseHold() const {
  return imputedEntries ? std::sqrt(sseHold / static_cast<double>(imputedEntries)) : std::nan("");
}

const char* diagnosticsWord(const FaultEvent* event, ActionSource input) {
  if (!event) return "clock jumped back";
  const bool groupCommand = input == ActionSource::Float64MultiArray;
  switch (event->kind) {
    case FaultKind::DropOne:
    case FaultKind::DropMany:
      // A Float64 not sent goes stale. Group commands keep coming: the dropped channel is a NaN entry, or an entry
      // left out (omitsFromGroupCommand), which the node calls absent.
      if (!groupCommand) return "stale";
      return omitsFromGroupCommand(event->kind) ? "absent" : "NaN/inf";
    case FaultKind::NanBurst:
    case FaultKind::InfBurst:
      return "NaN/inf";
    case FaultKind::PublisherRestart:
      return "without input";
    case FaultKind::StatePause:
      return "context stale";
    case FaultKind::Storm:
      // Copies of a group command are dropped as repeats before the node counts messages per channel, so its
      // message says nothing of them (a joint_states storm it names as on Float64 input).
      return groupCommand && event->stormChannel >= 0 ? kRepeatedGroupCommands : "storm";
    case FaultKind::OutOfOrderStamps:
      return "out of order";
    case FaultKind::DuplicateStamps:
      return "duplicate stamp";
    default:
      return "";
  }
}

std::vector<FaultRow> reportFaultCampaign(const CampaignRecord& record, const CampaignReportSettings& settings) {
  if (!record.schedule || !record.truth || record.truth->rows() == 0 || !(record.rate > 0.0))
    throw Error("fault campaign report: no schedule, truth or rate");
  std::vector<FaultRow> rows;
  const StepRows steps(record, settings, rows);
  const std::size_t n = record.schedule->config().channels;
  const MatrixF& truth = *record.truth;

  // Which steps the outputs carried, which step each output answered first, and which steps came out whole.
  std::vector<std::uint8_t> answered(steps.steps(), 0), complete(steps.steps(), 0), seenNewest(steps.steps(), 0);
  std::vector<std::int64_t> firstAnswerNs(steps.steps(), kNever);
  std::vector<double> lastObserved(n, 0.0);  // per channel, in order of receipt: the hold-last baseline
  const auto inside = [&](std::int64_t s) { return s >= 0 && s < steps.steps(); };
  for (std::size_t i = 0; i < record.outputs.size(); ++i) {
    const CampaignOutput& out = record.outputs[i];
    std::int64_t newest = -1, oldest = kNever;
    for (std::int64_t tag : out.tags) {
      if (tag < 0) continue;
      newest = std::max(newest, tag);
      oldest = std::min(oldest, tag);
      if (inside(tag)) answered[tag] = 1;
    }
    // an output without an observed channel answers the step due when it arrived; the watchdog's ticks after
    // the campaign's last step are no part of it
    const std::int64_t step = newest >= 0 ? newest : steps.stepAt(out.receivedNs);
    if (newest < 0 && !inside(step)) continue;
    const bool whole =
        newest >= 0 && oldest == newest && std::count(out.tags.begin(), out.tags.end(), newest) == static_cast<long>(n);
    const bool repeat = inside(newest) && seenNewest[newest];
    // channels the driver sent finite at the output's step, which the output still repaired
    std::uint64_t falseDrops = 0;
    if (newest >= 0) {
      const FaultEvent* event = record.schedule->at(newest);
      for (std::size_t j = 0; j < n && j < out.tags.size(); ++j)
        falseDrops += out.tags[j] < 0 && !(event && event->hits(j));
    }
    if (inside(newest)) {
      seenNewest[newest] = 1;
      firstAnswerNs[newest] = std::min(firstAnswerNs[newest], out.receivedNs);
      complete[newest] = complete[newest] || whole;
    }
    const std::uint32_t seqGap = i > 0 ? out.seq - record.outputs[i - 1].seq - 1u : 0u;
    const double gapMs = i > 0 ? static_cast<double>(out.receivedNs - record.outputs[i - 1].receivedNs) * 1e-6 : 0.0;
    steps.forEach(step, [&](int r) {
      FaultRow& row = rows[r];
      ++row.outputs;
      row.silentOutputs += newest < 0;
      row.repeats += repeat;
      row.mixed += newest >= 0 && oldest != newest;
      row.falseDrops += falseDrops;
      if (seqGap < (1u << 20)) row.lostInTransport += seqGap;  // a larger one is a restarted node, not a gap
      row.maxGapMs = std::max(row.maxGapMs, gapMs);
      for (std::size_t j = 0; j < n && j < out.effort.size(); ++j) {
        const double value = out.effort[j];
        if (!std::isfinite(value)) {
          ++row.nonFinite;
        } else if (out.tags[j] >= 0) {
          row.passThroughErrors += value != withStepTag(truthAt(truth, out.tags[j], j), out.tags[j]);
        } else {
          const double t = truthAt(truth, std::max<std::int64_t>(step, 0), j);
          ++row.imputedEntries;
          row.sseRepaired += (value - t) * (value - t);
          row.sseZero += t * t;
          row.sseHold += (lastObserved[j] - t) * (lastObserved[j] - t);
        }
      }
    });
    for (std::size_t j = 0; j < n && j < out.tags.size(); ++j)
      if (out.tags[j] >= 0 && std::isfinite(out.effort[j])) lastObserved[j] = out.effort[j];
  }

  // Every step the driver sent a finite value of must come out; its latency is to its first answer.
  std::vector<CampaignSentStep> sent = record.sent;
  std::sort(sent.begin(), sent.end(), [](const auto& a, const auto& b) { return a.step < b.step; });
  const auto quarterPeriodNs = static_cast<std::int64_t>(0.25e9 / record.rate);
  const auto twoPeriodsNs = static_cast<std::int64_t>(2e9 / record.rate);
  // whether the node published nothing for more than two periods around `ns`
  const auto stalledAt = [&](std::int64_t ns) {
    const auto after = std::upper_bound(record.outputs.begin(), record.outputs.end(), ns,
                                        [](std::int64_t t, const CampaignOutput& o) { return t < o.receivedNs; });
    if (after == record.outputs.begin() || after == record.outputs.end()) return true;
    return after->receivedNs - (after - 1)->receivedNs > twoPeriodsNs;
  };
  for (std::size_t i = 0; i < sent.size(); ++i) {
    const CampaignSentStep& s = sent[i];
    if (s.finite == 0 || !inside(s.step)) continue;
    const bool merged = record.input != ActionSource::Float64MultiArray && i + 1 < sent.size() &&
                        sent[i + 1].sentNs - s.sentNs < quarterPeriodNs;
    const bool stalled = !answered[s.step] && !merged && stalledAt(s.sentNs);
    steps.forEach(s.step, [&](int r) {
      FaultRow& row = rows[r];
      ++row.sentSteps;
      if (!answered[s.step]) ++(merged ? row.mergedSteps : stalled ? row.stalledSteps : row.lostSteps);
      if (firstAnswerNs[s.step] != kNever && firstAnswerNs[s.step] >= s.sentNs)
        row.latencyUs.push_back(static_cast<double>(firstAnswerNs[s.step] - s.sentNs) * 1e-3);
    });
  }

  // Recovered: recovered_run whole steps in a row, and an OK status, within the deadline after the fault
  // and before the next one begins (`limitNs`).
  const auto recover = [&](FaultRow& row, std::int64_t endStep, std::int64_t endNs, std::int64_t limitNs) {
    const std::int64_t deadlineNs =
        std::min(limitNs, endNs + static_cast<std::int64_t>(settings.recovery_deadline * 1e9));
    std::int64_t runStart = -1, run = 0, recoveredAt = -1;
    for (const CampaignSentStep& s : sent) {
      if (s.step < endStep || recoveredAt >= 0) continue;
      if (s.finite == n && inside(s.step) && complete[s.step]) {
        if (run++ == 0) runStart = s.step;
        if (run >= settings.recovered_run) recoveredAt = runStart;
      } else {
        run = 0;
      }
    }
    bool okStatus = false;
    for (const CampaignStatus& status : record.statuses)
      okStatus = okStatus || (status.receivedNs > endNs && status.receivedNs <= deadlineNs && status.level == 0);
    if (recoveredAt < 0 || !okStatus || steps.nsAt(static_cast<double>(recoveredAt)) > deadlineNs) return;
    ++row.recovered;
    row.worstRecoveryMs = std::max(row.worstRecoveryMs, static_cast<double>(recoveredAt - endStep) / record.rate * 1e3);
  };
  // A fault is named if a status received during its window (plus a diagnostics period or so) says so. The
  // example: the first status that names its kind, else the first warning.
  std::vector<std::uint8_t> exampleNames(rows.size(), 0);
  const auto name = [&](FaultRow& row, std::int64_t beginNs, std::int64_t endNs, const char* word) {
    std::uint8_t& exampleNamed = exampleNames[&row - rows.data()];
    bool named = false;
    for (std::size_t i = 0; i < record.statuses.size(); ++i) {
      const CampaignStatus& status = record.statuses[i];
      if (status.receivedNs < beginNs || status.receivedNs > endNs) continue;
      const bool names = statusNames(record.statuses, i, word);
      if (!exampleNamed && (names || (row.example.empty() && status.level != 0))) {
        row.example = status.message;
        if (names && std::strcmp(word, kRepeatedGroupCommands) == 0)
          row.example += " [" + std::string(word) + " +" +
                         std::to_string(status.repeatedGroupCommands - record.statuses[i - 1].repeatedGroupCommands) +
                         "]";
        exampleNamed = names;
      }
      named = named || names;
    }
    row.explained += named;
  };
  const std::int64_t lateNs = 300000000;
  const auto& events = record.schedule->events();
  for (std::size_t i = 0; i < events.size(); ++i) {
    if (!steps.injected(i)) continue;
    const FaultEvent& e = events[i];
    FaultRow& row = rows[steps.eventRow(i)];
    name(row, steps.nsAt(static_cast<double>(e.begin)), steps.nsAt(static_cast<double>(steps.windowEnd(i))) + lateNs,
         diagnosticsWord(&e, record.input));
    const std::int64_t nextNs = i + 1 < events.size() ? steps.nsAt(static_cast<double>(events[i + 1].begin)) : kNever;
    recover(row, e.end, steps.nsAt(static_cast<double>(e.end)), nextNs);
  }
  for (std::int64_t ns : steps.jumpsNs()) {
    FaultRow& row = rows[steps.jumpRow()];
    name(row, ns, ns + static_cast<std::int64_t>(settings.clock_jump_window / record.rate * 1e9) + lateNs,
         diagnosticsWord(nullptr));
    recover(row, steps.stepAt(ns), ns, kNever);
  }
  return rows;
}

std::string faultTableMarkdown(const std::vector<FaultRow>& rows) {
  std::string text =
      "| fault | injected | sent steps | output lost: all (node running + stalled + merged + transport) | NaN/inf "
      "published "
      "| p99 latency us (p50) "
      "| max gap ms | RMSE repaired / zero-fill / hold-last (entries) | recovered (worst ms) | diagnostics named it "
      "| what /diagnostics said |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const FaultRow& r : rows) {
    const bool fault = r.kind != FaultKind::None;
    text += "| " + std::string(toString(r.kind)) + " | " + (fault ? std::to_string(r.injected) : "-") + " | " +
            std::to_string(r.sentSteps) + " | " +
            std::to_string(r.lostSteps + r.stalledSteps + r.mergedSteps + r.lostInTransport) + " (" +
            std::to_string(r.lostSteps) + " + " + std::to_string(r.stalledSteps) + " + " +
            std::to_string(r.mergedSteps) + " + " + std::to_string(r.lostInTransport) + ") | " +
            std::to_string(r.nonFinite) + " | " + formatted("%.0f (%.0f)", r.percentileUs(0.99), r.percentileUs(0.5)) +
            " | " + formatted("%.1f", r.maxGapMs) + " | " +
            (r.imputedEntries
                 ? formatted("%.3f / %.3f", r.rmseRepaired(), r.rmseZero()) + formatted(" / %.3f", r.rmseHold())
                 : std::string("-")) +
            " (" + std::to_string(r.imputedEntries) + ") | " +
            (fault ? std::to_string(r.recovered) + "/" + std::to_string(r.injected) +
                         formatted(" (%.0f)", r.worstRecoveryMs)
                   : std::string("-")) +
            " | " + (fault ? std::to_string(r.explained) + "/" + std::to_string(r.injected) : std::string("-")) +
            " | " + (r.example.empty() ? std::string("-") : r.example) + " |\n";
  }
  text +=
      "\n| fault | outputs | without an observed channel (watchdog) | repeats | mixed steps | false drops "
      "| pass-through errors |\n|---|---|---|---|---|---|---|\n";
  for (const FaultRow& r : rows) {
    text += "| " + std::string(toString(r.kind)) + " | " + std::to_string(r.outputs) + " | " +
            std::to_string(r.silentOutputs) + " | " + std::to_string(r.repeats) + " | " + std::to_string(r.mixed) +
            " | " + std::to_string(r.falseDrops) + " | " + std::to_string(r.passThroughErrors) + " |\n";
  }
  return text;
}

std::string faultTableJson(const std::vector<FaultRow>& rows) {
  nlohmann::json json = nlohmann::json::array();
  const auto number = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
  for (const FaultRow& r : rows) {
    json.push_back({{"fault", toString(r.kind)},
                    {"injected", r.injected},
                    {"unsent", r.unsent},
                    {"sent_steps", r.sentSteps},
                    {"lost_steps", r.lostSteps},
                    {"lost_in_transport", r.lostInTransport},
                    {"merged_steps", r.mergedSteps},
                    {"stalled_steps", r.stalledSteps},
                    {"outputs", r.outputs},
                    {"silent_outputs", r.silentOutputs},
                    {"repeats", r.repeats},
                    {"mixed", r.mixed},
                    {"false_drops", r.falseDrops},
                    {"non_finite_published", r.nonFinite},
                    {"pass_through_errors", r.passThroughErrors},
                    {"latency_samples", r.latencyUs.size()},
                    {"latency_p50_us", number(r.percentileUs(0.5))},
                    {"latency_p99_us", number(r.percentileUs(0.99))},
                    {"latency_max_us", number(r.percentileUs(1.0))},
                    {"max_gap_ms", r.maxGapMs},
                    {"imputed_entries", r.imputedEntries},
                    {"rmse_repaired", number(r.rmseRepaired())},
                    {"rmse_zero_fill", number(r.rmseZero())},
                    {"rmse_hold_last", number(r.rmseHold())},
                    {"recovered", r.recovered},
                    {"worst_recovery_ms", r.worstRecoveryMs},
                    {"diagnostics_named", r.explained},
                    {"diagnostics_example", r.example}});
  }
  return json.dump(2);
}

}  // namespace corimp
