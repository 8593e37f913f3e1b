#!/usr/bin/env python3
"""Generates stowsim's data assets (standard library only, deterministic).

Run from the repository root:

    python3 tools/make_assets.py

Writes (same bytes every run):
  assets/items/*.obj   convex, closed, outward-wound item meshes fitted to the
                       unit box [-0.5, 0.5]^3, z up
  assets/blade.urdf    the stowing blade (prismatic extension along x)
  assets/pod.urdf      the nominal fabric pod in bin frame B
  assets/README.md     what each file is, triangle counts, how to add items

Every item mesh is produced the same way: sample points on the intended
surface, fit them to the unit box, round them to the 1e-6 grid the OBJ is
written on, and take their exact convex hull (integer arithmetic, so no
tolerance is involved). The hull's facets are triangulated from their corner
vertices only, so the written mesh IS its own convex hull: watertight,
counter-clockwise seen from outside, no T-junctions, no degenerate triangles.
tools/check_assets.py verifies the written files independently.
"""

import math
import os
import random
import sys

GENERATOR = "tools/make_assets.py"
GRID = 1000000  # OBJ coordinates are written with %.6f: one unit = 1e-6
HALF = GRID // 2
MAX_TRIANGLES = 600


# --------------------------------------------------------------------------
# Exact integer geometry
# --------------------------------------------------------------------------

def sub(a, b):
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def orient(a, b, c, d):
    """> 0 when d lies on the side of plane (a, b, c) its normal (b-a)x(c-a) points to."""
    return dot(cross(sub(b, a), sub(c, a)), sub(d, a))


