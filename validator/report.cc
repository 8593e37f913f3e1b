#include "validator/report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <sstream>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/atomic_file.h"
#include "core/voxel_grid.h"
#include "sim/renderer.h"
#include "sim/scene.h"

namespace stowsim::validator {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr int kHeadlineK = 5;
constexpr int kGalleryBlades = 5;
const char* const kColumnNames[kNumStrategies + 1] = {"Direct", "Corner", "Wall", "All"};
/// Line colours for methods (colour-blind friendly Okabe-Ito order).
const char* const kPalette[] = {"#000000", "#E69F00", "#56B4E9", "#009E73",
                                "#D55E00", "#0072B2", "#CC79A7", "#F0E442"};
/// BGR colours of the ranks 1..5 drawn into images.
const cv::Scalar kRankBgr[kGalleryBlades] = {
    {0, 200, 0}, {255, 160, 0}, {0, 140, 255}, {220, 0, 220}, {0, 230, 230}};
const char* const kRankCss[kGalleryBlades] = {"#00c800", "#00a0ff", "#ff8c00", "#dc00dc",
                                              "#e6e600"};

std::string Fixed(double v, int digits = 2) {
  if (!std::isfinite(v)) return "—";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

std::string Escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '&':
        out += "&amp;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string Base64(const std::vector<uchar>& bytes) {
  static const char* kChars = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  for (size_t i = 0; i < bytes.size(); i += 3) {
    const uint32_t b0 = bytes[i];
    const uint32_t b1 = i + 1 < bytes.size() ? bytes[i + 1] : 0;
    const uint32_t b2 = i + 2 < bytes.size() ? bytes[i + 2] : 0;
    const uint32_t v = (b0 << 16) | (b1 << 8) | b2;
    out += kChars[(v >> 18) & 63];
    out += kChars[(v >> 12) & 63];
    out += i + 1 < bytes.size() ? kChars[(v >> 6) & 63] : '=';
    out += i + 2 < bytes.size() ? kChars[v & 63] : '=';
  }
  return out;
}

std::string PngDataUri(const cv::Mat& image) {
  std::vector<uchar> png;
  if (!cv::imencode(".png", image, png)) throw std::runtime_error("report: PNG encoding failed");
  return "data:image/png;base64," + Base64(png);
}

/// A table with one row of column groups above the column names.
struct Table {
  std::vector<std::pair<std::string, int>> groups;  ///< label, span
  std::vector<std::string> columns;
  std::vector<std::vector<std::string>> rows;
};

std::string HtmlTable(const Table& t) {
  std::ostringstream o;
  o << "<table>\n<thead>\n";
  if (!t.groups.empty()) {
    o << "<tr>";
    for (const auto& [label, span] : t.groups) {
      o << "<th colspan=\"" << span << "\" class=\"group\">" << Escape(label) << "</th>";
    }
    o << "</tr>\n";
  }
  o << "<tr>";
  for (const std::string& c : t.columns) o << "<th>" << Escape(c) << "</th>";
  o << "</tr>\n</thead>\n<tbody>\n";
  for (const auto& row : t.rows) {
    o << "<tr>";
    for (size_t i = 0; i < row.size(); ++i) {
      o << (i == 0 ? "<th class=\"row\">" : "<td>") << Escape(row[i])
        << (i == 0 ? "</th>" : "</td>");
    }
    o << "</tr>\n";
  }
  o << "</tbody>\n</table>\n";
  return o.str();
}

std::string MarkdownTable(const Table& t) {
  // Markdown has no column groups: the group label prefixes each column name.
  std::vector<std::string> names;
  size_t col = 0;
  for (const auto& [label, span] : t.groups) {
    for (int i = 0; i < span && col < t.columns.size(); ++i, ++col) {
      names.push_back(label.empty() ? t.columns[col] : label + " " + t.columns[col]);
    }
  }
  for (; col < t.columns.size(); ++col) names.push_back(t.columns[col]);
  std::ostringstream o;
  o << "|";
  for (const std::string& n : names) o << " " << n << " |";
  o << "\n|";
  for (size_t i = 0; i < names.size(); ++i) o << (i == 0 ? ":---|" : "---:|");
  o << "\n";
  for (const auto& row : t.rows) {
    o << "|";
    for (const std::string& c : row) o << " " << c << " |";
    o << "\n";
  }
  return o.str();
}

std::string TextTable(const Table& t) {
  std::vector<size_t> width(t.columns.size(), 0);
  for (size_t i = 0; i < t.columns.size(); ++i) width[i] = t.columns[i].size();
  const auto len = [](const std::string& s) {
    size_t n = 0;  // count UTF-8 code points, not bytes
    for (unsigned char c : s) n += (c & 0xC0) != 0x80 ? 1 : 0;
    return n;
  };
  for (size_t i = 0; i < t.columns.size(); ++i) width[i] = len(t.columns[i]);
  for (const auto& row : t.rows) {
    for (size_t i = 0; i < row.size() && i < width.size(); ++i)
      width[i] = std::max(width[i], len(row[i]));
  }
  const auto pad = [&len](const std::string& s, size_t w, bool left) {
    const std::string fill(w > len(s) ? w - len(s) : 0, ' ');
    return left ? s + fill : fill + s;
  };
  std::ostringstream o;
  if (!t.groups.empty()) {
    size_t col = 0;
    for (const auto& [label, span] : t.groups) {
      size_t w = 0;
      for (int i = 0; i < span && col < width.size(); ++i, ++col) w += width[col] + 2;
      o << pad(label, w, true);
    }
    o << "\n";
  }
  for (size_t i = 0; i < t.columns.size(); ++i) o << pad(t.columns[i], width[i], i == 0) << "  ";
  o << "\n";
  for (const auto& row : t.rows) {
    for (size_t i = 0; i < row.size(); ++i) o << pad(row[i], width[i], i == 0) << "  ";
    o << "\n";
  }
  return o.str();
}

const MetricsSummary& Column(const MetricsTable& t, int c) {
  return c < kNumStrategies ? t.by_strategy[c] : t.overall;
}

std::vector<std::pair<std::string, int>> StrategyGroups(const Evaluation& e, int split, int span) {
  std::vector<std::pair<std::string, int>> groups = {{"", 1}};
  std::array<int, kNumStrategies + 1> counts{};
  for (int i : e.splits[split].scenes) {
    ++counts[static_cast<int>(e.scenes[i].strategy)];
    ++counts[kNumStrategies];
  }
  for (int c = 0; c <= kNumStrategies; ++c) {
    std::string label = kColumnNames[c];
    if (c == static_cast<int>(Strategy::kWall)) label += "†";
    groups.push_back({label + " (" + std::to_string(counts[c]) + ")", span});
  }
  return groups;
}

bool AnyReplay(const Evaluation& e, int split) {
  for (size_t m = 0; m < e.methods.size(); ++m) {
    for (int g = 0; g < kNumCostAgainst; ++g) {
      if (TabulateSplit(e, static_cast<int>(m), split, static_cast<CostAgainst>(g))
              .overall.replay_scenes > 0)
        return true;
    }
  }
  return false;
}

std::string CovCell(const EvaluatedMethod& m, const MetricsSummary& s, int k) {
  return m.k < k ? "—" : Fixed(s.cov_k(k));
}

Table MainTable(const Evaluation& e, int split, CostAgainst against) {
  Table t;
  t.groups = StrategyGroups(e, split, 3);
  t.columns = {"Method"};
  for (int c = 0; c <= kNumStrategies; ++c) {
    t.columns.insert(t.columns.end(), {"C_avg↓", "Viol↓", "Cov_5↑"});
  }
  const bool replay = AnyReplay(e, split);
  if (replay) {
    t.groups.push_back({"Replay (All)", 2});
    t.columns.insert(t.columns.end(), {"top-1↑", "best-of-5↑"});
  }
  for (size_t m = 0; m < e.methods.size(); ++m) {
    const MetricsTable mt = TabulateSplit(e, static_cast<int>(m), split, against);
    std::vector<std::string> row = {e.methods[m].name};
    for (int c = 0; c <= kNumStrategies; ++c) {
      const MetricsSummary& s = Column(mt, c);
      row.push_back(Fixed(s.c_avg));
      row.push_back(s.scenes ? Fixed(s.viol) + " (" + std::to_string(s.violations) + ")" : "—");
      row.push_back(CovCell(e.methods[m], s, kHeadlineK));
    }
    if (replay) {
      row.push_back(Fixed(mt.overall.replay_top1));
      row.push_back(Fixed(mt.overall.replay_best_of_5));
    }
    t.rows.push_back(row);
  }
  return t;
}

Table MultimodalTable(const Evaluation& e, int split, CostAgainst against) {
  Table t;
  t.groups = StrategyGroups(e, split, 3);
  t.columns = {"Method"};
  for (int c = 0; c <= kNumStrategies; ++c)
    t.columns.insert(t.columns.end(), {"σ_tip↑", "N_m↑", "Cov↑"});
  for (size_t m = 0; m < e.methods.size(); ++m) {
    const MetricsTable mt = TabulateSplit(e, static_cast<int>(m), split, against);
    std::vector<std::string> row = {e.methods[m].name};
    for (int c = 0; c <= kNumStrategies; ++c) {
      const MetricsSummary& s = Column(mt, c);
      row.insert(row.end(), {Fixed(s.sigma_tip_cm, 1), Fixed(s.modes, 1), Fixed(s.valid_fraction)});
    }
    t.rows.push_back(row);
  }
  return t;
}

std::string Signed(double v) {
  if (!std::isfinite(v)) return "—";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%+.2f", v);
  return buf;
}

Table GapTable(const Evaluation& e, int split) {
  Table t;
  t.groups = StrategyGroups(e, split, 3);
  t.columns = {"Method"};
  for (int c = 0; c <= kNumStrategies; ++c)
    t.columns.insert(t.columns.end(), {"ΔC_avg", "ΔViol", "ΔCov_5"});
  for (size_t m = 0; m < e.methods.size(); ++m) {
    const MetricsTable r =
        TabulateSplit(e, static_cast<int>(m), split, CostAgainst::kReconstructed);
    const MetricsTable g = TabulateSplit(e, static_cast<int>(m), split, CostAgainst::kTrue);
    std::vector<std::string> row = {e.methods[m].name};
    for (int c = 0; c <= kNumStrategies; ++c) {
      const MetricsSummary &a = Column(r, c), &b = Column(g, c);
      row.push_back(Signed(a.c_avg - b.c_avg));
      row.push_back(Signed(a.viol - b.viol));
      row.push_back(
          e.methods[m].k < kHeadlineK ? "—" : Signed(a.cov_k(kHeadlineK) - b.cov_k(kHeadlineK)));
    }
    t.rows.push_back(row);
  }
  return t;
}

Table CovKTable(const Evaluation& e, int split, CostAgainst against) {
  Table t;
  t.columns = {"Method"};
  for (int k = 1; k <= kMaxCoverageK; ++k) t.columns.push_back("Cov_" + std::to_string(k));
  for (size_t m = 0; m < e.methods.size(); ++m) {
    const MetricsTable mt = TabulateSplit(e, static_cast<int>(m), split, against);
    std::vector<std::string> row = {e.methods[m].name};
    for (int k = 1; k <= kMaxCoverageK; ++k) row.push_back(CovCell(e.methods[m], mt.overall, k));
    t.rows.push_back(row);
  }
  return t;
}

struct Series {
  std::string name;
  std::vector<double> y;  ///< NaN: no point
};

/// An SVG line chart with x at categorical positions.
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
  return LineChart(std::string("Cov_K, against ") + CostAgainstName(against) + " meshes", xs, "K",
                   "Cov_K", series, 0, 1);
}

