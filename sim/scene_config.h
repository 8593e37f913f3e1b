#pragma once
/// @file The scene-family configuration (scenes/*.yaml), validated completely on load.
///
/// Lengths in metres, angles in degrees where the field name says `_deg`,
/// masses in kg. Ranges are [min, max] and each draw is uniform in the range.
/// Relative paths (meshes, pod description) are resolved against the config
/// file's directory first, then against the stowsim source root.

#include <map>
#include <string>
#include <utility>
#include <vector>

#include "core/camera.h"
#include "core/enum_names.h"
#include "core/option_checks.h"
#include "core/share_dir.h"
#include "sim/depth_noise.h"
#include "sim/pod.h"

namespace stowsim::sim {

using Range = std::pair<double, double>;

/// How an item family may be spawned.
enum class Orientation { kUpright, kLying, kAny };
/// Their names (a family's `orientation`): Name(o), Parse<Orientation> (core/enum_names.h).
inline constexpr EnumName<Orientation> kOrientationNames[] = {
    {Orientation::kUpright, "upright"}, {Orientation::kLying, "lying"}, {Orientation::kAny, "any"}};
constexpr const auto& EnumNames(Orientation) { return kOrientationNames; }

/// One kind of item: a mesh fitted to the unit box, scaled per axis by sizes
/// drawn from the ranges (item frame, before the spawn orientation is applied).
struct ItemFamily {
  std::string name;
  std::string mesh_path;  ///< resolved, existing file
  double weight = 1.0;    ///< relative frequency
  Range size_x, size_y, size_z;
  Orientation orientation = Orientation::kUpright;
  double yaw_deg = 15.0;      ///< yaw drawn in [-yaw_deg, yaw_deg]
  bool quarter_turns = true;  ///< also turn by 90 deg about z half of the time
  /// Chance that an item is spawned leaning: tilted sideways (about the
  /// insertion axis x) by an angle drawn from lean_deg, to either side, so that
  /// the settle lets it come to rest against a neighbour or a wall.
  double lean_fraction = 0.0;
  Range lean_deg{10.0, 25.0};
  Range mass{0.05, 1.5};
  Range friction{0.4, 0.9};
};

struct SceneConfig {
  std::string file;  ///< where it was loaded from
  std::string name;

  // Pod: interior sizes (metres). Thickness and lip come from the URDF.
  std::string pod_description;  ///< resolved path of pod.urdf
  PodDescription pod;           ///< what that file says (read at load time)
  Range width, height, depth;

  // Fabric walls (left, right, back, top; compliant-wall model, sim/internal/settle.h).
  int wall_nodes = 7;                 ///< mesh nodes along each side of a wall
  double wall_stiffness = 250.0;      ///< N/m: outward deflection = force / stiffness
  double wall_spread = 0.04;          ///< m: how far a point load spreads over the fabric
  double wall_max_deflection = 0.05;  ///< m: cap on the contact-driven deflection
  int wall_response_rounds = 2;       ///< settle, deflect, settle again: this many times
  Range wall_bulge{0.0, 0.01};        ///< amplitude of the worn-fabric bulge (m); + outward
  double wall_inward_fraction = 0.3;  ///< probability a bulge points into the bin

  // Items.
  std::pair<int, int> count{4, 10};
  std::vector<ItemFamily> families;
  std::string packing = "random";  ///< "random" or "dense"
  Range gcu{0.0, 1.0};             ///< scenes outside are rejected and resampled
  /// Dense packing only: gaps kept free of items through the whole depth, from
  /// the floor up to a height, at a random lateral position (one flush with a
  /// side wall is a free corner): how many, how wide and how high (m).
  std::pair<int, int> gap_count{0, 0};
  Range gap_width{0.03, 0.05};
  Range gap_height{0.12, 0.17};
  double gap_wall_fraction = 0.4;  ///< share of the gaps flush with a side wall
  double gap_probability = 1.0;    ///< chance that a scene has its gaps at all

  // Settling.
  double timestep = 1.0 / 240.0;
  int max_steps = 720;
  double rest_linear = 0.01;   ///< m/s, mean over a window
  double rest_angular = 0.15;  ///< rad/s, mean over a window
  int rest_steps = 24;         ///< window length in steps
  int max_attempts = 30;       ///< resampling budget per scene
  double max_penetration = 0.002;

  // Camera and light.
  CameraIntrinsics intrinsics;
  std::array<double, 3> eye{-0.34, 0.0, 0.21};
  std::array<double, 3> target{0.15, 0.0, 0.10};
  double jitter_position = 0.0;  ///< m, per axis, uniform
  double jitter_rotation_deg = 0.0;
  Range light_intensity{0.7, 1.0};
  Range light_ambient{0.2, 0.3};
  double light_jitter_deg = 25.0;

  DepthNoiseConfig depth_noise;

  /// The family's calibration of the production policy: `policy:` fields that
  /// override generator::PolicyOptions (kPolicyFields names them; the
  /// generator checks their values).
  std::map<std::string, double> policy;
};

/// The `policy:` fields a scene family may set.
extern const char* const kPolicyFields[15];

/// The rules the values of `config` break, fields named as in the YAML file
/// ("walls.nodes = 100, must be in [4, 64]", "items.families[2].lean_deg =
/// [10, 50], must lie within [0, 45]"); none for a valid config. The loader
/// runs it on what it parsed.
OptionChecks CheckSceneConfig(const SceneConfig& config);

/// Loads and validates a scene family: parses the file (types, required and
/// unknown fields, names, paths), then CheckSceneConfig. Throws InputError
/// naming the file, the field, its value and the rule for the first bad field;
/// nothing is simulated before the whole file has been checked. The pod URDF
/// and every item mesh are read (and cached) while parsing, so a bad asset
/// fails before any work starts.
SceneConfig LoadSceneConfig(const std::string& path);
/// Same, from YAML text (tests); `file` names it in messages and relative paths
/// resolve against `base_dir`.
SceneConfig ParseSceneConfig(const std::string& text, const std::string& file,
                             const std::string& base_dir);

}  // namespace stowsim::sim