def normalized_plane(a, b, c):
    """The plane through a, b, c (normal (b-a)x(c-a)) as a canonical integer tuple."""
    n = cross(sub(b, a), sub(c, a))
    g = math.gcd(math.gcd(abs(n[0]), abs(n[1])), abs(n[2]))
    n = (n[0] // g, n[1] // g, n[2] // g)
    return (n, dot(n, a))


def convex_hull_planes(points):
    """Facet planes (n, d) of the convex hull of integer points: n.x <= d inside.

    Incremental hull with exact arithmetic. Only strictly visible faces are
    replaced, which can leave coplanar triangles but never degenerate ones; the
    set of distinct triangle planes is exactly the set of facet planes.
    """
    pts = sorted(set(points))
    if len(pts) < 4:
        raise ValueError("need at least 4 points")
    # Initial tetrahedron.
    a = pts[0]
    b = next((p for p in pts if p != a), None)
    c = next((p for p in pts if any(cross(sub(b, a), sub(p, a)))), None)
    if c is None:
        raise ValueError("points are collinear")
    d = next((p for p in pts if orient(a, b, c, p) != 0), None)
    if d is None:
        raise ValueError("points are coplanar")
    if orient(a, b, c, d) > 0:
        b, c = c, b
    faces = {(a, b, c), (a, d, b), (b, d, c), (c, d, a)}  # all outward
    for p in pts:
        if p in (a, b, c, d):
            continue
        visible = [f for f in faces if orient(f[0], f[1], f[2], p) > 0]
        if not visible:
            continue
        vis_edges = set()
        for f in visible:
            vis_edges.update(((f[0], f[1]), (f[1], f[2]), (f[2], f[0])))
        for f in visible:
            faces.discard(f)
        for (u, v) in vis_edges:
            if (v, u) not in vis_edges:  # horizon edge
                faces.add((u, v, p))
    planes = set()
    for f in faces:
        planes.add(normalized_plane(*f))
    # Exact verification: every point on or behind every plane.
    for (n, dd) in planes:
        for p in pts:
            if dot(n, p) > dd:
                raise AssertionError("hull plane violated")
    return sorted(planes), pts


def polygon_corners(n, on_plane):
    """Strictly convex corners of coplanar points, counter-clockwise about n."""
    # Project by dropping the axis where |n| is largest; orientation sign follows n.
    k = max(range(3), key=lambda i: abs(n[i]))
    i, j = [(1, 2), (2, 0), (0, 1)][k]
    sign = 1 if n[k] > 0 else -1

    def ccw(o, p, q):
        return sign * ((p[i] - o[i]) * (q[j] - o[j]) - (p[j] - o[j]) * (q[i] - o[i]))

    ps = sorted(on_plane, key=lambda p: (p[i], p[j]))
    lower, upper = [], []
    for p in ps:
        while len(lower) >= 2 and ccw(lower[-2], lower[-1], p) <= 0:
            lower.pop()
        lower.append(p)
    for p in reversed(ps):
        while len(upper) >= 2 and ccw(upper[-2], upper[-1], p) <= 0:
            upper.pop()
        upper.append(p)
    hull = lower[:-1] + upper[:-1]  # counter-clockwise about n (ccw() carries n's sign)
    # Belt and braces: orient by the polygon's vector area.
    if len(hull) >= 3:
        area = (0, 0, 0)
        for t in range(1, len(hull) - 1):
            cr = cross(sub(hull[t], hull[0]), sub(hull[t + 1], hull[0]))
            area = (area[0] + cr[0], area[1] + cr[1], area[2] + cr[2])
        if dot(area, n) < 0:
            hull.reverse()
    return hull


def triangulate_polygon(poly):
    """Triangles of a strictly convex polygon: a zig-zag strip (better shaped than a fan)."""
    # Start with (0, 1, n-1), then cut alternately from the two ends of the
    # remaining chain 1..n-1; each triangle keeps the polygon's cyclic order (CCW).
    tris = []
    left, right = 1, len(poly) - 1
    tris.append((poly[0], poly[1], poly[right]))
    toggle = True
    while right - left > 1:
        if toggle:
            tris.append((poly[left], poly[left + 1], poly[right]))
            left += 1
        else:
            tris.append((poly[left], poly[right - 1], poly[right]))
            right -= 1
        toggle = not toggle
    return tris


def hull_mesh(points):
    """Exact convex hull of integer points as (vertices, triangles), CCW outside."""
    planes, pts = convex_hull_planes(points)
    triangles = []
    for (n, d) in planes:
        on_plane = [p for p in pts if dot(n, p) == d]
        poly = polygon_corners(n, on_plane)
        if len(poly) < 3:
            raise AssertionError("degenerate facet")
        triangles.extend(triangulate_polygon(poly))
    used = sorted({p for t in triangles for p in t}, key=lambda p: (p[2], p[1], p[0]))
    index = {p: k for k, p in enumerate(used)}
    faces = [(index[a], index[b], index[c]) for (a, b, c) in triangles]
    return used, faces


def fit_to_unit_box(points):
    """Maps float points onto the integer grid so their bbox is exactly [-HALF, HALF]^3."""
    lo = [min(p[k] for p in points) for k in range(3)]
    hi = [max(p[k] for p in points) for k in range(3)]
    out = []
    for p in points:
        q = []
        for k in range(3):
            t = (p[k] - lo[k]) / (hi[k] - lo[k])  # exactly 0 at lo, exactly 1 at hi
            q.append(int(round(t * GRID)) - HALF)
        out.append(tuple(q))
    return out


# --------------------------------------------------------------------------
# Item shapes (float sample points; any scale, the fit normalises)
# --------------------------------------------------------------------------

def deg(a):
    return math.radians(a)


def ring(r_x, r_y, z, segments, phase=0.0):
    return [(r_x * math.cos(2 * math.pi * k / segments + phase),
             r_y * math.sin(2 * math.pi * k / segments + phase), z) for k in range(segments)]


def spow(v, e):
    """Signed power, exact at 0 and +-1."""
    if v == 0.0:
        return 0.0
    return math.copysign(abs(v) ** e, v)


def clean_cos(a_deg):
    """cos of a multiple of 15 degrees with exact 0 and +-1 (keeps symmetry exact)."""
    a = a_deg % 360
    exact = {0: 1.0, 90: 0.0, 180: -1.0, 270: 0.0}
    return exact.get(a, math.cos(math.radians(a)))


def clean_sin(a_deg):
    return clean_cos(a_deg - 90)


def lathe(profile, segments):
    """Surface of revolution about z; profile is [(r, z)], r > 0."""
    pts = []
    for (r, z) in profile:
        for k in range(segments):
            a = 360.0 * k / segments
            pts.append((r * clean_cos(a), r * clean_sin(a), z))
    return pts


def shape_box():
    return [(x, y, z) for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)]


def shape_book():
    # Cross-section in x-y (x: cover width, y: thickness), extruded along z
    # (height). The spine (x = -0.5 side) is a shallow elliptic arc spanning the
    # whole thickness; the fore-edge (x = +0.5) is square.
    spine_depth = 0.06  # of the unit x extent
    section = [(0.5, -0.5), (0.5, 0.5)]
    arc = 8
    for k in range(arc + 1):
        a = 90.0 + 180.0 * k / arc  # 90 (y=+0.5) .. 270 (y=-0.5) through 180 (x min)
        section.append((-0.5 + spine_depth + spine_depth * clean_cos(a), 0.5 * clean_sin(a)))
    return [(x, y, z) for (x, y) in section for z in (-0.5, 0.5)]