/// GCU bins of 10 %: scenes of `split` per bin.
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
                       CostAgainstName(against) + " meshes",
                   xs, "GCU bin (scenes)", cost ? "mean top-1 C_total (cm)" : "Cov_5", series, 0,
                   y_max);
}

bool Project(const CameraIntrinsics& K, const Eigen::Isometry3d& X_CB, const Eigen::Vector3d& p_B,
             cv::Point2f* uv) {
  const Eigen::Vector3d p_C = X_CB * p_B;
  if (p_C.z() <= 1e-6) return false;
  *uv = cv::Point2f(static_cast<float>(K.fx * p_C.x() / p_C.z() + K.cx),
                    static_cast<float>(K.fy * p_C.y() / p_C.z() + K.cy));
  return true;
}

cv::Mat DrawBladesOnRgb(const GalleryScene& g, const BladeSpec& blade) {
  cv::Mat image = g.rgb.clone();
  if (image.empty()) return image;
  const int n = std::min<int>(kGalleryBlades, static_cast<int>(g.blades.size()));
  for (int r = n - 1; r >= 0; --r) {  // best drawn last, on top
    std::vector<cv::Point2f> corners;
    if (!ProjectPlate(blade, g.blades[r].placement, g.intrinsics, g.X_BC, &corners)) continue;
    std::vector<cv::Point2f> hull_f;
    cv::convexHull(corners, hull_f);
    std::vector<cv::Point> hull;
    for (const cv::Point2f& p : hull_f) hull.emplace_back(cvRound(p.x), cvRound(p.y));
    cv::Mat overlay = image.clone();
    cv::fillConvexPoly(overlay, hull, kRankBgr[r], cv::LINE_AA);
    cv::addWeighted(overlay, 0.35, image, 0.65, 0, image);
    cv::polylines(image, std::vector<std::vector<cv::Point>>{hull}, true, kRankBgr[r], 2,
                  cv::LINE_AA);
    cv::Point2f tip;
    if (Project(g.intrinsics, g.X_BC.inverse(), g.blades[r].placement.TipInB(), &tip)) {
      cv::putText(image, std::to_string(r + 1), tip + cv::Point2f(4, -4), cv::FONT_HERSHEY_SIMPLEX,
                  0.6, cv::Scalar(255, 255, 255), 3, cv::LINE_AA);
      cv::putText(image, std::to_string(r + 1), tip + cv::Point2f(4, -4), cv::FONT_HERSHEY_SIMPLEX,
                  0.6, kRankBgr[r], 2, cv::LINE_AA);
    }
  }
  return image;
}

