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
  nodes: 13                      # mesh nodes along each side of a wall
  stiffness: 250                 # N/m: contact force per metre of outward deflection
  spread: 0.04                   # m: how far a point load spreads over the fabric
  max_deflection: 0.05           # m
  response_rounds: 2             # settle, deflect, settle again
  bulge: [0.0, 0.012]            # worn-fabric bulge amplitude (m)
  inward_fraction: 0.3           # chance a bulge points into the bin

items:
  count: [20, 40]
  packing: dense                 # lowest, deepest spot first: items packed like a stowed pod
  gcu: [0.5, 1.0]                # scenes below 50 % GCU are resampled
  families:                      # upright, depth-filling items side by side, small ones on top
    - {name: book,      mesh: assets/items/book.obj, weight: 3, size: {x: [0.16, 0.24], y: [0.03, 0.06], z: [0.16, 0.205]}, orientation: upright, yaw_deg: 2, quarter_turns: false}
    - {name: tall_box,  mesh: assets/items/box.obj,  weight: 3, size: {x: [0.14, 0.24], y: [0.05, 0.10], z: [0.14, 0.205]}, orientation: upright, yaw_deg: 2, quarter_turns: false}
    - {name: slab,      mesh: assets/items/box.obj,  weight: 2, size: {x: [0.18, 0.25], y: [0.02, 0.04], z: [0.15, 0.205]}, orientation: upright, yaw_deg: 2, quarter_turns: false}
    - {name: mid_box,   mesh: assets/items/box.obj,  weight: 3, size: {x: [0.07, 0.12], y: [0.06, 0.11], z: [0.08, 0.11]}, orientation: upright, yaw_deg: 2, quarter_turns: false}
    - {name: small_box, mesh: assets/items/box.obj,  weight: 2, size: {x: [0.05, 0.10], y: [0.05, 0.10], z: [0.03, 0.07]}, orientation: upright, yaw_deg: 5}
    - {name: polybag,   mesh: assets/items/polybag.obj, weight: 1, size: {x: [0.10, 0.16], y: [0.08, 0.14], z: [0.02, 0.04]}, orientation: upright, mass: [0.05, 0.5]}

settle:
  timestep: 0.0041666666666666667   # 240 Hz
  max_steps: 720
  max_attempts: 30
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