def shape_cylinder():
    return lathe([(0.5, -0.5), (0.5, 0.5)], 20)


def shape_bottle():
    # Profile (r, z), before the unit-box fit: chamfered base, straight body, a
    # rounded shoulder turning into a cone (45 degrees here, steeper once scaled
    # to a real bottle's height/diameter), and a narrow flat top (the neck/cap, diameter 32 %
    # of the body). r(z) is concave, so the solid is convex; a true
    # constant-radius neck above the shoulder would not be.
    body_top = 0.58
    rho = 0.12
    profile = [(0.46, 0.0), (0.5, 0.03), (0.5, body_top)]
    for phi in (15.0, 30.0, 45.0):
        profile.append((0.5 - rho + rho * math.cos(deg(phi)), body_top + rho * math.sin(deg(phi))))
    r45, z45 = profile[-1]
    r_top = 0.16
    profile.append((r_top, z45 + (r45 - r_top)))  # slope dr/dz = -1
    return lathe(profile, 12)


def superellipsoid(e_lat, e_lon, n_lat, n_lon, a=1.0, b=1.0, c=1.0):
    """Parametric superellipsoid; convex for exponents in (0, 2]."""
    pts = [(0.0, 0.0, -c), (0.0, 0.0, c)]
    for i in range(1, n_lat):
        eta_deg = -90.0 + 180.0 * i / n_lat
        ce, se = clean_cos(eta_deg), clean_sin(eta_deg)
        for k in range(n_lon):
            om = 360.0 * k / n_lon
            co, so = clean_cos(om), clean_sin(om)
            pts.append((a * spow(ce, e_lat) * spow(co, e_lon),
                        b * spow(ce, e_lat) * spow(so, e_lon),
                        c * spow(se, e_lat)))
    return pts


def shape_polybag():
    # A rounded pillow: nearly rectangular footprint, softly rounded rim.
    return superellipsoid(e_lat=0.6, e_lon=0.45, n_lat=6, n_lon=12)


def shape_pouch():
    # Rounded wedge / teardrop pillow: a full, rounded bottom end at x = -0.5
    # tapering to a thin sealed edge at x = +0.5. Convex hull of a
    # superellipsoid (the full end) and a thin, slightly curved seal.
    pts = [(x - 0.18, y, z) for (x, y, z) in
           superellipsoid(e_lat=0.8, e_lon=0.8, n_lat=4, n_lon=12, a=0.32, b=0.5, c=0.5)]
    seal_half_width = 0.40
    seal_half_thickness = 0.04
    n = 5
    for k in range(-n, n + 1):
        y = seal_half_width * k / n
        x = 0.5 - 0.10 * (k / n) ** 4
        for z in (-seal_half_thickness, seal_half_thickness):
            pts.append((x, y, z))
    return pts


def shape_wedge():
    # Ramp: bottom face z = -0.5, vertical back face x = +0.5, slope from the
    # front-bottom edge (x = -0.5, z = -0.5) to the back-top edge; extruded along y.
    section = [(-0.5, -0.5), (0.5, -0.5), (0.5, 0.5)]
    return [(x, y, z) for (x, z) in section for y in (-0.5, 0.5)]


def shape_hex_prism():
    return lathe([(1.0, -1.0), (1.0, 1.0)], 6)


def shape_rock():
    rng = random.Random(1234)
    pts = []
    while len(pts) < 40:
        # Uniform direction by rejection, radius in [0.75, 1], mildly anisotropic.
        x, y, z = (2 * rng.random() - 1 for _ in range(3))
        r2 = x * x + y * y + z * z
        if r2 > 1.0 or r2 < 1e-4:
            continue
        s = (0.75 + 0.25 * rng.random()) / math.sqrt(r2)
        pts.append((1.0 * s * x, 0.85 * s * y, 0.7 * s * z))
    return pts


def shape_dome():
    pts = []
    segments = 20
    for lat in (0.0, 22.5, 45.0, 67.5):
        r = math.cos(deg(lat)) if lat else 1.0
        z = math.sin(deg(lat))
        for k in range(segments):
            a = 360.0 * k / segments
            pts.append((r * clean_cos(a), r * clean_sin(a), z))
    pts.append((0.0, 0.0, 1.0))
    return pts