/// The reconstruction rendered from the observation camera, with the voxel
/// centres the blades occupy as green dots. Throws if OSMesa is unavailable.
cv::Mat DrawReconstruction(const GalleryScene& g, const BladeSpec& blade) {
  sim::Renderer renderer(g.intrinsics.width, g.intrinsics.height);
  std::vector<sim::RenderMesh> meshes;
  for (size_t i = 0; i < g.reconstruction.size(); ++i) {
    sim::RenderMesh m;
    m.mesh = &g.reconstruction[i];
    m.id = static_cast<uint8_t>(std::min<size_t>(i + 1, 255));
    m.color = static_cast<int>(i) < g.wall_meshes && i < static_cast<size_t>(kNumWallFaces)
                  ? sim::Scene::WallColor(static_cast<sim::WallFace>(i))
                  : Eigen::Vector3f(0.75f, 0.72f, 0.68f);
    meshes.push_back(m);
  }
  cv::Mat image = renderer.Render(meshes, g.intrinsics, g.X_BC, sim::Light{}).rgb.clone();
  const Eigen::Isometry3d X_CB = g.X_BC.inverse();
  const int n = std::min<int>(kGalleryBlades, static_cast<int>(g.blades.size()));
  for (int r = 0; r < n; ++r) {
    const BladePlacement& p = g.blades[r].placement;
    const Eigen::AlignedBox3d box = PlateMesh(blade, p).Bounds();
    const auto index = [](double v, double origin) {
      return std::clamp(static_cast<int>(std::floor((v - origin) / kVoxelSize)), 0, kVoxels - 1);
    };
    const Eigen::Vector3d o = VoxelGridOrigin();
    for (int ix = index(box.min().x(), o.x()); ix <= index(box.max().x(), o.x()); ++ix) {
      for (int iy = index(box.min().y(), o.y()); iy <= index(box.max().y(), o.y()); ++iy) {
        for (int iz = index(box.min().z(), o.z()); iz <= index(box.max().z(), o.z()); ++iz) {
          if (!PlateIntersectsBox(blade, p, VoxelLower(ix, iy, iz), VoxelUpper(ix, iy, iz)))
            continue;
          cv::Point2f uv;
          if (Project(g.intrinsics, X_CB, VoxelCenter(ix, iy, iz), &uv)) {
            cv::circle(image, uv, 2, cv::Scalar(0, 200, 0), cv::FILLED, cv::LINE_AA);
          }
        }
      }
    }
  }
  return image;
}

