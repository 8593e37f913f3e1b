// Reading and checking config/paper_production.yaml (eval/paper_production.h).
#include "eval/paper_production.h"

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include "core/config_reader.h"
#include "core/errors.h"

namespace stowsim::eval {
namespace {

using validator::kNumStrategies;
using validator::Strategy;

std::string Text(double v) {
  std::ostringstream out;
  out << v;
  return out.str();
}

std::string KeyOf(int group) {
  return group == kAllStrategies ? "all" : LowerName(static_cast<Strategy>(group));
}

/// The cycle-weighted mean of per-strategy figures over the strategies with
/// cycles; NaN when one of them is unknown or there is no cycle.
double WeightedMean(const PaperRow& row, const std::array<double, kNumStrategyGroups>& v) {
  double sum = 0;
  int n = 0;
  for (int s = 0; s < kNumStrategies; ++s) {
    if (row.cycles[s] == 0) continue;
    sum += row.cycles[s] * v[s];
    n += row.cycles[s];
  }
  return n > 0 ? sum / n : PaperRow::kUnknown;
}

std::string RowNames(const std::vector<PaperRow>& rows) {
  std::string names;
  for (const PaperRow& r : rows) names += (names.empty() ? "" : ", ") + r.name;
  return names;
}

/// The figures of a published row (source, cycles, c_avg_cm, viol_pct).
void ReadPublished(const ConfigNode& node, PaperRow* row) {
  row->source = node.String("source");
  if (row->source.rfind("tab:", 0) != 0 || row->source.find(", row ") == std::string::npos) {
    node.Fail("source", "\"" + row->source + "\"",
              "must name the paper's table and row, as \"tab:main_results, row Production\"");
  }
  const ConfigNode cycles = node.Child("cycles");
  cycles.RequireKnownKeys({"direct", "corner", "wall"});
  for (int s = 0; s < kNumStrategies; ++s) {
    const std::string key = KeyOf(s);
    row->cycles[s] = cycles.Int(key);
    cycles.RequireMin(key, row->cycles[s], 0);
  }
  if (row->total_cycles() == 0) {
    node.Fail("cycles", "0 in every strategy", "must count at least one cycle");
  }
  const ConfigNode c = node.Child("c_avg_cm");
  c.RequireKnownKeys({"direct", "corner", "wall", "all"});
  for (int g = 0; g < kNumStrategyGroups; ++g) {
    const std::string key = KeyOf(g);
    if (g == kAllStrategies && !c.Has(key)) continue;
    row->c_avg_cm[g] = c.Double(key);
    c.RequireMin(key, row->c_avg_cm[g], 0);
  }
  if (std::isnan(row->c_avg_cm[kAllStrategies])) {
    row->c_avg_cm[kAllStrategies] = WeightedMean(*row, row->c_avg_cm);
  }
  const ConfigNode viol = node.Child("viol_pct", false);
  if (viol.IsDefined()) {
    viol.RequireKnownKeys({"direct", "corner", "wall", "all"});
    for (int g = 0; g < kNumStrategyGroups; ++g) {
      const std::string key = KeyOf(g);
      if (!viol.Has(key)) continue;
      row->viol_pct[g] = viol.Double(key);
      viol.RequireInRange(key, row->viol_pct[g], 0, 100);
    }
  }
  if (std::isnan(row->viol_pct[kAllStrategies])) {
    row->viol_pct[kAllStrategies] = WeightedMean(*row, row->viol_pct);
  }
}

/// Where a derived row's rows are named in the file.
struct Derivation {
  int row = 0;  ///< the derived row
  std::string from, minus;
};

int FindRow(const std::vector<PaperRow>& rows, const std::string& name) {
  for (size_t i = 0; i < rows.size(); ++i) {
    if (rows[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

/// The index of the published row `key` of `derive` names; refuses an
/// unknown or a derived row.
int DerivationSource(const ConfigNode& derive, const std::string& key,
                     const std::vector<PaperRow>& rows) {
  const std::string name = derive.String(key);
  const int i = FindRow(rows, name);
  if (i < 0) derive.Fail(key, name, "must name a row of rows (known: " + RowNames(rows) + ")");
  if (rows[i].derived) {
    derive.Fail(key, name,
                "must name a published row (one with source and cycles), not a derived one");
  }
  return i;
}

/// Computes the derived row `d.row` = from minus `minus` (the formulas of
/// eval/paper_production.h), refusing counts and figures that disagree.
void Derive(const std::vector<ConfigNode>& nodes, const Derivation& d,
            std::vector<PaperRow>* rows) {
  const ConfigNode derive = nodes[d.row].Child("derive");
  const int f = DerivationSource(derive, "from", *rows);
  const int m = DerivationSource(derive, "minus", *rows);
  if (f == m) derive.Fail("minus", d.minus, "must differ from derive.from");
  const PaperRow& from = (*rows)[f];
  const PaperRow& minus = (*rows)[m];
  PaperRow& out = (*rows)[d.row];
  out.source = from.name + " minus " + minus.name;
  for (int s = 0; s < kNumStrategies; ++s) {
    if (minus.cycles[s] > from.cycles[s]) {
      nodes[m].Child("cycles").Fail(KeyOf(s), std::to_string(minus.cycles[s]),
                                    "must be <= " + std::to_string(from.cycles[s]) + ", " +
                                        from.name + "'s (rows[" + std::to_string(d.row) +
                                        "] takes " + minus.name + " as a subset of " + from.name +
                                        ")");
    }
    out.cycles[s] = from.cycles[s] - minus.cycles[s];
  }
  const std::string what = "from " + from.name + " minus " + minus.name;
  if (out.total_cycles() == 0) nodes[d.row].Fail("derive", what, "leaves no cycle");
  for (int s = 0; s < kNumStrategies; ++s) {
    const double n_f = from.cycles[s], n_m = minus.cycles[s], n_d = out.cycles[s];
    if (n_d == 0) continue;  // no cycle of the strategy: its figures stay unknown
    out.c_avg_cm[s] = (n_f * from.c_avg_cm[s] - n_m * minus.c_avg_cm[s]) / n_d;
    if (out.c_avg_cm[s] < 0) {
      nodes[d.row].Fail("derive", what,
                        "gives c_avg_cm." + KeyOf(s) + " = " + Text(out.c_avg_cm[s]) +
                            ", must be >= 0: the two rows' figures disagree");
    }
    if (from.viol_pct[s] == 0) {
      out.viol_pct[s] = 0;  // a subset of cycles without violation has none
    } else if (!std::isnan(from.viol_pct[s]) && !std::isnan(minus.viol_pct[s])) {
      out.viol_pct[s] = (n_f * from.viol_pct[s] - n_m * minus.viol_pct[s]) / n_d;
      if (!(out.viol_pct[s] >= 0 && out.viol_pct[s] <= 100)) {
        nodes[d.row].Fail("derive", what,
                          "gives viol_pct." + KeyOf(s) + " = " + Text(out.viol_pct[s]) +
                              ", must be in [0, 100]: the two rows' figures disagree");
      }
    }
  }
  out.c_avg_cm[kAllStrategies] = WeightedMean(out, out.c_avg_cm);
  out.viol_pct[kAllStrategies] = WeightedMean(out, out.viol_pct);
}

void ReadFamilies(const ConfigNode& root, PaperProduction* p) {
  const ConfigNode families = root.Child("families");
  if (!families.IsSequence() || families.size() == 0) {
    root.Fail("families", "(not a list)",
              "must be a non-empty list of {family, row, viol_max_pct[, gcu_above]}");
  }
  for (size_t i = 0; i < families.size(); ++i) {
    const ConfigNode node = families[i];
    node.RequireKnownKeys({"family", "row", "viol_max_pct", "gcu_above"});
    PaperFamily f;
    f.family = node.String("family");
    if (f.family.empty()) node.Fail("family", "\"\"", "must name a scene family");
    if (p->FamilyOf(f.family) != nullptr) {
      node.Fail("family", f.family, "is given twice (each family is held against one row)");
    }
    const std::string row = node.String("row");
    f.row = FindRow(p->rows, row);
    if (f.row < 0)
      node.Fail("row", row, "must name a row of rows (known: " + RowNames(p->rows) + ")");
    f.viol_max_pct = node.Double("viol_max_pct");
    node.RequireInRange("viol_max_pct", f.viol_max_pct, 0, 100);
    if (node.Has("gcu_above")) {
      f.gcu_above = node.Double("gcu_above");
      node.RequireInRange("gcu_above", f.gcu_above, 0, 1);
    }
    p->families.push_back(f);
  }
}

void ReadRules(const ConfigNode& root, PaperRules* r) {
  const ConfigNode rules = root.Child("rules");
  rules.RequireKnownKeys({"c_avg_relative", "c_avg_absolute_cm", "mix_points", "oracle_cov5_min",
                          "replay_success_min"});
  r->c_avg_relative = rules.Double("c_avg_relative");
  rules.RequireInRange("c_avg_relative", r->c_avg_relative, 0, 10);
  r->c_avg_absolute_cm = rules.Double("c_avg_absolute_cm");
  rules.RequireMin("c_avg_absolute_cm", r->c_avg_absolute_cm, 0);
  r->mix_points = rules.Double("mix_points");
  rules.RequireInRange("mix_points", r->mix_points, 0, 100);
  r->oracle_cov5_min = rules.Double("oracle_cov5_min");
  rules.RequireInRange("oracle_cov5_min", r->oracle_cov5_min, 0, 1);
  r->replay_success_min = rules.Double("replay_success_min");
  rules.RequireInRange("replay_success_min", r->replay_success_min, 0, 1);
}

}  // namespace

const char* StrategyGroupName(int group) {
  return group == kAllStrategies ? "All" : Name(static_cast<Strategy>(group));
}

int PaperRow::total_cycles() const {
  int n = 0;
  for (int c : cycles) n += c;
  return n;
}

double PaperRow::mix(int group) const {
  if (group == kAllStrategies) return 1;
  return static_cast<double>(cycles.at(group)) / total_cycles();
}

const PaperFamily* PaperProduction::FamilyOf(const std::string& family) const {
  for (const PaperFamily& f : families) {
    if (f.family == family) return &f;
  }
  return nullptr;
}

PaperProduction ParsePaperProduction(const std::string& text, const std::string& file) {
  const ConfigNode root = ConfigNode::LoadString(text, file);
  if (!root.IsDefined()) {
    ThrowInputError(file, "file", "(empty)", "must hold rows, families and rules");
  }
  root.RequireKnownKeys({"rows", "families", "rules"});
  PaperProduction p;
  p.file = file;
  const ConfigNode rows = root.Child("rows");
  if (!rows.IsSequence() || rows.size() == 0) {
    root.Fail("rows", "(not a list)", "must be a non-empty list of rows");
  }
  std::vector<ConfigNode> nodes;
  std::vector<Derivation> derivations;
  for (size_t i = 0; i < rows.size(); ++i) {
    const ConfigNode node = rows[i];
    node.RequireKnownKeys(
        {"name", "description", "source", "cycles", "c_avg_cm", "viol_pct", "derive"});
    PaperRow row;
    row.name = node.String("name");
    if (row.name.empty()) node.Fail("name", "\"\"", "must not be empty");
    if (FindRow(p.rows, row.name) >= 0) node.Fail("name", row.name, "is given twice");
    row.description = node.String("description", "");
    if (node.Has("derive")) {
      for (const char* key : {"source", "cycles", "c_avg_cm", "viol_pct"}) {
        if (node.Has(key)) {
          node.Fail(key, "(given)",
                    "must not be given with derive: a derived row's figures are computed from "
                    "its rows' counts");
        }
      }
      row.derived = true;
      const ConfigNode derive = node.Child("derive");
      derive.RequireKnownKeys({"from", "minus"});
      derivations.push_back({static_cast<int>(i), derive.String("from"), derive.String("minus")});
    } else {
      ReadPublished(node, &row);
    }
    p.rows.push_back(row);
    nodes.push_back(node);
  }
  for (const Derivation& d : derivations) Derive(nodes, d, &p.rows);
  ReadFamilies(root, &p);
  ReadRules(root, &p.rules);
  return p;
}

PaperProduction LoadPaperProduction(const std::string& path) {
  std::ifstream in(path);
  if (!in) ThrowInputError(path, "file", "(unreadable)", "must be a readable paper figures file");
  std::stringstream text;
  text << in.rdbuf();
  return ParsePaperProduction(text.str(), path);
}

}  // namespace stowsim::eval
