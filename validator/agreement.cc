#include "validator/agreement.h"

#include <cstdio>
#include <sstream>

#include <nlohmann/json.hpp>

namespace stowsim::validator {

namespace {

void Finish(Confusion* c) {
  if (c->episodes == 0) return;
  c->success_rate = static_cast<double>(c->counts[0][1] + c->counts[1][1]) / c->episodes;
  c->agreement = static_cast<double>(c->counts[1][1] + c->counts[0][0]) / c->episodes;
}

nlohmann::json ConfusionJson(const std::array<std::array<int, 2>, 2>& counts) {
  return {{"valid_success", counts[1][1]},
          {"valid_failure", counts[1][0]},
          {"invalid_success", counts[0][1]},
          {"invalid_failure", counts[0][0]}};
}

void AppendCsv(const std::string& strategy, const std::array<std::array<int, 2>, 2>& counts,
               std::ostringstream* out) {
  *out << strategy << ",valid,success," << counts[1][1] << "\n";
  *out << strategy << ",valid,failure," << counts[1][0] << "\n";
  *out << strategy << ",invalid,success," << counts[0][1] << "\n";
  *out << strategy << ",invalid,failure," << counts[0][0] << "\n";
}

}  // namespace

AgreementReport ComputeAgreement(const std::vector<AgreementRow>& rows) {
  AgreementReport r;
  r.episodes = static_cast<int>(rows.size());
  for (const AgreementRow& row : rows) {
    const int v = row.static_valid() ? 1 : 0, s = row.replay_success() ? 1 : 0;
    ++r.counts[v][s];
    Confusion& c = r.by_strategy[static_cast<int>(row.strategy)];
    ++c.episodes;
    ++c.counts[v][s];
    ++r.verdicts[static_cast<int>(row.verdict)];
    if (v != s) r.disagreements.push_back(row);
  }
  if (r.episodes > 0) {
    r.success_rate = static_cast<double>(r.counts[0][1] + r.counts[1][1]) / r.episodes;
    r.agreement = static_cast<double>(r.counts[1][1] + r.counts[0][0]) / r.episodes;
  }
  for (Confusion& c : r.by_strategy) Finish(&c);
  return r;
}

std::string FormatAgreement(const AgreementReport& r) {
  std::ostringstream out;
  char buf[512];
  std::snprintf(buf, sizeof buf, "replay success %d/%d (%.1f %%)\n",
                r.counts[0][1] + r.counts[1][1], r.episodes, 100 * r.success_rate);
  out << buf << "failure reasons:";
  bool any = false;
  for (int v = 1; v < kNumReplayVerdicts; ++v) {
    if (r.verdicts[v] == 0) continue;
    std::snprintf(buf, sizeof buf, " %s %d;", Name(static_cast<ReplayVerdict>(v)), r.verdicts[v]);
    out << buf;
    any = true;
  }
  out << (any ? "\n" : " none\n");
  std::snprintf(buf, sizeof buf,
                "static validity (C_total < 1) vs replay:\n"
                "                      replay success  replay failure\n"
                "  static valid        %14d  %14d\n"
                "  static invalid      %14d  %14d\n"
                "  agreement %.1f %%\n",
                r.counts[1][1], r.counts[1][0], r.counts[0][1], r.counts[0][0], 100 * r.agreement);
  out << buf;
  out << "per strategy (valid/invalid = static, ok/fail = replay):\n"
         "  strategy  episodes  success  valid+ok  valid+fail  invalid+ok  invalid+fail  "
         "agreement\n";
  for (int k = 0; k < kNumStrategies; ++k) {
    const Confusion& c = r.by_strategy[k];
    if (c.episodes == 0) continue;
    std::snprintf(buf, sizeof buf, "  %-8s  %8d  %6.1f%%  %8d  %10d  %10d  %12d  %8.1f%%\n",
                  Name(static_cast<Strategy>(k)), c.episodes, 100 * c.success_rate, c.counts[1][1],
                  c.counts[1][0], c.counts[0][1], c.counts[0][0], 100 * c.agreement);
    out << buf;
  }
  if (!r.disagreements.empty()) out << "disagreeing episodes:\n";
  for (const AgreementRow& row : r.disagreements) {
    std::snprintf(buf, sizeof buf, "  %8llu  %-6s  C_total %6.2f  %s%s%s\n",
                  static_cast<unsigned long long>(row.episode), Name(row.strategy), row.static_cost,
                  Name(row.verdict), row.detail.empty() ? "" : ": ", row.detail.c_str());
    out << buf;
  }
  return out.str();
}

std::string AgreementCsv(const AgreementReport& r) {
  std::ostringstream out;
  out << "strategy,static,replay,count\n";
  AppendCsv("all", r.counts, &out);
  for (int k = 0; k < kNumStrategies; ++k) {
    AppendCsv(Name(static_cast<Strategy>(k)), r.by_strategy[k].counts, &out);
  }
  return out.str();
}

std::string AgreementJson(const AgreementReport& r) {
  nlohmann::json j;
  j["episodes"] = r.episodes;
  j["confusion"] = ConfusionJson(r.counts);
  j["success_rate"] = r.success_rate;
  j["agreement"] = r.agreement;
  nlohmann::json verdicts = nlohmann::json::object();
  for (int v = 0; v < kNumReplayVerdicts; ++v)
    verdicts[Name(static_cast<ReplayVerdict>(v))] = r.verdicts[v];
  j["verdicts"] = verdicts;
  nlohmann::json by_strategy = nlohmann::json::object();
  for (int k = 0; k < kNumStrategies; ++k) {
    const Confusion& c = r.by_strategy[k];
    by_strategy[Name(static_cast<Strategy>(k))] = {{"episodes", c.episodes},
                                                   {"confusion", ConfusionJson(c.counts)},
                                                   {"success_rate", c.success_rate},
                                                   {"agreement", c.agreement}};
  }
  j["by_strategy"] = by_strategy;
  nlohmann::json dis = nlohmann::json::array();
  for (const AgreementRow& row : r.disagreements) {
    dis.push_back({{"episode", row.episode},
                   {"strategy", Name(row.strategy)},
                   {"static_cost", row.static_cost},
                   {"verdict", Name(row.verdict)},
                   {"detail", row.detail}});
  }
  j["disagreements"] = dis;
  return j.dump(2) + "\n";
}

}  // namespace stowsim::validator
