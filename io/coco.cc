#include "io/coco.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <set>
#include <stdexcept>
#include <system_error>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "core/atomic_file.h"
#include "core/errors.h"
#include "core/pod_geometry.h"
#include "core/progress.h"
#include "core/version.h"
#include "io/dataset.h"
#include "io/image_file.h"

namespace stowsim::io {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

/// "episodes/00000042", the episode's group in its shard (docs/dataset.md).
std::string EpisodeGroup(uint64_t index) {
  char name[40];
  std::snprintf(name, sizeof name, "episodes/%08llu", static_cast<unsigned long long>(index));
  return name;
}

/// "images/shard-00000-of-00004-00000042.png".
std::string ImageFileName(const std::string& shard, uint64_t index) {
  char suffix[40];
  std::snprintf(suffix, sizeof suffix, "-%08llu.png", static_cast<unsigned long long>(index));
  return "images/" + fs::path(shard).stem().string() + suffix;
}

Json CategoriesJson() {
  Json categories = Json::array();
  for (const CocoCategory& c : CocoCategories()) {
    categories.push_back({{"id", c.id}, {"name", c.name}, {"supercategory", "item"}});
  }
  return categories;
}

}  // namespace

const std::vector<CocoCategory>& CocoCategories() {
  static const std::vector<CocoCategory> kCategories = {
      {1, "box"},
      {2, "book"},
      {3, "cylinder"},
      {4, "bottle"},
      {5, "polybag"},
      {6, "pouch"},
      {7, "wedge"},
      {8, "hex_prism"},
      {9, "rock"},
      {10, "dome"},
      {kCocoOtherCategoryId, "other"},
  };
  return kCategories;
}

int CocoCategoryId(const std::string& mesh_path) {
  const std::string shape = fs::path(mesh_path).stem().string();
  for (const CocoCategory& c : CocoCategories()) {
    if (c.id != kCocoOtherCategoryId && c.name == shape) return c.id;
  }
  return kCocoOtherCategoryId;
}

std::vector<uint32_t> CocoRunLengths(const cv::Mat& mask, int value) {
  CV_Assert(mask.type() == CV_8UC1);
  std::vector<uint32_t> counts;
  bool inside = false;  // runs start with pixels that are not `value`
  uint32_t run = 0;
  for (int col = 0; col < mask.cols; ++col) {
    for (int row = 0; row < mask.rows; ++row) {
      const bool in = mask.at<uint8_t>(row, col) == value;
      if (in != inside) {
        counts.push_back(run);
        run = 0;
        inside = in;
      }
      ++run;
    }
  }
  counts.push_back(run);
  return counts;
}

std::string CocoRleString(const std::vector<uint32_t>& counts) {
  std::string s;
  for (size_t i = 0; i < counts.size(); ++i) {
    int64_t x = counts[i];
    if (i > 2) x -= counts[i - 2];
    bool more = true;
    while (more) {
      // The low 5 bits and an arithmetic shift by 5, written so that they
      // hold for negative x whatever the compiler does with >> on signed values.
      int group = static_cast<int>(((x % 32) + 32) % 32);
      x = (x - group) / 32;
      more = (group & 0x10) != 0 ? x != -1 : x != 0;
      if (more) group |= 0x20;
      s.push_back(static_cast<char>(48 + group));
    }
  }
  return s;
}

std::vector<CocoAnnotation> CocoItemAnnotations(const Episode& episode, const std::string& file) {
  const cv::Mat& mask = episode.mask;
  CV_Assert(mask.type() == CV_8UC1);
  const size_t items = episode.scene.items.size();
  struct Extent {
    int64_t area = 0;
    int x0 = std::numeric_limits<int>::max(), y0 = std::numeric_limits<int>::max();
    int x1 = -1, y1 = -1;
  };
  std::vector<Extent> extents(items);
  for (int row = 0; row < mask.rows; ++row) {
    const uint8_t* p = mask.ptr<uint8_t>(row);
    for (int col = 0; col < mask.cols; ++col) {
      if (p[col] < kFirstItemId) continue;
      const size_t k = static_cast<size_t>(p[col] - kFirstItemId);
      if (k >= items) {
        ThrowInputError(file, EpisodeGroup(episode.index) + "/mask", std::to_string(p[col]),
                        "an item id (" + std::to_string(kFirstItemId) +
                            " + k) must name one of "
                            "the scene's " +
                            std::to_string(items) + " items");
      }
      Extent& e = extents[k];
      ++e.area;
      e.x0 = std::min(e.x0, col);
      e.x1 = std::max(e.x1, col);
      e.y0 = std::min(e.y0, row);
      e.y1 = std::max(e.y1, row);
    }
  }
  std::vector<CocoAnnotation> out;
  for (size_t k = 0; k < items; ++k) {
    const Extent& e = extents[k];
    if (e.area == 0) continue;
    CocoAnnotation a;
    a.item = static_cast<int>(k);
    a.category_id = CocoCategoryId(episode.scene.items[k].mesh_path);
    a.bbox = {e.x0, e.y0, e.x1 - e.x0 + 1, e.y1 - e.y0 + 1};
    a.area = e.area;
    a.counts = CocoRleString(CocoRunLengths(mask, kFirstItemId + static_cast<int>(k)));
    out.push_back(std::move(a));
  }
  return out;
}

