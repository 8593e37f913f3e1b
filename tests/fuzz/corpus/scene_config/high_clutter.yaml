# high_clutter: densely packed pods, GCU above 50 % (the paper's high-clutter split).
# Lengths in metres, angles in degrees (fields ending in _deg), masses in kg.
# Ranges are [min, max], drawn uniformly. Relative paths resolve against this
# file's directory first, then against the stowsim source root.
name: high_clutter

pod:
  description: assets/pod.urdf   # wall thickness and lip
  width: [0.24, 0.28]            # interior, y
  height: [0.22, 0.25]           # interior, z
  depth: [0.26, 0.29]            # interior, x (the insertion axis)

walls:                           # left, right, back, top: compliant fabric (README)
  nodes: 7                       # mesh nodes along each side of a wall (docs/generating.md "Wall mesh")
  stiffness: 250                 # N/m: contact force per metre of outward deflection
  spread: 0.04                   # m: how far a point load spreads over the fabric
  max_deflection: 0.05           # m
  response_rounds: 2             # settle, deflect, settle again
  bulge: [0.0, 0.012]            # worn-fabric bulge amplitude (m)
  inward_fraction: 0.3           # chance a bulge points into the bin

items:
  count: [26, 44]                # what the packer tries to fit; it stops when the pod is full
  packing: dense                 # lowest, deepest spot first: items packed like a stowed pod
  gcu: [0.5, 1.0]                # scenes below 50 % GCU are resampled
  # The room stowers leave between stacks: one gap in 61 % of pods (drawn once per pod, so
  # the GCU range does not favour the pods without one), kept free of items through the
  # whole depth up to a height; 25 % of gaps lie flush with a side wall (a free corner),
  # the rest between items (docs/generating.md, Calibration, data version 4).
  gaps: {count: [1, 1], probability: 0.61, width: [0.022, 0.032], height: [0.18, 0.21], wall_fraction: 0.25}
  # Sizes (m) of the goods a pod bin holds, item frame x = depth into the bin when
  # upright, y = width, z = height (docs/generating.md gives their sources).
  families:
    - {name: book,      mesh: assets/items/book.obj,     weight: 3, size: {x: [0.10, 0.18], y: [0.015, 0.04], z: [0.13, 0.20]}, orientation: any, yaw_deg: 2, quarter_turns: false, lean_fraction: 0.6, lean_deg: [12, 25]}
    - {name: slab,      mesh: assets/items/box.obj,      weight: 1, size: {x: [0.12, 0.19], y: [0.012, 0.02], z: [0.12, 0.19]}, orientation: upright, yaw_deg: 2, quarter_turns: false, lean_fraction: 0.6, lean_deg: [12, 25]}
    - {name: boxed,     mesh: assets/items/box.obj,      weight: 3, size: {x: [0.07, 0.15], y: [0.04, 0.08], z: [0.05, 0.12]}, orientation: any, yaw_deg: 2}
    - {name: mid_box,   mesh: assets/items/box.obj,      weight: 3, size: {x: [0.05, 0.09], y: [0.04, 0.08], z: [0.04, 0.08]}, orientation: any, yaw_deg: 3}
    - {name: small_box, mesh: assets/items/box.obj,      weight: 2, size: {x: [0.03, 0.06], y: [0.03, 0.06], z: [0.02, 0.05]}, orientation: any, yaw_deg: 5}
    - {name: polybag,   mesh: assets/items/polybag.obj,  weight: 2, size: {x: [0.10, 0.16], y: [0.08, 0.13], z: [0.02, 0.04]}, orientation: upright, yaw_deg: 3, mass: [0.05, 0.5]}
    - {name: pouch,     mesh: assets/items/pouch.obj,    weight: 1, size: {x: [0.07, 0.11], y: [0.05, 0.09], z: [0.02, 0.04]}, orientation: upright, yaw_deg: 5, mass: [0.05, 0.4]}
    - {name: bottle,    mesh: assets/items/bottle.obj,   weight: 1, size: {x: [0.04, 0.065], y: [0.04, 0.065], z: [0.10, 0.18]}, orientation: upright, yaw_deg: 5, lean_fraction: 0.2, lean_deg: [12, 20]}
    - {name: cylinder,  mesh: assets/items/cylinder.obj, weight: 1, size: {x: [0.04, 0.07], y: [0.04, 0.07], z: [0.05, 0.11]}, orientation: any, yaw_deg: 5}
    - {name: toy,       mesh: assets/items/rock.obj,     weight: 1, size: {x: [0.04, 0.07], y: [0.04, 0.07], z: [0.03, 0.06]}, orientation: upright, yaw_deg: 20}

settle:
  timestep: 0.0041666666666666667   # 240 Hz
  max_steps: 720
  max_attempts: 150              # about 7 of 8 packings fall below 50 % GCU (cheap: no physics)
  max_penetration: 0.002

camera:
  width: 640
  height: 480
  fx: 525
  fy: 525
  eye: [-0.34, 0.0, 0.21]
  target: [0.15, 0.0, 0.10]

depth_noise:
  enabled: true

# The production policy's calibration for this family against the paper's 222 high-clutter
# cycles (generator/production_policy.h; docs/generating.md, Calibration, gives the measured
# table): in a packed pod production tries any gap a blade fits into, between items
# (Direct) or in a corner, before it falls back on Wall; it inserts in the middle of a gap,
# approaches a corner closely, and enters a wall line only a short way.
policy:
  direct_threshold_cm: 1.3
  direct_gap: 0.01
  direct_wall_clearance: 0.03
  direct_lean: 0.0075
  corner_threshold_cm: 0.8
  corner_approach: 0.02
  wall_threshold_cm: 0.2
  wall_backoff: 0.05
  wall_min_extension: 0.02
  wall_offset: 0.055