# name, builder, what it models, True when every sample point must survive as a vertex
ITEMS = [
    ("box", shape_box, "Unit cube; scaled to cubes, flat boxes and long boxes", True),
    ("book", shape_book, "Book / slab: x cover width, y thickness, z height; "
     "spine at x = -0.5 a shallow rounded arc", True),
    ("cylinder", shape_cylinder, "Cylinder, 20 segments, axis z (cans, tubes)", True),
    ("bottle", shape_bottle, "Bottle, 12 segments, axis z: chamfered base, straight body, "
     "rounded shoulder into a cone taper, narrow flat top (convex stand-in for the neck)", True),
    ("polybag", shape_polybag, "Polybag: superellipsoid pillow (exponents 0.6 / 0.45, convex), "
     "flattened by its z size", True),
    ("pouch", shape_pouch, "Pouch / soft mailer: rounded wedge-teardrop pillow, full end at "
     "x = -0.5, thin sealed edge at x = +0.5", False),
    ("wedge", shape_wedge, "Wedge / ramp: triangular prism along y, bottom z = -0.5, "
     "vertical back x = +0.5", True),
    ("hex_prism", shape_hex_prism, "Hexagonal prism, axis z, corners at +-x "
     "(regular when size_y = 0.866 size_x)", True),
    ("rock", shape_rock, "Irregular convex polyhedron: hull of 40 points from random.Random(1234)",
     False),
    ("dome", shape_dome, "Dome: half-ellipsoid, flat bottom at z = -0.5, 20 segments", True),
]


