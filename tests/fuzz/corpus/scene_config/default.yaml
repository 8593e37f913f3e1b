# The default scene family: a typical production pod, moderately cluttered.
# Lengths in metres, angles in degrees (fields ending in _deg), masses in kg.
# Ranges are [min, max], drawn uniformly. Relative paths resolve against this
# file's directory first, then against the stowsim source root.
name: default

pod:
  description: assets/pod.urdf   # wall thickness and lip
  width: [0.24, 0.28]            # interior, y
  height: [0.22, 0.27]           # interior, z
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
  count: [7, 15]
  packing: random
  families:
    - {name: box,      mesh: assets/items/box.obj,      weight: 3, size: {x: [0.05, 0.14], y: [0.05, 0.14], z: [0.04, 0.14]}, orientation: upright}
    - {name: flat_box, mesh: assets/items/box.obj,      weight: 1, size: {x: [0.08, 0.16], y: [0.08, 0.16], z: [0.02, 0.04]}, orientation: upright}
    - {name: book,     mesh: assets/items/book.obj,     weight: 2, size: {x: [0.10, 0.18], y: [0.02, 0.05], z: [0.13, 0.20]}, orientation: any}
    - {name: cylinder, mesh: assets/items/cylinder.obj, weight: 1, size: {x: [0.04, 0.08], y: [0.04, 0.08], z: [0.06, 0.14]}, orientation: upright}
    - {name: bottle,   mesh: assets/items/bottle.obj,   weight: 1, size: {x: [0.05, 0.07], y: [0.05, 0.07], z: [0.12, 0.18]}, orientation: upright}
    - {name: polybag,  mesh: assets/items/polybag.obj,  weight: 2, size: {x: [0.10, 0.18], y: [0.08, 0.16], z: [0.025, 0.05]}, orientation: upright, mass: [0.05, 0.5]}
    - {name: pouch,    mesh: assets/items/pouch.obj,    weight: 1, size: {x: [0.08, 0.14], y: [0.06, 0.12], z: [0.03, 0.06]}, orientation: upright, mass: [0.05, 0.4]}
    - {name: wedge,    mesh: assets/items/wedge.obj,    weight: 1, size: {x: [0.06, 0.12], y: [0.05, 0.10], z: [0.04, 0.08]}, orientation: upright}
    - {name: rock,     mesh: assets/items/rock.obj,     weight: 1, size: {x: [0.05, 0.10], y: [0.05, 0.10], z: [0.04, 0.08]}, orientation: upright}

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