std::string SplitSection(const Evaluation& e, int split) {
  const Split& s = e.splits[split];
  std::ostringstream o;
  o << "<section id=\"split-" << Escape(s.name) << "\">\n<h2>Split: " << Escape(s.name) << " ("
    << s.scenes.size() << " scenes)</h2>\n<p>" << Escape(s.description) << ".</p>\n";
  if (!s.note.empty()) o << "<p class=\"note\">" << Escape(s.note) << "</p>\n";
  if (s.scenes.empty()) return o.str() + "</section>\n";
  for (int g = 0; g < kNumCostAgainst; ++g) {
    const auto against = static_cast<CostAgainst>(g);
    o << "<h3>Cost and coverage against " << CostAgainstName(against) << " meshes"
      << (against == CostAgainst::kReconstructed ? " (the paper's protocol)" : "") << "</h3>\n"
      << HtmlTable(MainTable(e, split, against));
  }
  o << "<h3>Gap: reconstructed − true</h3>\n<p>Positive ΔC_avg: the reconstruction makes the "
       "predictions look worse than they are on the true geometry.</p>\n"
    << HtmlTable(GapTable(e, split));
  for (int g = 0; g < kNumCostAgainst; ++g) {
    const auto against = static_cast<CostAgainst>(g);
    o << "<h3>Multi-modality against " << CostAgainstName(against) << " meshes</h3>\n"
      << HtmlTable(MultimodalTable(e, split, against));
  }
  o << "<h3>Cov_K curves</h3>\n<div class=\"charts\">";
  for (int g = 0; g < kNumCostAgainst; ++g) o << CovKChart(e, split, static_cast<CostAgainst>(g));
  o << "</div>\n";
  if (split == 0) {
    o << "<h3>Clutter</h3>\n<div class=\"charts\">";
    for (int g = 0; g < kNumCostAgainst; ++g) {
      o << ClutterChart(e, split, static_cast<CostAgainst>(g), false);
      o << ClutterChart(e, split, static_cast<CostAgainst>(g), true);
    }
    o << "</div>\n";
  }
  return o.str() + "</section>\n";
}