def fmt(v):
    """Integer grid value as %.6f text (exact, no '-0.000000')."""
    s = "-" if v < 0 else ""
    v = abs(v)
    return "%s%d.%06d" % (s, v // GRID, v % GRID)


def obj_text(name, what, verts, faces):
    lines = [
        "# %s.obj -- generated by %s; do not edit (regenerate instead)." % (name, GENERATOR),
        "# %s" % what,
        "# Convex, closed, counter-clockwise seen from outside; fitted to the unit box",
        "# [-0.5, 0.5]^3, z up. %d vertices, %d triangles." % (len(verts), len(faces)),
    ]
    for p in verts:
        lines.append("v %s %s %s" % (fmt(p[0]), fmt(p[1]), fmt(p[2])))
    for (a, b, c) in faces:
        lines.append("f %d %d %d" % (a + 1, b + 1, c + 1))
    return "\n".join(lines) + "\n"


def build_item(name, builder, expect_all):
    grid_pts = fit_to_unit_box(builder())
    verts, faces = hull_mesh(grid_pts)
    if expect_all and len(verts) != len(set(grid_pts)):
        raise AssertionError("%s: %d of %d sample points are not hull vertices"
                             % (name, len(set(grid_pts)) - len(verts), len(set(grid_pts))))
    if len(faces) > MAX_TRIANGLES:
        raise AssertionError("%s: %d triangles > %d" % (name, len(faces), MAX_TRIANGLES))
    for k in range(3):
        if min(p[k] for p in verts) != -HALF or max(p[k] for p in verts) != HALF:
            raise AssertionError("%s: bbox not the unit box" % name)
    return verts, faces


# --------------------------------------------------------------------------
# URDFs
# --------------------------------------------------------------------------

def num(x):
    """Short, exact-enough decimal for URDF attributes."""
    s = "%.6f" % x
    s = s.rstrip("0").rstrip(".")
    return "0" if s in ("-0", "") else s


def sci(x):
    return "%.6e" % x


def blade_urdf():
    b, t, h, m = 0.30, 0.004, 0.08, 0.4
    ixx = m / 12.0 * (t * t + h * h)
    iyy = m / 12.0 * (b * b + h * h)
    izz = m / 12.0 * (b * b + t * t)
    box = '<box size="%s %s %s"/>' % ("%.2f" % b, "%.3f" % t, "%.2f" % h)
    return """<?xml version="1.0"?>
<!-- Generated by {gen}; do not edit (regenerate instead). -->
<!--
  The stowing blade: a thin plate on a prismatic extension.

  DESIGN: blade plate spans x∈[0,b], y∈[−t/2,t/2], z∈[−h/2,h/2], tip at x=b
  (in the blade frame); here b = {b} m (maximum extension along the
  insertion axis), t = {t} m (thickness), h = {h} m (plate height).
  The blade frame's x is the insertion axis; the joint `extension` slides the
  blade along +x of the `mount` frame by q in [0, b] (q = 0: retracted).
  Inertia: solid box of mass {m} kg about its centre (x = b/2).
-->
<robot name="stowsim_blade">
  <material name="blade_steel">
    <color rgba="0.75 0.77 0.80 1"/>
  </material>

  <link name="mount"/>

  <joint name="extension" type="prismatic">
    <parent link="mount"/>
    <child link="blade"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="0" upper="{b2}" effort="60" velocity="0.25"/>
  </joint>

  <link name="blade">
    <inertial>
      <origin xyz="{cx} 0 0" rpy="0 0 0"/>
      <mass value="{m}"/>
      <inertia ixx="{ixx}" ixy="0" ixz="0" iyy="{iyy}" iyz="0" izz="{izz}"/>
    </inertial>
    <visual>
      <origin xyz="{cx} 0 0" rpy="0 0 0"/>
      <geometry>
        {box}
      </geometry>
      <material name="blade_steel"/>
    </visual>
    <collision>
      <origin xyz="{cx} 0 0" rpy="0 0 0"/>
      <geometry>
        {box}
      </geometry>
    </collision>
  </link>
</robot>
""".format(gen=GENERATOR, b=num(b), b2="%.2f" % b, t=num(t), h=num(h), m=num(m),
           cx=num(b / 2), ixx=sci(ixx), iyy=sci(iyy), izz=sci(izz), box=box)


def pod_urdf():
    w, h, d, t = 0.26, 0.25, 0.28, 0.004
    lip_t, lip_h = 0.006, 0.035
    # name: (centre, size, material, comment)
    links = [
        ("bottom", (d / 2, 0, -t / 2), (d, w, t), "pod_rigid",
         "rigid shelf: x in [0, depth], y in +-width/2, z in [-t, 0]; top face at z = 0"),
        ("top", (d / 2, 0, h + t / 2), (d, w, t), "pod_fabric",
         "fabric: x in [0, depth], y in +-width/2, z in [height, height + t]"),
        ("left", (d / 2, w / 2 + t / 2, h / 2), (d, t, h), "pod_fabric",
         "fabric: y in [width/2, width/2 + t], x in [0, depth], z in [0, height]"),
        ("right", (d / 2, -(w / 2 + t / 2), h / 2), (d, t, h), "pod_fabric",
         "fabric: y in [-width/2 - t, -width/2], x in [0, depth], z in [0, height]"),
        ("back", (d + t / 2, 0, h / 2), (t, w, h), "pod_fabric",
         "fabric: x in [depth, depth + t], y in +-width/2, z in [0, height]"),
        ("lip", (-lip_t / 2, 0, lip_h / 2), (lip_t, w, lip_h), "pod_rigid",
         "rigid band along the bottom of the opening: x in [-0.006, 0], "
         "y in +-width/2, z in [0, 0.035]"),
    ]
    out = ["""<?xml version="1.0"?>
<!-- Generated by {gen}; do not edit (regenerate instead). -->
<!--
  The NOMINAL fabric pod (one bin), in bin frame B:
    x into the bin (depth), y left, z up; origin at the centre of the bottom
    edge of the opening. Units: metres.
  Interior: x in [0, depth], y in [-width/2, width/2], z in [0, height] with
    width = {w} m, height = {h} m, depth = {d} m. Walls are {t} m thick.
  Every link frame coincides with B (all fixed joints have identity origins);
  each link is one box whose <origin> is the box centre in B. Each wall box's
  inner face lies exactly on the interior boundary; the boxes do not overlap
  (the t x t strips along the outer edges are left open; they lie outside the
  interior).
  Materials: left, right, back and top are FABRIC (simulated as cloth; the boxes
  give their nominal, undeformed planes). bottom (the shelf) and lip are RIGID.
  The lip is a stiff band in front of the opening plane: x in [-{lt}, 0],
  z in [0, {lh}] (thickness {lt} m, height {lh} m), spanning the width.
  Scene configs draw the interior sizes per scene; wall thickness and the lip
  are read from this file.
-->
<robot name="stowsim_pod">
  <material name="pod_fabric">
    <color rgba="0.20 0.35 0.60 1"/>
  </material>
  <material name="pod_rigid">
    <color rgba="0.55 0.55 0.55 1"/>
  </material>

  <link name="pod"/>
""".format(gen=GENERATOR, w=num(w), h=num(h), d=num(d), t=num(t), lt=num(lip_t), lh=num(lip_h))]
    for (name, c, s, mat, comment) in links:
        xyz = "%s %s %s" % (num(c[0]), num(c[1]), num(c[2]))
        size = "%s %s %s" % (num(s[0]), num(s[1]), num(s[2]))
        out.append("""
  <!-- {name}: {comment} -->
  <link name="{name}">
    <visual>
      <origin xyz="{xyz}" rpy="0 0 0"/>
      <geometry>
        <box size="{size}"/>
      </geometry>
      <material name="{mat}"/>
    </visual>
    <collision>
      <origin xyz="{xyz}" rpy="0 0 0"/>
      <geometry>
        <box size="{size}"/>
      </geometry>
    </collision>
  </link>
  <joint name="pod_to_{name}" type="fixed">
    <parent link="pod"/>
    <child link="{name}"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
""".format(name=name, comment=comment, xyz=xyz, size=size, mat=mat))
    out.append("</robot>\n")
    return "".join(out)


# --------------------------------------------------------------------------
# README
# --------------------------------------------------------------------------

def readme(rows):
    table = ["| File | Models | Vertices | Triangles |", "|---|---|---:|---:|"]
    for (name, what, nv, nf) in rows:
        table.append("| `items/%s.obj` | %s | %d | %d |" % (name, what, nv, nf))
    return """# stowsim assets

Generated by `{gen}` (standard library only, deterministic: same bytes every
run). Do not edit these files by hand; change the generator and run, from the
repository root:

    python3 tools/make_assets.py
    python3 tools/check_assets.py   # verifies every item mesh, exits 1 on failure

## Item meshes

Every item mesh is convex (the triangle mesh is its own convex hull, so what is
rendered is what collides), closed (each edge shared by exactly two triangles),
wound counter-clockwise seen from outside, and fitted exactly to the unit box
[-0.5, 0.5]^3 centred at the origin, so an item's per-axis scale is its size in
metres. The mesh z axis is the item's "up" when it stands upright.

{table}

## Robot and pod

| File | What |
|---|---|
| `blade.urdf` | Robot `stowsim_blade`: link `mount`, prismatic joint `extension` along x (0 to 0.30 m, 60 N, 0.25 m/s), link `blade`: a 0.30 x 0.004 x 0.08 m plate spanning x in [0, 0.30], y in +-0.002, z in +-0.04 (tip at x = 0.30), 0.4 kg |
| `pod.urdf` | Robot `stowsim_pod`: the nominal pod in bin frame B (interior 0.26 wide (y) x 0.25 high (z) x 0.28 deep (x), 4 mm walls): links `bottom` (rigid shelf, top face z = 0), `top`, `left`, `right`, `back` (fabric) and `lip` (rigid band x in [-0.006, 0], z in [0, 0.035]), fixed to root link `pod` |

## Adding your own item

Any OBJ, STL or PLY file (anything assimp reads) can be an item: list it by path
in a scene config's `items.families`. Any size/orientation: it is rescaled by the
config's size ranges after being fitted to its bounding box.

Physics uses the mesh's convex hull; rendering uses the triangles as they are, so
a non-convex mesh renders differently from how it collides. For best results
make it closed and convex, and put its "up" along z.
""".format(gen=GENERATOR, table="\n".join(table))


# --------------------------------------------------------------------------

def write(path, text):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w", encoding="utf-8", newline="\n") as f:
        f.write(text)


def main():
    root = os.getcwd()
    if not os.path.isdir(os.path.join(root, "tools")):
        sys.exit("run from the repository root: python3 tools/make_assets.py")
    assets = os.path.join(root, "assets")
    rows = []
    for (name, builder, what, expect_all) in ITEMS:
        verts, faces = build_item(name, builder, expect_all)
        write(os.path.join(assets, "items", name + ".obj"), obj_text(name, what, verts, faces))
        rows.append((name, what, len(verts), len(faces)))
        print("assets/items/%s.obj: %d vertices, %d triangles" % (name, len(verts), len(faces)))
    write(os.path.join(assets, "blade.urdf"), blade_urdf())
    write(os.path.join(assets, "pod.urdf"), pod_urdf())
    write(os.path.join(assets, "README.md"), readme(rows))
    print("assets/blade.urdf, assets/pod.urdf, assets/README.md")


if __name__ == "__main__":
    main()
