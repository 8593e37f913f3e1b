#include "validator/replay.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include "core/errors.h"
#include "validator/internal/replay_world.h"

namespace stowsim::validator {
namespace {

using Eigen::Isometry3d;
using Eigen::Vector3d;

bool IsSeek(Primitive p) {
  return p == Primitive::kWallSeek || p == Primitive::kLipSeek || p == Primitive::kFollowWall;
}

/// The plate box's centre pose for a placement: the full-length plate slides
/// along the blade x so that its tip sits at x = b of the root frame.
Isometry3d BodyPose(const BladePlacement& p, double length) {
  return p.X_BP * Eigen::Translation3d(p.extension - length / 2, 0, 0);
}
BladePlacement PlacementFromBody(const Isometry3d& X_BBody, double extension, double length) {
  BladePlacement p;
  p.X_BP = X_BBody * Eigen::Translation3d(-(extension - length / 2), 0, 0);
  p.extension = extension;
  return p;
}

/// Rotation vector (axis * angle) of R.
Vector3d RotationVector(const Eigen::Matrix3d& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.axis() * aa.angle();
}

Vector3d Clamp(const Vector3d& v, double max_norm) {
  const double n = v.norm();
  return n > max_norm ? Vector3d(v * (max_norm / n)) : v;
}

/// A velocity-limited reference from one placement to another: a trapezoidal
/// profile s(t) with a fixed ramp, shared by root translation, tip
/// translation, rotation (slerp) and extension.
class Reference {
 public:
  Reference(const BladePlacement& from, const BladePlacement& to, double speed,
            double angular_speed, double length)
      : from_(from), to_(to), q0_(from.X_BP.rotation()), q1_(to.X_BP.rotation()) {
    const Vector3d root = to.X_BP.translation() - from.X_BP.translation();
    const Vector3d tip = BodyPose(to, length) * Vector3d(length / 2, 0, 0) -
                         BodyPose(from, length) * Vector3d(length / 2, 0, 0);
    const double d = std::max(root.norm(), tip.norm());
    const double angle = q0_.angularDistance(q1_);
    const double cruise = std::max(d / speed, angle / angular_speed);
    duration_ = std::max(cruise + kRamp, 2 * kRamp);
  }
  double duration() const { return duration_; }

  BladePlacement At(double t) const {
    const double s = Profile(t);
    BladePlacement p;
    p.X_BP = Isometry3d::Identity();
    p.X_BP.linear() = q0_.slerp(s, q1_).toRotationMatrix();
    p.X_BP.translation() = (1 - s) * from_.X_BP.translation() + s * to_.X_BP.translation();
    p.extension = (1 - s) * from_.extension + s * to_.extension;
    return p;
  }

 private:
  static constexpr double kRamp = 0.1;  // s: acceleration and deceleration phases
  double Profile(double t) const {
    if (t <= 0) return 0;
    if (t >= duration_) return 1;
    const double T = duration_, r = 1 / (T - kRamp);
    if (t < kRamp) return r * t * t / (2 * kRamp);
    if (t > T - kRamp) return 1 - r * (T - t) * (T - t) / (2 * kRamp);
    return r * (kRamp / 2 + (t - kRamp));
  }
  BladePlacement from_, to_;
  Eigen::Quaterniond q0_, q1_;
  double duration_ = 0;
};

/// The rigid frame edge at the opening that the fabric of the side and top
/// walls is mounted on (m, in front of x = 0): a blade just in front of the
/// opening that moves sideways meets the wall's rim there.
constexpr double kRimDepth = 0.02;

/// A fabric wall as the blade meets it: its settled surface as the nominal
/// plane plus a normal displacement field on the n x n grid.
struct FabricWall {
  WallFace face;
  Vector3d c00, du, dv, n;
  int nodes = 0;
  std::vector<double> disp;  // (j * nodes + i)
  double rim = 0;            // m: the surface goes on this far in front of x = 0 (its edge)

