#include "io/internal/shard_schema.h"

#include "core/errors.h"
#include "core/voxel_grid.h"
#include "io/internal/field_table.h"
#include "validator/replay.h"

namespace stowsim::io::internal {
namespace {

using Episode = StoredEpisode;
using Perception = StoredPerception;
using Replay = validator::ReplayResult;
using validator::ItemReplay;

/// Prefix of the content-hash stream; bump with any change to the stream.
constexpr char kHashDomain[] = "stowsim-episode-v1";

void CheckStrategy(int value, const std::string& file, const std::string& object) {
  if (value < 0 || value >= validator::kNumStrategies) {
    ThrowInputError(file, object, std::to_string(value),
                    "must be 0 (Direct), 1 (Corner) or 2 (Wall)");
  }
}

const std::vector<Column<AffordanceRow>>& AffordanceColumns() {
  static const std::vector<Column<AffordanceRow>> columns = {
      ColumnOf<int8_t, int32_t>("strategy", &AffordanceRow::strategy),  // hashed as int32
      ColumnOf<double>("y", &AffordanceRow::y),
      ColumnOf<double>("z", &AffordanceRow::z),
      ColumnOf<double>("roll", &AffordanceRow::roll),
      ColumnOf<double>("extension", &AffordanceRow::extension),
      ColumnOf<double>("extension_min", &AffordanceRow::extension_min),
      ColumnOf<double>("extension_max", &AffordanceRow::extension_max),
      ColumnOf<double>("cost", &AffordanceRow::cost),
      ColumnOf<int32_t>("mode", &AffordanceRow::mode),
  };
  return columns;
}

/// perception/: what perception made of the observation alone.
FieldTable<Perception> PerceptionTable() {
  using P = Perception;
  const Shape grid = {kVoxels, kVoxels, kVoxels};
  return {
      GroupField<P>("walls",
                    {ArrayField<double>("nodes", &P::wall_nodes, {kNumWallFaces, Dim::Any(), 3},
                                        "must be 5 x n^2 x 3")}),
      GroupField<P>(
          "objects",
          {ArrayField<double>("vertices", &P::vertices, {"V", 3}, "must be V x 3", kTableStorage),
           ArrayField<int32_t>("triangles", &P::triangles, {"F", 3}, "must be F x 3",
                               kTableStorage),
           ArrayField<int32_t>("vertex_count", &P::vertex_count, {"objects"},
                               "must hold one count per object"),
           ArrayField<int32_t>("triangle_count", &P::triangle_count, {"objects"},
                               "must hold one count per object"),
           ArrayField<int32_t>("id", &P::object_id, {"objects"}, "must hold one id per object"),
           CheckField<P>("id",
                         [](const P& p, const Node& objects, ReadContext* context) {
                           int64_t vertices = 0, triangles = 0;
                           for (size_t k = 0; k < p.vertex_count.size(); ++k) {
                             vertices += p.vertex_count[k];
                             triangles += p.triangle_count[k];
                           }
                           if (vertices != static_cast<int64_t>(p.vertices.size() / 3) ||
                               triangles != static_cast<int64_t>(p.triangles.size() / 3)) {
                             ThrowInputError(
                                 context->file, objects.Child("vertex_count"),
                                 std::to_string(vertices),
                                 "per-object counts must add up to the vertex and triangle tables");
                           }
                         })}),
      GroupField<P>(
          "voxels",
          {ArrayField<uint8_t>("occupy", &P::occupy, grid, "must be 32 x 32 x 32", kImageStorage),
           ArrayField<uint8_t>("object", &P::object, grid, "must be 32 x 32 x 32", kImageStorage),
           ArrayField<uint8_t>("blade", &P::blade, grid, "must be 32 x 32 x 32", kImageStorage)}),
  };
}

/// replay/: the physics replay of the production trajectory.
FieldTable<Replay> ReplayTable() {
  using R = Replay;
  return {
      WithCheck(WithAttribute(ScalarField<int32_t>("verdict", &R::verdict), "name",
                              [](const R& r) { return Name(r.verdict); }),
                [](const R& r, const std::string& file, const std::string& object) {
                  const int verdict = static_cast<int>(r.verdict);
                  if (verdict < 0 || verdict >= validator::kNumReplayVerdicts) {
                    ThrowInputError(
                        file, object, std::to_string(verdict),
                        "must be 0 .. " + std::to_string(validator::kNumReplayVerdicts - 1));
                  }
                }),
      StringField<R>("detail", &R::detail),
      ScalarField<int32_t>("failed_step", &R::failed_step),
      ScalarField<int32_t>("steps", &R::steps),
      ScalarField<uint8_t>("reached_extension", &R::reached_extension),
      ScalarField<double>("failure_time", &R::failure_time),
      ScalarField<double>("commanded_extension", &R::commanded_extension),
      ScalarField<double>("achieved_extension", &R::achieved_extension),
      ScalarField<double>("max_blade_force", &R::max_blade_force),
      ScalarField<double>("max_item_displacement", &R::max_item_displacement),
      ScalarField<double>("max_item_tilt", &R::max_item_tilt),
      ArrayField<double>("max_wall_deflection", &R::max_wall_deflection, {kNumWallFaces},
                         "must hold 5 faces"),
      ScalarField<uint8_t>("back_push_through", &R::back_push_through),
      ScalarField<uint8_t>("lateral_push_through", &R::lateral_push_through),
      ScalarField<int32_t>("items_ejected", &R::items_ejected),
      ScalarField<int32_t>("items_toppled", &R::items_toppled),
      ColumnGroupField("items", &R::items,
                       {ColumnOf<double>("max_blade_force", &ItemReplay::max_blade_force),
                        ColumnOf<double>("displacement", &ItemReplay::displacement),
                        ColumnOf<double>("tilt", &ItemReplay::tilt),
                        ColumnOf<uint8_t>("ejected", &ItemReplay::ejected),
                        ColumnOf<uint8_t>("toppled", &ItemReplay::toppled)},
                       {"N"}, "must hold N like items/pose"),
  };
}

/// The episode group, in file order. Extents: H x W image, N items, T steps.
const FieldTable<Episode>& EpisodeTable() {
  using E = Episode;
  static const FieldTable<E> table = {
      ScalarField<uint64_t>("index", &E::index),
      ScalarField<uint64_t>("seed", &E::seed),
      // Observation. RGB order on disk (h5py / matplotlib convention).
      WithAttribute(ImageField("rgb", &E::rgb, CV_8UC3, {"H", "W", 3}, "must be H x W x 3",
                               kImageStorage, /*rgb_on_disk=*/true),
                    "channel_order", [](const E&) { return "RGB"; }),
      ImageField("depth", &E::depth, CV_32FC1, {"H", "W"}, "must be H x W like rgb", kImageStorage),
      ImageField("mask", &E::mask, CV_8UC1, {"H", "W"}, "must be H x W like rgb", kImageStorage),
      // Scene.
      ArrayField<double>("K", &E::K, {3, 3}, "must be 3 x 3"),
      ArrayField<double>("X_BC", &E::X_BC, {7}, "must be [x, y, z, qw, qx, qy, qz]"),
      StringField<E>("scene_json", &E::scene_json),
      GroupField<E>(
          "items",
          {ArrayField<double>("pose", &E::item_pose, {"N", 7}, "must be N x 7"),
           ArrayField<double>("scale", &E::item_scale, {"N", 3}, "must be N x 3 like items/pose"),
           StringsField<E>("mesh", &E::item_mesh, {"N"}, "must hold N like items/pose"),
           StringsField<E>("family", &E::item_family, {"N"}, "must hold N like items/pose")}),
      GroupField<E>(
          "walls",
          {WithAttribute(ArrayField<double>("nodes", &E::wall_nodes, {kNumWallFaces, Dim::Any(), 3},
                                            "must be 5 x n^2 x 3"),
                         "face_order",
                         [](const E&) { return NameList<WallFace>(NameCase::kExact, ","); })}),
      ScalarField<double>("gcu", &E::gcu),
      ScalarField<int32_t>("rejections", &E::rejections),
      // Production label.
      WithCheck(WithAttribute(ScalarField<int32_t>("strategy", &E::strategy), "name",
                              [](const E& e) { return Name(static_cast<Strategy>(e.strategy)); }),
                [](const E& e, const std::string& file, const std::string& object) {
                  CheckStrategy(e.strategy, file, object);
                }),
      GroupField<E>("trajectory",
                    {StringsField<E>("primitive", &E::primitive, {"T"}, "must hold T strings"),
                     ArrayField<double>("pose", &E::trajectory_pose, {"T", 7},
                                        "must be T x 7 like primitive"),
                     ArrayField<double>("extension", &E::trajectory_extension, {"T"},
                                        "must hold T like primitive")}),
      ScalarField<int32_t>("critical_step", &E::critical_step),
      ScalarField<double>("production_cost", &E::production_cost),
      // Ground-truth affordance set.
      CompoundField<E, AffordanceRow>(
          "affordances", &E::affordances, AffordanceColumns(), kTableStorage,
          [](const AffordanceRow& row, const std::string& file, const std::string& object) {
            CheckStrategy(row.strategy, file, object + ".strategy");
          }),
      // Optional groups.
      OptionalGroupField("perception", &E::perception, PerceptionTable()),
      OptionalGroupField("replay", &E::replay, ReplayTable()),
  };
  return table;
}

/// The order of the content-hash stream (docs/dataset.md), frozen with
/// kHashDomain: it predates the table and differs from the file order in
/// where scene_json and the images go. New fields go at the end of both.
const std::vector<std::string>& EpisodeHashOrder() {
  static const std::vector<std::string> order = {
      "index",           "seed",        "scene_json", "K",          "X_BC",
      "items",           "walls",       "gcu",        "rejections", "rgb",
      "depth",           "mask",        "strategy",   "trajectory", "critical_step",
      "production_cost", "affordances", "perception", "replay"};
  return order;
}

}  // namespace

void WriteStored(const Node& group, const StoredEpisode& s) {
  WriteFields(EpisodeTable(), s, group);
}

StoredEpisode ReadStored(const std::string& file, const Node& group,
                         const std::vector<std::string>& only) {
  ReadContext context;
  context.file = file;
  context.only = only;
  StoredEpisode s;
  ReadFields(EpisodeTable(), &s, group, &context);
  return s;
}

std::string HashStored(const StoredEpisode& s) {
  Hasher h;
  h.String(kHashDomain);
  HashFieldsInOrder(EpisodeTable(), EpisodeHashOrder(), s, &h);
  return h.Hex();
}

CompoundType AffordanceCompoundType() { return CompoundTypeOf(AffordanceColumns()); }

}  // namespace stowsim::io::internal