std::string GallerySection(const Evaluation& e, std::vector<std::string>* notes) {
  std::ostringstream o;
  o << "<section id=\"gallery\">\n<h2>Gallery</h2>\n<p>Left: the observed RGB view with the top "
    << kGalleryBlades
    << " blades projected through the camera (K, X_BC), rank 1 on top. Right: the reconstructed "
       "meshes rendered off-screen (sim::Renderer, OSMesa) from the same camera, with the centres "
       "of the 32³ voxels the blades occupy drawn as green dots (drawn over everything, not "
       "occlusion-tested).</p>\n";
  bool render_failed = false;
  for (const GalleryScene& g : e.gallery) {
    o << "<div class=\"scene\"><h3>" << Escape(g.title) << " — " << StrategyName(g.strategy)
      << ", GCU " << Fixed(100 * g.gcu, 0) << "%, blades of " << Escape(g.method) << "</h3>\n";
    if (!g.rgb.empty())
      o << "<img alt=\"RGB view with blades\" src=\"" << PngDataUri(DrawBladesOnRgb(g, e.blade))
        << "\">";
    if (!render_failed && !g.reconstruction.empty()) {
      try {
        o << "<img alt=\"reconstruction with blade voxels\" src=\""
          << PngDataUri(DrawReconstruction(g, e.blade)) << "\">";
      } catch (const std::exception& ex) {
        render_failed = true;
        notes->push_back(std::string("gallery: the reconstruction pictures are left out (") +
                         ex.what() + ")");
      }
    }
    Table t;
    t.columns = {"Rank", "C_total reconstructed", "C_total true", "valid (reconstructed)",
                 "replay"};
    for (size_t r = 0; r < g.blades.size() && r < static_cast<size_t>(kGalleryBlades); ++r) {
      const GalleryBlade& b = g.blades[r];
      t.rows.push_back({std::to_string(r + 1), Fixed(b.cost[0]), Fixed(b.cost[1]),
                        b.cost[0] < kValidCost ? "yes" : "no",
                        b.replay_success ? (*b.replay_success ? "success" : "failure") : "—"});
    }
    std::string table = HtmlTable(t);
    // Colour the rank cells as the blades are drawn.
    for (size_t r = 0; r < t.rows.size(); ++r) {
      const std::string from = "<th class=\"row\">" + std::to_string(r + 1) + "</th>";
      const std::string to = "<th class=\"row\" style=\"color:" + std::string(kRankCss[r]) + "\">" +
                             std::to_string(r + 1) + "</th>";
      const size_t at = table.find(from);
      if (at != std::string::npos) table.replace(at, from.size(), to);
    }
    o << table << "</div>\n";
  }
  if (e.gallery.empty()) o << "<p>No gallery scenes.</p>\n";
  return o.str() + "</section>\n";
}

