#pragma once
/// @file Agreement between the static cost metric and physics replay: a 2 x 2
/// confusion matrix of static validity (C_total < 1.0, DESIGN.md §6) against
/// replay success (validator/replay.h), with the disagreeing episodes and the
/// failure reasons. Pure counting, shared by `stowsim replay` and the reports.
///
/// Tested in tests/validator/replay_agreement_test.cc (and replay_slow_test.cc, label slow).

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "validator/replay.h"

namespace stowsim::validator {

/// One replayed placement.
struct AgreementRow {
  uint64_t episode = 0;
  Strategy strategy = Strategy::kDirect;
  double static_cost = 0;  ///< C_total (cm) against the true scene geometry
  ReplayVerdict verdict = ReplayVerdict::kSuccess;
  std::string detail;  ///< the replay's failure detail
  bool static_valid() const { return static_cost < 1.0; }
  bool replay_success() const { return verdict == ReplayVerdict::kSuccess; }
};

/// The 2 x 2 confusion matrix of one set of rows.
struct Confusion {
  int episodes = 0;
  /// [static valid][replay success]: counts[1][1] valid and succeeded, …
  std::array<std::array<int, 2>, 2> counts{};
  double success_rate = 0;  ///< replay successes / episodes (0 without episodes)
  double agreement = 0;     ///< (both valid and success + both not) / episodes
};

struct AgreementReport {
  int episodes = 0;
  /// [static valid][replay success]: counts[1][1] valid and succeeded, …
  std::array<std::array<int, 2>, 2> counts{};
  std::array<Confusion, kNumStrategies> by_strategy{};  ///< the same per strategy
  std::array<int, kNumReplayVerdicts> verdicts{};       ///< by ReplayVerdict
  std::vector<AgreementRow> disagreements;              ///< static validity != replay success
  double success_rate = 0;                              ///< replay successes / episodes
  double agreement = 0;  ///< (both valid and success + both not) / episodes
};

AgreementReport ComputeAgreement(const std::vector<AgreementRow>& rows);

/// A human-readable table: success rate, failure reasons, the confusion matrix
/// (overall and per strategy) and the disagreeing episodes.
std::string FormatAgreement(const AgreementReport& report);
/// CSV of the confusion matrix: "strategy,static,replay,count" rows, strategy
/// "all" first, then each strategy.
std::string AgreementCsv(const AgreementReport& report);
/// The report as a JSON object (counts, rates, verdicts, by_strategy, disagreements).
std::string AgreementJson(const AgreementReport& report);

}  // namespace stowsim::validator
