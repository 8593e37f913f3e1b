# Physics replay of blade insertions (validator/replay.h, docs/replay.md).
# SI units: metres, seconds, newtons, kilograms; angles in degrees where the
# name ends in _deg. Every field is optional (the values here are the defaults);
# unknown keys are refused.

timestep: 0.0041666666666666667   # s, fixed 240 Hz

blade:                     # a dynamic plate driven by a force-limited PD controller
  mass: 0.5                # kg
  max_force: 30            # N: the robot's force limit (PD force is clamped to it)
  max_torque: 2            # N m
  bandwidth: 40            # rad/s: PD natural frequency, critically damped
  approach_speed: 0.3      # m/s
  extend_speed: 0.3        # m/s
  seek_speed: 0.05         # m/s: force seeking past the stored pose (WallSeek, LipSeek, FollowWall)
  push_speed: 0.15         # m/s: ItemPush, and the seeks up to their stored pose
  angular_speed: 1.0       # rad/s
  approach_standoff: 0.03  # m: the blade starts this far in front of the Approach pose
  position_tolerance: 0.004  # m: a primitive has arrived within this
  stall_time: 0.3          # s: extra time a primitive gets before it counts as blocked
  presettle_time: 0.2      # s: items relax with the blade outside at least this long (item motion is measured from there) ...
  presettle_max_time: 1.0  # s: ... and at most this long, until at rest:
  rest_speed: 0.01         # m/s: every item's fastest point slower than this on average (the settling criterion, scenes' rest_linear) ...
  rest_time: 0.2           # s: ... for this long
  settle_time: 0.25        # s: items settle after the last primitive

seek:                      # force seeking, as the production robot does
  wall_force: 3            # N: WallSeek / FollowWall stop at this force against the motion
  lip_force: 4             # N: LipSeek stops at this force
  overtravel: 0.03         # m: how far past its stored pose a seek may go
  follow_force: 3          # N: the found side wall is then followed pressing it this hard
  extend_stop_force: 6     # N: a force-feedback ExtendBlade (Wall, after the wall is found) stops at this resisting force (below the 7.5 N that bulges the back wall 30 mm through items)

walls:                     # fabric walls as the blade meets them
  stiffness: 1500          # N/m: blade-edge load per metre of wall deflection
  item_stiffness: 250      # N/m: extra load from items per metre (scenes' walls.stiffness)

thresholds:                # failure rules (first failure in time wins), each the same limit for
                           # every strategy; what it protects and why this value: docs/replay.md
  reach_tolerance: 0.01    # m, reach: commanded extension (and mean item depth) missed by more fails (not Wall's force-limited extension)
  back_push_through: 0.012 # m, fabric tear: back wall pressed by the blade edge this far (18 N at walls.stiffness)
  lateral_deflection: 0.01  # m, fabric tear: side/top wall pressed by the blade edge this far (15 N; seeks press 2 mm)
  item_back_push_through: 0.03   # m, the bin behind: back-wall bulge (load / walls.item_stiffness, 7.5 N) from items the blade pushes
  item_lateral_deflection: 0.02  # m, the bin beside: the same for the side and top walls (5 N)
  item_damage_force: 50    # N, item damage: blade-on-item contact force (20 ms mean)
  ejected_margin: 0.01     # m, item ejected: an item centre this far outside the pod
  topple_deg: 45           # deg: item tilt counted as toppled (reported, not a failure)
