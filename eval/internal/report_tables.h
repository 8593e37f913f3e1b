#pragma once
/// @file The report's tables of an Evaluation: main (cost and coverage),
/// multi-modality, reconstructed − true gap and Cov_K, per strategy and
/// overall, and the Distillation table of the rows that give blade occupancy.

#include <string>
#include <utility>
#include <vector>

#include "eval/evaluation.h"
#include "eval/internal/report_format.h"
#include "validator/metrics.h"

namespace stowsim::eval::internal {

/// The headline coverage Cov_K of the tables and charts (DESIGN.md §6).
constexpr int kHeadlineK = 5;
/// The per-strategy columns (validator::Strategy order), then overall.
extern const char* const kColumnNames[validator::kNumStrategies + 1];

/// Column `c` of a table: strategy c, or overall for c = kNumStrategies.
const validator::MetricsSummary& Column(const validator::MetricsTable& t, int c);

/// The strategy column groups of `split`, "Direct (n)", ..., each `span` wide,
/// after an empty group over the method column.
std::vector<std::pair<std::string, int>> StrategyGroups(const Evaluation& e, int split, int span);

/// Some method has a replay verdict on some scene of `split`.
bool AnyReplay(const Evaluation& e, int split);

/// Cov_k of `s`, or "—" where the method gives fewer than k placements.
std::string CovCell(const EvaluatedMethod& m, const validator::MetricsSummary& s, int k);

/// `cell` followed by the interval " [low, high]" with `digits` decimals;
/// `cell` alone when `interval` is null or NaN, or `cell` is "—".
std::string WithInterval(const std::string& cell, const Interval* interval, int digits = 2);

/// Column `c` of the row's intervals (as Column); nullptr for none.
const SummaryIntervals* ColumnIntervals(const TableIntervals* t, int c);

/// One line per row: Method | Input → output | K | Candidates | Inference
/// (ms / scene), "—" where the inputs or the time are unknown.
Table MethodsTable(const Evaluation& e);
/// The tables of a split; their C_avg, Viol, Cov_K, σ_tip, N_m, Cov and replay
/// cells carry the evaluation's bootstrap intervals when it has them (and
/// `intervals` is true: FormatMainTableText leaves them out).
Table MainTable(const Evaluation& e, int split, CostAgainst against, bool intervals = true);
Table MultimodalTable(const Evaluation& e, int split, CostAgainst against);
Table GapTable(const Evaluation& e, int split);
Table CovKTable(const Evaluation& e, int split, CostAgainst against);

/// Whether some row gives blade occupancy (the report shows the Distillation
/// table only then).
bool AnyOccupancy(const Evaluation& e);
/// The splits the Distillation table is shown for: main and shifted, in split order.
std::vector<int> DistillationSplits(const Evaluation& e);
/// One line per row that gives blade occupancy: Method | Teacher | IoU vs GT |
/// IoU vs teacher | N_m | σ_tip | Cov_5 Direct / Corner / Wall | Inference
/// (ms / scene). IoUs from SummarizeOccupancy ("—" where no scene has one);
/// N_m, σ_tip (all strategies) and Cov_5 from TabulateSplit against
/// reconstructed meshes, the numbers of the multi-modality and main tables.
Table DistillationTable(const Evaluation& e, int split);
/// The table's footnotes for every split: a student whose teacher was not
/// evaluated (no file of that method was given) or gives no occupancy.
std::vector<std::string> DistillationNotes(const Evaluation& e);
/// The footnotes of one split: rows whose IoUs cover fewer scenes than the split.
std::vector<std::string> DistillationSplitNotes(const Evaluation& e, int split);

}  // namespace stowsim::eval::internal
