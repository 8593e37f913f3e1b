#pragma once
/// @file COCO instance annotations of a dataset (docs/dataset.md, "COCO export").
///
/// Every item visible in an episode's view becomes one COCO annotation: its
/// category from the fixed table of item shapes (CocoCategories), the bounding
/// box and area of its visible pixels in the stored instance mask, and that
/// mask as COCO's compressed RLE string, byte for byte what pycocotools'
/// `mask.encode` writes. Image coordinates: x right (column), y down (row),
/// in pixels; a pixel is one unit square.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "io/episode.h"

namespace stowsim::io {

/// One COCO category: an item shape.
struct CocoCategory {
  int id = 0;
  std::string name;  ///< the shape: the stem of stowsim's mesh file (assets/items/<name>.obj)
};

/// Category id of every item whose mesh is not one of stowsim's shapes.
constexpr int kCocoOtherCategoryId = 100;

/// The fixed category table, by id: box 1, book 2, cylinder 3, bottle 4,
/// polybag 5, pouch 6, wedge 7, hex_prism 8, rock 9, dome 10, other 100. Ids
/// never change; a new shape of assets/items/ gets the next free id below 100.
const std::vector<CocoCategory>& CocoCategories();

/// The category id of an item made from the mesh file `mesh_path`. The shape
/// is the file's stem, as the renderer picks an item's look (sim/scene.cc), so
/// every family made of box.obj is a box whatever the scene config calls it;
/// a stem outside the table is kCocoOtherCategoryId.
int CocoCategoryId(const std::string& mesh_path);

/// The run lengths of the pixels of `mask` (CV_8UC1) equal to `value`, in
/// column-major (Fortran) order, as pycocotools' rleEncode: the first run
/// counts other pixels (possibly 0 of them), then runs alternate. They sum to
/// rows x cols; a mask of no pixels gives {0}.
std::vector<uint32_t> CocoRunLengths(const cv::Mat& mask, int value);

/// The compressed COCO RLE string of `counts` (pycocotools' rleToString):
/// each count, minus the count two before it from the fourth count on, is
/// written in 5-bit groups, least significant first, each as the character
/// 48 + group, plus 32 when more groups follow; the last group's bit 4 is the
/// sign.
std::string CocoRleString(const std::vector<uint32_t>& counts);

/// One visible item of an episode.
struct CocoAnnotation {
  int item = 0;  ///< index into the episode's scene.items; its mask id is kFirstItemId + item
  int category_id = 0;  ///< CocoCategoryId of the item's mesh
  /// COCO bbox [x, y, w, h] in pixels: the top-left visible pixel's column and
  /// row, and the number of columns and rows the visible pixels span.
  std::array<int, 4> bbox{};
  int64_t area = 0;    ///< visible pixel count
  std::string counts;  ///< compressed RLE of the visible pixels (CocoRleString)
};

/// One annotation per item with at least one pixel in `episode.mask`, in item
/// order. Throws InputError naming `file` and the episode's mask when a mask
/// id of kFirstItemId or more names no item of the scene.
std::vector<CocoAnnotation> CocoItemAnnotations(const Episode& episode, const std::string& file);

/// What `stowsim export-coco` does.
struct CocoExportOptions {
  std::string data_dir;   ///< one dataset directory (complete shards only)
  std::string out_dir;    ///< gets instances.json and images/ (created if missing)
  std::string command;    ///< recorded in info.command
  bool progress = false;  ///< a progress bar on stderr
};

struct CocoExportSummary {
  size_t images = 0, annotations = 0;
  std::string json_path;  ///< out_dir/instances.json
};

/// Writes every episode's RGB image as out_dir/images/<shard stem>-<8-digit
/// episode index>.png and then out_dir/instances.json, each atomically, so a
/// complete instances.json implies complete images. Byte-identical on a rerun.
/// Throws InputError as OpenDatasets (a missing directory, one without a
/// complete shard), for shards of different data versions, an episode stored
/// without images, and as ReadShard.
CocoExportSummary ExportCoco(const CocoExportOptions& options);

}  // namespace stowsim::io
