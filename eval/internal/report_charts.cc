#include "eval/internal/report_charts.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "eval/internal/report_format.h"
#include "eval/internal/report_tables.h"

namespace stowsim::eval::internal {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
/// Line colours for methods (colour-blind friendly Okabe-Ito order).
const char* const kPalette[] = {"#000000", "#E69F00", "#56B4E9", "#009E73",
                                "#D55E00", "#0072B2", "#CC79A7", "#F0E442"};

}  // namespace

using validator::kMaxCoverageK;
using validator::MetricsSummary;
using validator::MetricsTable;
using validator::SceneMetrics;

std::string LineChart(const std::string& title, const std::vector<std::string>& x_labels,
                      const std::string& x_name, const std::string& y_name,
                      const std::vector<Series>& series, double y_min, double y_max) {
  const double W = 560, H = 320, left = 56, right = 150, top = 30, bottom = 48;
  const double pw = W - left - right, ph = H - top - bottom;
  const size_t n = x_labels.size();
  const auto X = [&](size_t i) { return left + (n > 1 ? pw * i / (n - 1) : pw / 2); };
  const auto Y = [&](double v) { return top + ph * (1 - (v - y_min) / (y_max - y_min)); };
  std::ostringstream o;
  o << "<svg width=\"" << W << "\" height=\"" << H << "\" viewBox=\"0 0 " << W << " " << H
    << "\" role=\"img\"><title>" << Escape(title) << "</title>\n";
  o << "<text x=\"" << left << "\" y=\"18\" font-size=\"13\" font-weight=\"bold\">" << Escape(title)
    << "</text>\n";
  o << "<rect x=\"" << left << "\" y=\"" << top << "\" width=\"" << pw << "\" height=\"" << ph
    << "\" fill=\"none\" stroke=\"#999\"/>\n";
  for (int t = 0; t <= 4; ++t) {
    const double v = y_min + (y_max - y_min) * t / 4;
    o << "<line x1=\"" << left << "\" x2=\"" << left + pw << "\" y1=\"" << Y(v) << "\" y2=\""
      << Y(v) << "\" stroke=\"#eee\"/><text x=\"" << left - 6 << "\" y=\"" << Y(v) + 4
      << "\" font-size=\"11\" text-anchor=\"end\">" << Fixed(v, 2) << "</text>\n";
  }
  for (size_t i = 0; i < n; ++i) {
    o << "<text x=\"" << X(i) << "\" y=\"" << top + ph + 16
      << "\" font-size=\"11\" text-anchor=\"middle\">" << Escape(x_labels[i]) << "</text>\n";
  }
  o << "<text x=\"" << left + pw / 2 << "\" y=\"" << H - 8
    << "\" font-size=\"12\" text-anchor=\"middle\">" << Escape(x_name) << "</text>\n";
  o << "<text x=\"14\" y=\"" << top + ph / 2
    << "\" font-size=\"12\" text-anchor=\"middle\" transform=\"rotate(-90 14 " << top + ph / 2
    << ")\">" << Escape(y_name) << "</text>\n";
  for (size_t s = 0; s < series.size(); ++s) {
    const char* color = kPalette[s % (sizeof kPalette / sizeof kPalette[0])];
    std::ostringstream path;
    bool pen = false;
    for (size_t i = 0; i < n && i < series[s].y.size(); ++i) {
      const double v = series[s].y[i];
      if (!std::isfinite(v)) {
        pen = false;
        continue;
      }
      path << (pen ? " L" : " M") << X(i) << " " << Y(std::clamp(v, y_min, y_max));
      pen = true;
      o << "<circle cx=\"" << X(i) << "\" cy=\"" << Y(std::clamp(v, y_min, y_max))
        << "\" r=\"3\" fill=\"" << color << "\"><title>" << Escape(series[s].name) << ": "
        << Fixed(v) << "</title></circle>\n";
    }
    if (!path.str().empty()) {
      o << "<path d=\"" << path.str() << "\" fill=\"none\" stroke=\"" << color
        << "\" stroke-width=\"2\"/>\n";
    }
    const double ly = top + 14 + 18 * s;
    o << "<line x1=\"" << left + pw + 12 << "\" x2=\"" << left + pw + 32 << "\" y1=\"" << ly - 4
      << "\" y2=\"" << ly - 4 << "\" stroke=\"" << color << "\" stroke-width=\"2\"/><text x=\""
      << left + pw + 36 << "\" y=\"" << ly << "\" font-size=\"11\">" << Escape(series[s].name)
      << "</text>\n";
  }
  o << "</svg>\n";
  return o.str();
}

std::string CovKChart(const Evaluation& e, int split, CostAgainst against) {
  std::vector<std::string> xs;
  for (int k = 1; k <= kMaxCoverageK; ++k) xs.push_back(std::to_string(k));
  std::vector<Series> series;
  for (size_t m = 0; m < e.methods.size(); ++m) {
    const MetricsTable mt = TabulateSplit(e, static_cast<int>(m), split, against);
    Series s{e.methods[m].name, {}};
    for (int k = 1; k <= kMaxCoverageK; ++k)
      s.y.push_back(e.methods[m].k < k ? kNaN : mt.overall.cov_k(k));
    series.push_back(s);
  }
  return LineChart(std::string("Cov_K, against ") + Name(against) + " meshes", xs, "K", "Cov_K",
                   series, 0, 1);
}

std::vector<std::vector<int>> GcuBins(const Evaluation& e, int split) {
  std::vector<std::vector<int>> bins(10);
  for (int i : e.splits[split].scenes) {
    bins[std::clamp(static_cast<int>(e.scenes[i].gcu * 10), 0, 9)].push_back(i);
  }
  return bins;
}

std::string ClutterChart(const Evaluation& e, int split, CostAgainst against, bool cost) {
  const std::vector<std::vector<int>> bins = GcuBins(e, split);
  int lo = 10, hi = -1;
  for (int b = 0; b < 10; ++b) {
    if (!bins[b].empty()) {
      lo = std::min(lo, b);
      hi = std::max(hi, b);
    }
  }
  if (hi < 0) return "<p>No scenes.</p>\n";
  std::vector<std::string> xs;
  for (int b = lo; b <= hi; ++b) {
    xs.push_back(std::to_string(b * 10) + "–" + std::to_string(b * 10 + 10) + "% (" +
                 std::to_string(bins[b].size()) + ")");
  }
  std::vector<Series> series;
  double y_max = 1;
  for (size_t m = 0; m < e.methods.size(); ++m) {
    if (!cost && e.methods[m].k < kHeadlineK) continue;
    Series s{e.methods[m].name, {}};
    for (int b = lo; b <= hi; ++b) {
      std::vector<SceneMetrics> group;
      for (int i : bins[b]) group.push_back(e.methods[m].scenes[static_cast<int>(against)][i]);
      const MetricsSummary sum = Summarize(group);
      s.y.push_back(cost ? sum.c_avg : sum.cov_k(kHeadlineK));
      if (cost && std::isfinite(sum.c_avg)) y_max = std::max(y_max, sum.c_avg);
    }
    series.push_back(s);
  }
  y_max = cost ? std::ceil(y_max) : 1.0;
  return LineChart(std::string(cost ? "Top-1 C_total" : "Cov_5") + " vs GCU, against " +
                       Name(against) + " meshes",
                   xs, "GCU bin (scenes)", cost ? "mean top-1 C_total (cm)" : "Cov_5", series, 0,
                   y_max);
}

}  // namespace stowsim::eval::internal