CocoExportSummary ExportCoco(const CocoExportOptions& options) {
  // The small datasets first (OpenDatasets): the episode count for the
  // progress bar, and the data versions, which must agree before any file is
  // written.
  const DatasetIndex index = OpenDatasets({options.data_dir});
  const uint64_t total = index.entries.size();
  const std::vector<ShardVersion> versions = index.versions();
  std::set<std::string> families;
  for (const DatasetIndex::Shard& shard : index.shards) families.insert(shard.info.family);
  const ShardInfo& first = index.shards.front().info;
  CheckDataVersions(versions, /*allow_mixed=*/false);

  const fs::path out_dir(options.out_dir);
  {
    std::error_code error;
    fs::create_directories(out_dir / "images", error);
    if (error || !fs::is_directory(out_dir / "images")) {
      ThrowInputError(options.out_dir, "directory", (out_dir / "images").string(),
                      "must exist or be creatable" + (error ? " (" + error.message() + ")"
                                                            : std::string(" (not a directory)")));
    }
  }

  CocoExportSummary summary;
  Json images = Json::array();
  Json annotations = Json::array();
  ProgressBar bar("export-coco", "episodes", total, options.progress);
  for (const DatasetIndex::Shard& indexed : index.shards) {
    const std::string& shard = indexed.path;
    const std::string shard_name = fs::path(shard).filename().string();
    for (const Episode& ep : ReadShard(shard)) {
      if (ep.rgb.empty() || ep.mask.empty() || ep.rgb.size() != ep.mask.size()) {
        ThrowInputError(shard, EpisodeGroup(ep.index) + "/rgb",
                        ep.rgb.empty() ? "(empty)" : "not the size of mask",
                        "a COCO export needs each episode's rgb and mask, of one size");
      }
      const std::string file_name = ImageFileName(shard, ep.index);
      WriteImageAtomically((out_dir / file_name).string(), ep.rgb);
      const int image_id = static_cast<int>(images.size()) + 1;
      images.push_back({{"id", image_id},
                        {"file_name", file_name},
                        {"width", ep.rgb.cols},
                        {"height", ep.rgb.rows},
                        {"license", 1},
                        {"episode", ep.index},
                        {"seed", ep.seed},
                        {"shard", shard_name}});
      for (const CocoAnnotation& a : CocoItemAnnotations(ep, shard)) {
        annotations.push_back(
            {{"id", annotations.size() + 1},
             {"image_id", image_id},
             {"category_id", a.category_id},
             {"segmentation", {{"size", {ep.mask.rows, ep.mask.cols}}, {"counts", a.counts}}},
             {"area", a.area},
             {"bbox", {a.bbox[0], a.bbox[1], a.bbox[2], a.bbox[3]}},
             {"iscrowd", 0},
             {"item", a.item},
             {"family", ep.scene.items[a.item].family}});
      }
      bar.Advance();
    }
  }
  bar.Finish();

  Json info = {{"description", "stowsim instance annotations of the items in the pod"},
               {"version", kVersion},
               {"contributor", "stowsim"},
               {"stowsim_data_version", first.data_version},
               {"stowsim_schema_version", kDatasetSchemaVersion},
               {"scene_families", Json(std::vector<std::string>(families.begin(), families.end()))},
               {"base_seed", first.base_seed},
               {"command", options.command}};
  Json licenses = Json::array();
  licenses.push_back(
      {{"id", 1}, {"name", "Apache-2.0"}, {"url", "https://www.apache.org/licenses/LICENSE-2.0"}});
  const Json root = {{"info", info},
                     {"licenses", licenses},
                     {"images", images},
                     {"annotations", annotations},
                     {"categories", CategoriesJson()}};
  summary.images = images.size();
  summary.annotations = annotations.size();
  summary.json_path = (out_dir / "instances.json").string();
  WriteTextAtomically(summary.json_path, root.dump() + "\n");
  return summary;
}

}  // namespace stowsim::io
