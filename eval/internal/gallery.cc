#include "eval/internal/gallery.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <sstream>
#include <stdexcept>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/voxel_grid.h"
#include "eval/internal/report_format.h"
#include "eval/report.h"
#include "sim/renderer.h"
#include "sim/scene.h"
#include "validator/metrics.h"

namespace stowsim::eval::internal {
namespace {

/// BGR colours of the ranks 1..5 drawn into images.
const cv::Scalar kRankBgr[kGalleryBlades] = {
    {0, 200, 0}, {255, 160, 0}, {0, 140, 255}, {220, 0, 220}, {0, 230, 230}};
const char* const kRankCss[kGalleryBlades] = {"#00c800", "#00a0ff", "#ff8c00", "#dc00dc",
                                              "#e6e600"};

}  // namespace

bool ProjectPoint(const CameraIntrinsics& K, const Eigen::Isometry3d& X_CB,
                  const Eigen::Vector3d& p_B, cv::Point2f* uv) {
  const Eigen::Vector3d p_C = X_CB * p_B;
  if (p_C.z() <= 1e-6) return false;
  const Eigen::Vector2d px = K.Project(p_C);
  *uv = cv::Point2f(static_cast<float>(px.x()), static_cast<float>(px.y()));
  return true;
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
    if (ProjectPoint(g.intrinsics, g.X_BC.inverse(), g.blades[r].placement.TipInB(), &tip)) {
      cv::putText(image, std::to_string(r + 1), tip + cv::Point2f(4, -4), cv::FONT_HERSHEY_SIMPLEX,
                  0.6, cv::Scalar(255, 255, 255), 3, cv::LINE_AA);
      cv::putText(image, std::to_string(r + 1), tip + cv::Point2f(4, -4), cv::FONT_HERSHEY_SIMPLEX,
                  0.6, kRankBgr[r], 2, cv::LINE_AA);
    }
  }
  return image;
}

cv::Mat DrawReconstruction(const GalleryScene& g, const BladeSpec& blade) {
  sim::Renderer renderer(g.intrinsics.width, g.intrinsics.height);
  std::vector<sim::RenderMesh> meshes;
  for (size_t i = 0; i < g.reconstruction.size(); ++i) {
    sim::RenderMesh m;
    m.mesh = &g.reconstruction[i];
    m.id = static_cast<uint8_t>(std::min<size_t>(i + 1, 255));
    m.color = static_cast<int>(i) < g.wall_meshes && i < static_cast<size_t>(kNumWallFaces)
                  ? sim::Scene::WallColor(static_cast<WallFace>(i))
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
          if (ProjectPoint(g.intrinsics, X_CB, VoxelCenter(ix, iy, iz), &uv)) {
            cv::circle(image, uv, 2, cv::Scalar(0, 200, 0), cv::FILLED, cv::LINE_AA);
          }
        }
      }
    }
  }
  return image;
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
    o << "<div class=\"scene\"><h3>" << Escape(g.title) << " — " << Name(g.strategy) << ", GCU "
      << Fixed(100 * g.gcu, 0) << "%, blades of " << Escape(g.method) << "</h3>\n";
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
                        b.cost[0] < validator::kValidCost ? "yes" : "no",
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

}  // namespace stowsim::eval::internal