  /// Penetration (m) of p beyond the settled surface; -inf when p is not over
  /// the face or its rim.
  double Penetration(Vector3d p) const {
    if (p.x() < 0 && p.x() >= -rim) p.x() = 0;  // on the rim: the wall's front edge
    const Vector3d q = p - c00;
    const double u = q.dot(du) / du.squaredNorm(), v = q.dot(dv) / dv.squaredNorm();
    if (u < 0 || u > 1 || v < 0 || v > 1) return -std::numeric_limits<double>::infinity();
    const double fu = u * (nodes - 1), fv = v * (nodes - 1);
    const int i = std::min(static_cast<int>(fu), nodes - 2);
    const int j = std::min(static_cast<int>(fv), nodes - 2);
    const double a = fu - i, b = fv - j;
    const double d =
        (1 - a) * (1 - b) * disp[j * nodes + i] + a * (1 - b) * disp[j * nodes + i + 1] +
        (1 - a) * b * disp[(j + 1) * nodes + i] + a * b * disp[(j + 1) * nodes + i + 1];
    return q.dot(n) - d;
  }
};

std::vector<FabricWall> FabricWalls(const sim::Scene& scene) {
  std::vector<FabricWall> walls;
  for (int f = 0; f < kNumWallFaces; ++f) {
    const auto face = static_cast<WallFace>(f);
    if (face == WallFace::kBottom) continue;  // the shelf is rigid (a Bullet box)
    const TriangleMesh& settled = scene.walls[f];
    FabricWall w;
    w.face = face;
    w.rim = face == WallFace::kBack ? 0.0 : kRimDepth;
    w.nodes = static_cast<int>(std::lround(std::sqrt(settled.vertices.size())));
    if (w.nodes < 2 || static_cast<size_t>(w.nodes * w.nodes) != settled.vertices.size()) continue;
    const TriangleMesh nominal = scene.pod.NominalWall(face, w.nodes);
    w.n = PodGeometry::OutwardNormal(face);
    w.c00 = nominal.vertices.front();
    w.du = nominal.vertices[w.nodes - 1] - w.c00;
    w.dv = nominal.vertices[(w.nodes - 1) * w.nodes] - w.c00;
    for (size_t k = 0; k < settled.vertices.size(); ++k)
      w.disp.push_back((settled.vertices[k] - nominal.vertices[k]).dot(w.n));
    walls.push_back(std::move(w));
  }
  return walls;
}

/// Points on both faces of the full-length plate, in the body frame.
std::vector<Vector3d> PlateSamples(const BladeSpec& blade) {
  std::vector<Vector3d> samples;
  const double L = blade.max_extension;
  const int nx = std::max(2, static_cast<int>(std::ceil(L / 0.01)) + 1);
  for (int i = 0; i < nx; ++i) {
    const double x = -L / 2 + L * i / (nx - 1);
    for (const double z : {-blade.height / 2, 0.0, blade.height / 2})
      for (const double y : {-blade.thickness / 2, blade.thickness / 2})
        samples.emplace_back(x, y, z);
  }
  return samples;
}

struct Event {
  ReplayVerdict verdict = ReplayVerdict::kSuccess;
  double time = std::numeric_limits<double>::infinity();
  int step = -1;
  std::string detail;
};

std::string Fmt(const char* format, double a, double b = 0, double c = 0) {
  char buf[256];
  std::snprintf(buf, sizeof buf, format, a, b, c);
  return buf;
}

}  // namespace

const char* VerdictName(ReplayVerdict v) {
  switch (v) {
    case ReplayVerdict::kSuccess:
      return "success";
    case ReplayVerdict::kBlocked:
      return "blocked";
    case ReplayVerdict::kBackWallPushThrough:
      return "back-wall push-through";
    case ReplayVerdict::kLateralWallCollision:
      return "lateral wall collision";
    case ReplayVerdict::kItemDamageForce:
      return "item damage force";
    case ReplayVerdict::kItemEjected:
      return "item ejected";
    case ReplayVerdict::kInsufficientReach:
      return "insufficient reach";
  }
  return "?";
}

ReplayResult Replay(const sim::Scene& scene, const BladeSpec& blade,
                    const std::vector<TrajectoryStep>& trajectory, const ReplayConfig& cfg,
                    const std::string& context, const ReplayOptions& options) {
  if (const std::string error = ValidateReplayConfig(cfg); !error.empty()) {
    throw std::invalid_argument("ReplayConfig: " + error);
  }
  if (trajectory.empty()) {
    ThrowInputError(context, "trajectory", "(empty)", "must hold at least one step");
  }
  for (size_t i = 0; i < trajectory.size(); ++i) {
    CheckPlacement(trajectory[i].placement, context + " trajectory[" + std::to_string(i) + "]");
  }
  const PodGeometry& pod = scene.pod;
  const double L = blade.max_extension, dt = cfg.timestep;
  const int n_items = static_cast<int>(scene.items.size());
  ReplayResult r;
  r.items.resize(n_items);
  r.commanded_extension = trajectory.back().placement.extension;

  // A root far outside the region in front of and inside the pod is out of
  // the robot's workspace: a failure, not something to simulate for minutes.
  for (size_t i = 0; i < trajectory.size(); ++i) {
    const Vector3d p = trajectory[i].placement.X_BP.translation();
    const bool inside = p.x() >= -0.5 && p.x() <= pod.depth + 0.1 &&
                        std::abs(p.y()) <= pod.width / 2 + 0.2 && p.z() >= -0.1 &&
                        p.z() <= pod.height + 0.2;
    const double b = trajectory[i].placement.extension;
    if (b > L + 1e-9) {
      r.verdict = ReplayVerdict::kInsufficientReach;
      r.failed_step = static_cast<int>(i);
      r.detail =
          "step " + std::to_string(i) + " (" + PrimitiveName(trajectory[i].primitive) +
          "): " + Fmt("extension %.1f cm exceeds the blade's stroke %.1f cm", 100 * b, 100 * L);
      return r;
    }
    if (!inside) {
      r.verdict = ReplayVerdict::kInsufficientReach;
      r.failed_step = static_cast<int>(i);
      r.detail = "step " + std::to_string(i) + " (" + PrimitiveName(trajectory[i].primitive) +
                 "): " +
                 Fmt("blade root (%.3f, %.3f, %.3f) m is outside the workspace in front of the pod",
                     p.x(), p.y(), p.z());
      return r;
    }
  }

  BladePlacement held = trajectory.front().placement;
  held.X_BP.translation().x() -= cfg.approach_standoff;
  internal::ReplayWorld world(scene, blade, cfg.blade_mass, BodyPose(held, L));
  const std::vector<FabricWall> walls = FabricWalls(scene);
  const std::vector<Vector3d> samples = PlateSamples(blade);
  std::vector<Isometry3d> start_pose(n_items);
  double mean_item_x = 0;
  for (int i = 0; i < n_items; ++i) {
    start_pose[i] = scene.items[i].X_BI;
    mean_item_x += start_pose[i].translation().x() / n_items;
  }

  Event first;
  const auto report = [&](ReplayVerdict v, double time, int step, const std::string& detail) {
    if (time < first.time) first = {v, time, step, detail};
  };
  const double wn = cfg.blade_bandwidth, m = world.blade_mass();
  const double ema_rate = std::min(1.0, dt / 0.05);
  std::array<double, 5> load_ema{}, load_base{};
  bool baseline_set = false;
  // Blade-on-item forces averaged over ~20 ms: single-step impulse spikes of
  // rigid contact are not forces an item feels.
  const double item_rate = std::min(1.0, dt / 0.02);
  std::vector<double> item_force(n_items, 0.0);
  Vector3d blade_force = Vector3d::Zero();
  bool saturated = false;  // the PD force hit the robot's limit in the last step
  double time = 0;
  int current_step = 0;
  BladePlacement frame_ref = held;

  const auto emit_frame = [&] {
    if (!options.on_frame) return;
    ReplayFrame f;
    f.time = time;
    f.step = current_step;
    f.blade = PlacementFromBody(world.BladePose(), frame_ref.extension, L);
    for (int i = 0; i < n_items; ++i) f.X_BI.push_back(world.ItemPose(i));
    options.on_frame(f);
  };

  // One physics step tracking reference `now` (moving toward `next`); returns
  // the external force on the blade (contacts plus fabric walls).
  const auto step_once = [&](const BladePlacement& now, const BladePlacement& next) {
    const Isometry3d X = world.BladePose();
    const Isometry3d Xr = BodyPose(now, L), Xr2 = BodyPose(next, L);
    const Vector3d v_ref = (Xr2.translation() - Xr.translation()) / dt;
    const Vector3d w_ref = RotationVector(Xr2.rotation() * Xr.rotation().transpose()) / dt;
    const Vector3d e_p = Xr.translation() - X.translation();
    const Vector3d e_r = RotationVector(Xr.rotation() * X.rotation().transpose());
    const Vector3d demand = m * (wn * wn * e_p + 2 * wn * (v_ref - world.BladeVelocity()));
    saturated = demand.norm() >= cfg.blade_max_force;
    const Vector3d force = Clamp(demand, cfg.blade_max_force);
    const Vector3d torque = Clamp(
        world.BladeInertia() * (wn * wn * e_r + 2 * wn * (w_ref - world.BladeAngularVelocity())),
        cfg.blade_max_torque);

    // Fabric walls: a spring on the deepest penetration of the plate beyond
    // the settled surface, at the penetration-weighted centroid.
    Vector3d wall_force = Vector3d::Zero(), wall_torque = Vector3d::Zero();
    std::array<double, 5> pen{};
    for (const FabricWall& w : walls) {
      double deepest = 0, weight = 0;
      Vector3d centroid = Vector3d::Zero();
      for (const Vector3d& s_body : samples) {
        const Vector3d s = X * s_body;
        const double p = w.Penetration(s);
        if (!(p > 0)) continue;
        deepest = std::max(deepest, p);
        centroid += p * s;
        weight += p;
      }
      if (weight <= 0) continue;
      centroid /= weight;
      pen[static_cast<int>(w.face)] = deepest;
      const Vector3d f = -w.n * (cfg.wall_stiffness * deepest);
      wall_force += f;
      wall_torque += (centroid - X.translation()).cross(f);
    }
    world.ApplyToBlade(force + wall_force, torque + wall_torque);
    const internal::StepContacts c = world.Step(dt);
    time += dt;
    ++r.steps;

    const Vector3d external = c.blade_force + wall_force;
    blade_force += item_rate * (external - blade_force);
    r.max_blade_force = std::max(r.max_blade_force, blade_force.norm());
    double pushing = 0;  // N: the blade's (20 ms mean) force on all items
    for (int i = 0; i < n_items; ++i) {
      ItemReplay& item = r.items[i];
      item_force[i] += item_rate * (c.blade_on_item[i] - item_force[i]);
      item.max_blade_force = std::max(item.max_blade_force, item_force[i]);
      pushing += item_force[i];
      if (item_force[i] > cfg.item_damage_force) {
        report(
            ReplayVerdict::kItemDamageForce, time, current_step,
            "item " + std::to_string(i) + " (" + scene.items[i].family + ")" +
                Fmt(": blade contact force %.1f N > %.1f N", item_force[i], cfg.item_damage_force));
      }
    }
    for (const FabricWall& w : walls) {
      const int f = static_cast<int>(w.face);
      // Items pressed harder onto the wall than at rest bulge it further.
      // (The baseline is the mean load at the end of the presettle.)
      load_ema[f] = r.steps == 1 ? c.item_on_wall[f]
                                 : load_ema[f] + ema_rate * (c.item_on_wall[f] - load_ema[f]);
      // Quasi-static: the extra load cannot exceed what the blade presses on
      // the items with (this also keeps contact jitter at rest out of it).
      const double extra = baseline_set ? std::max(0.0, load_ema[f] - load_base[f]) : 0.0;
      const double by_items = std::min(extra, pushing) / cfg.wall_item_stiffness;
      r.max_wall_deflection[f] = std::max(r.max_wall_deflection[f], std::max(pen[f], by_items));
      const bool back = w.face == WallFace::kBack;
      const double limit = back ? cfg.back_push_through : cfg.lateral_deflection;
      const double item_limit = back ? cfg.item_back_push_through : cfg.item_lateral_deflection;
      if (pen[f] > limit || by_items > item_limit) {
        (back ? r.back_push_through : r.lateral_push_through) = true;
        const bool blade_did = pen[f] > limit;
        report(back ? ReplayVerdict::kBackWallPushThrough : ReplayVerdict::kLateralWallCollision,
               time, current_step,
               std::string(WallFaceName(w.face)) +
                   Fmt(" wall deflected %.1f mm > %.1f mm", 1000 * (blade_did ? pen[f] : by_items),
                       1000 * (blade_did ? limit : item_limit)) +
                   (blade_did ? " by the blade" : " by items the blade pushed"));
      }
    }
    if (options.on_frame && r.steps % std::max(1, options.frame_every) == 0) emit_frame();
    return external;
  };

  // The items relax in this world with the blade still outside until they are
  // at rest, at least presettle_time and at most presettle_max_time; item
  // motion is measured from here, the wall-load baseline is taken here.
  {
    const int min_steps = std::max(12, static_cast<int>(std::lround(cfg.presettle_time / dt)));
    const int max_steps =
        std::max(min_steps, static_cast<int>(std::lround(cfg.presettle_max_time / dt)));
    const int rest_steps = std::max(1, static_cast<int>(std::lround(cfg.rest_time / dt)));
    // Speeds are means over windows of half the rest time (instantaneous
    // contact jitter averages out): an item whose fastest point moved less
    // than rest_speed * window in two windows running is at rest.
    const int window = std::max(1, rest_steps / 2);
    std::vector<int> still_windows(n_items, 0);
    std::vector<Isometry3d> window_start(n_items);
    for (int i = 0; i < n_items; ++i) window_start[i] = world.ItemPose(i);
    for (int k = 0; k < max_steps; ++k) {
      step_once(held, held);
      if ((k + 1) % window != 0) continue;
      bool all = true;
      for (int i = 0; i < n_items; ++i) {
        const Isometry3d X = world.ItemPose(i);
        const double moved =
            (X.translation() - window_start[i].translation()).norm() +
            Eigen::AngleAxisd(X.rotation() * window_start[i].rotation().transpose()).angle() *
                world.ItemRadius(i);
        window_start[i] = X;
        still_windows[i] = moved < cfg.rest_speed * window * dt ? still_windows[i] + 1 : 0;
        all = all && still_windows[i] >= 2;
      }
      if (k + 1 >= min_steps && all) break;
    }
    r.presettle_time = time;
    // The settled scene is at rest (the generator's criterion): motion left
    // now, in a fresh world without warm-started contacts, is numerical
    // creep. Every item is held until the blade, or an item it moves,
    // touches it.
    world.FreezeItems();
  }
  for (int i = 0; i < n_items; ++i) start_pose[i] = world.ItemPose(i);
  load_base = load_ema;
  baseline_set = true;

  // Force feedback (DESIGN.md §4: everything after the critical pose). Once a
  // WallSeek or FollowWall has found the side wall by force, the blade's
  // coordinate toward that wall is force-controlled for the rest of the
  // trajectory: an admittance law moves the reference so that the (20 ms
  // mean) push-back along `wall_dir` stays at follow_force, whatever lateral
  // position the later steps were stored with. So the blade follows the
  // fabric's settled shape instead of being driven into it.
  bool wall_contact = false;
  Vector3d wall_dir = Vector3d::Zero();
  double wall_lateral = 0;  // m: the contact's coordinate along wall_dir
  double wall_bias = 0;     // m: the admittance law's offset from it
  const double admittance = cfg.seek_speed / cfg.wall_seek_force;  // m/s per N of error
  const auto on_wall = [&](BladePlacement p) {
    if (!wall_contact) return p;
    const Vector3d t = p.X_BP.translation();
    p.X_BP.translation() = t + wall_dir * (wall_lateral + wall_bias - t.dot(wall_dir));
    return p;
  };
  const auto regulate = [&] {
    if (!wall_contact) return;
    const double push_back = -blade_force.dot(wall_dir);
    // Toward the wall at most at seek speed; away from it as fast as pushing.
    const double v =
        std::clamp(admittance * (cfg.follow_force - push_back), -cfg.push_speed, cfg.seek_speed);
    wall_bias = std::clamp(wall_bias + v * dt, -cfg.seek_overtravel, cfg.seek_overtravel);
  };

  double achieved = 0;
  bool have_extension_step = false;
  bool force_limited_extension = false;  // the last ExtendBlade ran under force feedback
  for (size_t i = 0; i < trajectory.size(); ++i) {
    current_step = static_cast<int>(i);
    const TrajectoryStep& step = trajectory[i];
    const bool seek = IsSeek(step.primitive);
    // An ExtendBlade after the wall was found goes as deep as the force allows.
    const bool force_feedback = wall_contact && step.primitive == Primitive::kExtendBlade;
    Vector3d dir = Vector3d::Zero();
    if (step.primitive == Primitive::kLipSeek) {
      dir = -Vector3d::UnitZ();
    } else if (seek) {
      dir = Vector3d(0, step.placement.X_BP.translation().y() >= 0 ? 1.0 : -1.0, 0);
    }
    // A lateral seek while the wall is held already ends at once: the wall is found.
    const bool lateral_seek = seek && step.primitive != Primitive::kLipSeek;
    if (lateral_seek && wall_contact) continue;
    double speed = cfg.extend_speed;
    switch (step.primitive) {
      case Primitive::kApproach:
        speed = cfg.approach_speed;
        break;
      case Primitive::kExtendBlade:
        speed = cfg.extend_speed;
        break;
      case Primitive::kWallSeek:
      case Primitive::kLipSeek:
      case Primitive::kFollowWall:
      case Primitive::kItemPush:
        speed = cfg.push_speed;
        break;
    }
    const double threshold =
        step.primitive == Primitive::kLipSeek ? cfg.lip_seek_force : cfg.wall_seek_force;
    // A seek moves to its stored placement (stopping early on contact), then
    // creeps on at seek speed for up to the overtravel until it feels the force.
    struct Phase {
      BladePlacement goal;
      double speed;
    };
    std::vector<Phase> phases = {{step.placement, speed}};
    if (seek && cfg.seek_overtravel > 0) {
      BladePlacement further = step.placement;
      further.X_BP.translation() += dir * cfg.seek_overtravel;
      phases.push_back({further, cfg.seek_speed});
    }
    bool blocked = false, contact = false;
    for (size_t ph = 0; ph < phases.size() && !blocked && !contact; ++ph) {
      // Under wall contact the goal keeps the wall coordinate (on_wall adds
      // the regulated offset at every step).
      const BladePlacement goal = on_wall(phases[ph].goal);
      const Reference ref(held, goal, phases[ph].speed, cfg.angular_speed, L);
      double stalled_for = 0;  // s at the force limit without moving
      for (double t = 0;; t += dt) {
        regulate();
        frame_ref = on_wall(ref.At(t));
        const Vector3d external = step_once(frame_ref, on_wall(ref.At(t + dt)));
        const bool stalled = saturated && world.BladeVelocity().norm() < 0.01;
        stalled_for = stalled ? stalled_for + dt : 0;
        if (seek && t > 2 * dt && -external.dot(dir) >= threshold) {
          held = PlacementFromBody(world.BladePose(), frame_ref.extension, L);
          contact = true;  // found the wall or lip by force
          break;
        }
        if (force_feedback && t > 2 * dt &&
            -blade_force.dot(frame_ref.X_BP.linear().col(0)) >= cfg.extend_stop_force) {
          held = PlacementFromBody(world.BladePose(), frame_ref.extension, L);
          break;  // the items resist: as deep as the force allows
        }
        const Isometry3d X_goal = BodyPose(on_wall(goal), L);
        const double miss = (world.BladePose().translation() - X_goal.translation()).norm();
        if (stalled_for >= cfg.stall_time) {
          held = PlacementFromBody(world.BladePose(), frame_ref.extension, L);
          if (force_feedback) break;  // as deep as the force allows: reach decides
          blocked = true;
          report(ReplayVerdict::kBlocked, time, current_step,
                 std::string(PrimitiveName(step.primitive)) +
                     Fmt(" stalled at the force limit (%.1f N on the blade), %.1f cm short of "
                         "its target",
                         external.norm(), 100 * miss));
          break;
        }
        if (t + dt < ref.duration()) continue;
        const Isometry3d X = world.BladePose();
        const double turn = Eigen::AngleAxisd(X.rotation() * X_goal.rotation().transpose()).angle();
        if (miss <= cfg.position_tolerance && turn <= 0.03) {
          held = goal;
          break;
        }
        if (t + dt >= ref.duration() + cfg.stall_time) {
          // Soft resistance (fabric, light items) leaves a small residual: done.
          held = PlacementFromBody(world.BladePose(), frame_ref.extension, L);
          if (miss <= cfg.reach_tolerance || force_feedback) break;
          blocked = true;
          report(ReplayVerdict::kBlocked, time, current_step,
                 std::string(PrimitiveName(step.primitive)) +
                     Fmt(" stopped %.1f cm short of its target with %.1f N on the blade",
                         100 * miss, external.norm()));
          break;
        }
      }
    }
    // After a lateral seek the wall coordinate is force-controlled, also when
    // the seek ran out of overtravel (the regulation keeps seeking then).
    if (lateral_seek && !wall_contact) {
      wall_contact = true;
      wall_dir = dir;
      wall_lateral = held.X_BP.translation().dot(wall_dir);
      wall_bias = 0;
    }
    if (step.primitive == Primitive::kExtendBlade || !have_extension_step) {
      // Extension reached: the actual tip along the commanded blade axis, from
      // the commanded root (for a seek or under wall contact, the root where
      // it stopped).
      const Vector3d tip = world.BladePose() * Vector3d(L / 2, 0, 0);
      const BladePlacement& cmd = seek || wall_contact ? held : step.placement;
      achieved = (tip - cmd.X_BP.translation()).dot(cmd.X_BP.linear().col(0));
      r.commanded_extension = step.placement.extension;
      have_extension_step = step.primitive == Primitive::kExtendBlade;
      force_limited_extension = force_feedback;
    }
    if (blocked) break;
  }

  // Hold the last pose (still pressing the wall when in contact) while the
  // items settle, then measure.
  const int settle_steps = static_cast<int>(std::lround(cfg.settle_time / dt));
  for (int k = 0; k < settle_steps; ++k) {
    regulate();
    frame_ref = on_wall(held);
    step_once(frame_ref, frame_ref);
  }
  emit_frame();

  const Isometry3d X_end = world.BladePose();
  const double tip_x = (X_end * Vector3d(L / 2, 0, 0)).x();
  r.achieved_extension = achieved;
  const double margin = cfg.ejected_margin;
  for (int i = 0; i < n_items; ++i) {
    const Isometry3d X = world.ItemPose(i);
    ItemReplay& item = r.items[i];
    item.displacement = (X.translation() - start_pose[i].translation()).norm();
    const Vector3d z0 = start_pose[i].linear().col(2), z1 = X.linear().col(2);
    item.tilt = std::acos(std::clamp(z0.dot(z1), -1.0, 1.0));
    item.toppled = item.tilt > cfg.topple_deg * M_PI / 180;
    const Vector3d p = X.translation();
    const bool outside = p.x() < -margin || p.x() > pod.depth + margin ||
                         std::abs(p.y()) > pod.width / 2 + margin || p.z() < -margin ||
                         p.z() > pod.height + margin;
    const Vector3d p0 = start_pose[i].translation();
    const bool was_outside = p0.x() < -margin;
    item.ejected = outside && !was_outside;
    r.items_ejected += item.ejected ? 1 : 0;
    r.items_toppled += item.toppled ? 1 : 0;
    r.max_item_displacement = std::max(r.max_item_displacement, item.displacement);
    r.max_item_tilt = std::max(r.max_item_tilt, item.tilt);
    if (item.ejected) {
      report(ReplayVerdict::kItemEjected, time, current_step,
             "item " + std::to_string(i) + " (" + scene.items[i].family + ")" +
                 Fmt(" pushed out of the pod to (%.3f, %.3f, %.3f) m", p.x(), p.y(), p.z()));
    }
  }
  // A force-limited extension (Wall, after the wall was found) goes as deep
  // as the force allows: its depth is reported, not judged, as the static
  // metric omits C_reach for Wall.
  r.reached_extension = achieved >= r.commanded_extension - cfg.reach_tolerance;
  if (!force_limited_extension) {
    if (!r.reached_extension) {
      report(ReplayVerdict::kInsufficientReach, time, current_step,
             Fmt("extension %.1f cm of the commanded %.1f cm", 100 * achieved,
                 100 * r.commanded_extension));
    } else if (n_items > 0 && tip_x < mean_item_x - cfg.reach_tolerance) {
      report(ReplayVerdict::kInsufficientReach, time, current_step,
             Fmt("blade tip at x = %.1f cm, short of the mean item depth %.1f cm", 100 * tip_x,
                 100 * mean_item_x));
    }
  }
  if (first.step >= 0) {
    r.verdict = first.verdict;
    r.failed_step = first.step;
    r.failure_time = first.time;
    r.detail = "step " + std::to_string(first.step) + " (" +
               PrimitiveName(trajectory[first.step].primitive) + "): " + first.detail;
  }
  return r;
}

std::string FormatReplayResult(const ReplayResult& r) {
  if (r.success()) {
    return Fmt("success: extension %.1f/%.1f cm, blade force %.1f N", 100 * r.achieved_extension,
               100 * r.commanded_extension, r.max_blade_force);
  }
  return std::string(VerdictName(r.verdict)) + " at " + r.detail;
}

}  // namespace stowsim::validator