nlohmann::json SummaryJson(const EvaluatedMethod& m, const MetricsSummary& s) {
  const auto num = [](double v) {
    return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
  };
  nlohmann::json cov = nlohmann::json::object();
  for (int k = 1; k <= kMaxCoverageK; ++k)
    cov[std::to_string(k)] = m.k < k ? nlohmann::json(nullptr) : num(s.cov_k(k));
  return {{"scenes", s.scenes},
          {"missing", s.missing},
          {"scored", s.scored},
          {"c_avg", num(s.c_avg)},
          {"violations", s.violations},
          {"viol", num(s.viol)},
          {"cov_k", cov},
          {"multimodal_scenes", s.multimodal_scenes},
          {"sigma_tip_cm", num(s.sigma_tip_cm)},
          {"n_m", num(s.modes)},
          {"valid_fraction", num(s.valid_fraction)},
          {"replay_scenes", s.replay_scenes},
          {"replay_top1", num(s.replay_top1)},
          {"replay_best_of_5", num(s.replay_best_of_5)}};
}

std::string Csv(double v) { return std::isfinite(v) ? Fixed(v, 6) : ""; }

constexpr const char* kStyle = R"(
body { font-family: sans-serif; margin: 1.5em; max-width: 1400px; color: #222; }
table { border-collapse: collapse; margin: 0.5em 0 1.2em; font-size: 13px; }
th, td { border: 1px solid #ccc; padding: 3px 7px; text-align: right; }
th.row { text-align: left; }
th.group { text-align: center; background: #f2f2f2; }
thead th { background: #f8f8f8; }
.note { color: #8a5300; }
.charts svg { margin-right: 1em; }
.scene img { max-width: 48%; margin-right: 1%; border: 1px solid #ccc; }
code { background: #f4f4f4; }
)";

}  // namespace

const char* CostAgainstName(CostAgainst g) {
  return g == CostAgainst::kReconstructed ? "reconstructed" : "true";
}

MetricsTable TabulateSplit(const Evaluation& evaluation, int method, int split,
                           CostAgainst against) {
  const std::vector<SceneMetrics>& all =
      evaluation.methods.at(method).scenes[static_cast<int>(against)];
  std::vector<SceneMetrics> scenes;
  for (int i : evaluation.splits.at(split).scenes) scenes.push_back(all.at(i));
  return Tabulate(scenes);
}

std::string FormatMainTableText(const Evaluation& evaluation, int split, CostAgainst against) {
  return TextTable(MainTable(evaluation, split, against));
}

bool ProjectPlate(const BladeSpec& blade, const BladePlacement& placement,
                  const CameraIntrinsics& intrinsics, const Eigen::Isometry3d& X_BC,
                  std::vector<cv::Point2f>* corners) {
  corners->clear();
  const Eigen::Isometry3d X_CB = X_BC.inverse();
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector3d p_P((i & 1) ? placement.extension : 0.0,
                              ((i & 2) ? 0.5 : -0.5) * blade.thickness,
                              ((i & 4) ? 0.5 : -0.5) * blade.height);
    cv::Point2f uv;
    if (!Project(intrinsics, X_CB, placement.X_BP * p_P, &uv)) return false;
    corners->push_back(uv);
  }
  return true;
}

ReportFiles WriteReport(const Evaluation& e, const std::string& out_dir) {
  namespace fs = std::filesystem;
  fs::create_directories(out_dir);
  ReportFiles files;
  const auto path = [&out_dir](const char* name) { return (fs::path(out_dir) / name).string(); };
  files.index_html = path("index.html");
  files.tables_md = path("tables.md");
  files.metrics_json = path("metrics.json");
  files.main_csv = path("main.csv");
  files.multimodal_csv = path("multimodal.csv");
  files.cov_k_csv = path("cov_k.csv");

  // HTML.
  std::vector<std::string> notes = e.notes;
  const std::string gallery = GallerySection(e, &notes);
  std::ostringstream html;
  html << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
          "<title>stowsim evaluation report</title>\n<style>"
       << kStyle << "</style>\n</head>\n<body>\n<h1>stowsim evaluation report</h1>\n";
  html << "<p>" << e.scenes.size() << " scenes from";
  for (const std::string& d : e.datasets) html << " <code>" << Escape(d) << "</code>";
  html << ". C_total in cm; valid = C_total &lt; 1.0; Viol = fraction of scenes whose top-1 "
          "penetrates some element deeper than its margin (count in brackets); Cov_5 = fraction "
          "of scenes with a valid pose among the top 5 (— where a method gives fewer than 5); "
          "σ_tip (cm), N_m (DBSCAN ε 3 cm, min 5) and Cov (mean valid fraction) over up to 100 "
          "candidates. † Wall omits the reach cost and uses 5 cm side margins. Definitions: "
          "docs/metrics.md.</p>\n";
  if (!notes.empty()) {
    html << "<ul class=\"note\">\n";
    for (const std::string& n : notes) html << "<li>" << Escape(n) << "</li>\n";
    html << "</ul>\n";
  }
  html << "<nav><p>";
  for (const Split& s : e.splits)
    html << "<a href=\"#split-" << Escape(s.name) << "\">" << Escape(s.name) << "</a> · ";
  html << "<a href=\"#gallery\">gallery</a> · <a href=\"#methods\">methods</a></p></nav>\n";
  for (size_t s = 0; s < e.splits.size(); ++s) html << SplitSection(e, static_cast<int>(s));
  html << gallery;
  html << "<section id=\"methods\">\n<h2>Methods</h2>\n";
  Table methods;
  methods.columns = {"Method", "K", "candidates", "source"};
  for (const EvaluatedMethod& m : e.methods) {
    methods.rows.push_back({m.name, std::to_string(m.k), std::to_string(m.candidates), m.source});
  }
  html << HtmlTable(methods) << "</section>\n</body>\n</html>\n";

  // Markdown, JSON, CSV.
  std::ostringstream md, main_csv, mm_csv, cov_csv;
  md << "# stowsim evaluation\n\n"
     << e.scenes.size() << " scenes. Definitions: docs/metrics.md.\n\n";
  for (const std::string& n : notes) md << "- " << n << "\n";
  main_csv << "split,against,method,strategy,scenes,missing,scored,c_avg,violations,viol,cov_5,"
              "replay_scenes,replay_top1,replay_best_of_5\n";
  mm_csv << "split,against,method,strategy,multimodal_scenes,sigma_tip_cm,n_m,valid_fraction\n";
  cov_csv << "split,against,method,k,cov\n";
  nlohmann::json j;
  j["datasets"] = e.datasets;
  j["scenes"] = e.scenes.size();
  j["notes"] = notes;
  j["methods"] = nlohmann::json::array();
  for (const EvaluatedMethod& m : e.methods) {
    j["methods"].push_back(
        {{"name", m.name}, {"k", m.k}, {"candidates", m.candidates}, {"source", m.source}});
  }
  j["splits"] = nlohmann::json::array();
  for (size_t s = 0; s < e.splits.size(); ++s) {
    const Split& split = e.splits[s];
    md << "\n## Split: " << split.name << " (" << split.scenes.size() << " scenes)\n\n"
       << split.description << ".\n";
    if (!split.note.empty()) md << "\n" << split.note << "\n";
    nlohmann::json js = {{"name", split.name},
                         {"description", split.description},
                         {"scenes", split.scenes.size()},
                         {"note", split.note}};
    js["results"] = nlohmann::json::object();
    if (!split.scenes.empty()) {
      for (int g = 0; g < kNumCostAgainst; ++g) {
        const auto against = static_cast<CostAgainst>(g);
        md << "\n### Cost and coverage against " << CostAgainstName(against) << " meshes\n\n"
           << MarkdownTable(MainTable(e, static_cast<int>(s), against));
        md << "\n### Multi-modality against " << CostAgainstName(against) << " meshes\n\n"
           << MarkdownTable(MultimodalTable(e, static_cast<int>(s), against));
        md << "\n### Cov_K against " << CostAgainstName(against) << " meshes\n\n"
           << MarkdownTable(CovKTable(e, static_cast<int>(s), against));
      }
      md << "\n### Gap: reconstructed − true\n\n"
         << MarkdownTable(GapTable(e, static_cast<int>(s)));
    }
    for (int g = 0; g < kNumCostAgainst; ++g) {
      const auto against = static_cast<CostAgainst>(g);
      nlohmann::json jg = nlohmann::json::object();
      for (size_t m = 0; m < e.methods.size(); ++m) {
        const EvaluatedMethod& method = e.methods[m];
        const MetricsTable t = TabulateSplit(e, static_cast<int>(m), static_cast<int>(s), against);
        nlohmann::json jm = nlohmann::json::object();
        for (int c = 0; c <= kNumStrategies; ++c) {
          const MetricsSummary& sum = Column(t, c);
          jm[kColumnNames[c]] = SummaryJson(method, sum);
          const std::string prefix = split.name + "," + CostAgainstName(against) + "," +
                                     method.name + "," + kColumnNames[c] + ",";
          main_csv << prefix << sum.scenes << "," << sum.missing << "," << sum.scored << ","
                   << Csv(sum.c_avg) << "," << sum.violations << "," << Csv(sum.viol) << ","
                   << (method.k < kHeadlineK ? "" : Csv(sum.cov_k(kHeadlineK))) << ","
                   << sum.replay_scenes << "," << Csv(sum.replay_top1) << ","
                   << Csv(sum.replay_best_of_5) << "\n";
          mm_csv << prefix << sum.multimodal_scenes << "," << Csv(sum.sigma_tip_cm) << ","
                 << Csv(sum.modes) << "," << Csv(sum.valid_fraction) << "\n";
        }
        for (int k = 1; k <= kMaxCoverageK && k <= method.k; ++k) {
          cov_csv << split.name << "," << CostAgainstName(against) << "," << method.name << "," << k
                  << "," << Csv(t.overall.cov_k(k)) << "\n";
        }
        jg[method.name] = jm;
      }
      js["results"][CostAgainstName(against)] = jg;
    }
    j["splits"].push_back(js);
  }

  WriteTextAtomically(files.index_html, html.str());
  WriteTextAtomically(files.tables_md, md.str());
  WriteTextAtomically(files.metrics_json, j.dump(1) + "\n");
  WriteTextAtomically(files.main_csv, main_csv.str());
  WriteTextAtomically(files.multimodal_csv, mm_csv.str());
  WriteTextAtomically(files.cov_k_csv, cov_csv.str());
  return files;
}

}  // namespace stowsim::validator
