#!/usr/bin/env python3
"""Verifies stowsim's item meshes (standard library only).

    python3 tools/check_assets.py [FILE.obj ...]   # default: assets/items/*.obj

For each OBJ, after joining identical vertices (as io/mesh/mesh_io.cc's assimp
import does), checks that the mesh is
  - small:       at most 600 triangles, no degenerate triangles, no unused vertices
  - watertight:  every undirected edge used by exactly two triangles, and
                 consistently oriented (every directed edge used exactly once),
                 one closed genus-0 surface (V - E + F = 2)
  - outward:     positive signed volume (counter-clockwise seen from outside)
  - unit-fitted: bounding box [-0.5, 0.5]^3 within 1e-6
  - convex:      every vertex on or behind every triangle's plane within 1e-6
Prints a table; exits 1 if any file fails.
"""

import glob
import math
import os
import sys

TOL = 1e-6
MAX_TRIANGLES = 600


def parse_obj(path):
    """Returns (positions, triangles) with identical positions joined."""
    raw = []
    faces = []
    with open(path, "r", encoding="utf-8") as f:
        for lineno, line in enumerate(f, 1):
            parts = line.split()
            if not parts or parts[0].startswith("#"):
                continue
            if parts[0] == "v":
                if len(parts) < 4:
                    raise ValueError("line %d: bad vertex" % lineno)
                p = tuple(float(t) for t in parts[1:4])
                if not all(math.isfinite(c) for c in p):
                    raise ValueError("line %d: non-finite vertex" % lineno)
                raw.append(p)
            elif parts[0] == "f":
                idx = []
                for tok in parts[1:]:
                    i = int(tok.split("/")[0])
                    i = i - 1 if i > 0 else len(raw) + i
                    if not 0 <= i < len(raw):
                        raise ValueError("line %d: index out of range" % lineno)
                    idx.append(i)
                if len(idx) < 3:
                    raise ValueError("line %d: face with < 3 vertices" % lineno)
                for k in range(1, len(idx) - 1):  # fan, like aiProcess_Triangulate
                    faces.append((idx[0], idx[k], idx[k + 1]))
    joined = {}
    positions = []
    remap = []
    for p in raw:
        if p not in joined:
            joined[p] = len(positions)
            positions.append(p)
        remap.append(joined[p])
    tris = [(remap[a], remap[b], remap[c]) for (a, b, c) in faces]
    return positions, tris


def sub(a, b):
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def check(path):
    """Returns (row dict, list of failure strings)."""
    fails = []
    v, t = parse_obj(path)
    row = {"V": len(v), "F": len(t), "volume": float("nan"), "bbox_err": float("nan"),
           "open_edges": 0, "convex_err": float("nan")}
    if not t:
        return row, ["no triangles"]
    if len(t) > MAX_TRIANGLES:
        fails.append("%d triangles > %d" % (len(t), MAX_TRIANGLES))
    used = {i for tri in t for i in tri}
    if len(used) != len(v):
        fails.append("%d unused vertices" % (len(v) - len(used)))

    # Degenerate triangles.
    normals = []
    degenerate = 0
    for (a, b, c) in t:
        n = cross(sub(v[b], v[a]), sub(v[c], v[a]))
        ln = math.sqrt(dot(n, n))
        if a == b or b == c or a == c or ln < 1e-12:
            degenerate += 1
            normals.append(None)
        else:
            normals.append((n[0] / ln, n[1] / ln, n[2] / ln))
    if degenerate:
        fails.append("%d degenerate triangles" % degenerate)

    # Watertight and consistently oriented.
    directed = {}
    for (a, b, c) in t:
        for e in ((a, b), (b, c), (c, a)):
            directed[e] = directed.get(e, 0) + 1
    undirected = {}
    for (a, b), k in directed.items():
        key = (min(a, b), max(a, b))
        undirected[key] = undirected.get(key, 0) + k
    bad_und = sum(1 for k in undirected.values() if k != 2)
    bad_dir = sum(1 for e, k in directed.items() if k != 1 or (e[1], e[0]) not in directed)
    row["open_edges"] = bad_und
    if bad_und:
        fails.append("%d edges not shared by exactly two triangles" % bad_und)
    if bad_dir:
        fails.append("%d directed edges not used exactly once / unmatched" % bad_dir)
    euler = len(used) - len(undirected) + len(t)
    if not bad_und and euler != 2:
        fails.append("V - E + F = %d (expected 2: one closed genus-0 surface)" % euler)

    # Signed volume (divergence theorem).
    vol = 0.0
    for (a, b, c) in t:
        vol += dot(v[a], cross(v[b], v[c])) / 6.0
    row["volume"] = vol
    if not vol > 0:
        fails.append("signed volume %.6g <= 0 (inward winding?)" % vol)

    # Unit bounding box.
    pts = [v[i] for i in sorted(used)]
    err = 0.0
    for k in range(3):
        err = max(err, abs(min(p[k] for p in pts) + 0.5), abs(max(p[k] for p in pts) - 0.5))
    row["bbox_err"] = err
    if err > TOL:
        fails.append("bbox differs from [-0.5, 0.5]^3 by %.3g" % err)

    # Convexity: every vertex on or behind every face plane.
    worst = 0.0
    for (tri, n) in zip(t, normals):
        if n is None:
            continue
        d = dot(n, v[tri[0]])
        for p in pts:
            worst = max(worst, dot(n, p) - d)
    row["convex_err"] = worst
    if worst > TOL:
        fails.append("not convex: a vertex lies %.3g in front of a face plane" % worst)
    return row, fails


def main(argv):
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    files = argv[1:] or sorted(glob.glob(os.path.join(root, "assets", "items", "*.obj")))
    if not files:
        print("no OBJ files found")
        return 1
    header = "%-28s %5s %5s %10s %9s %6s %9s  %s" % (
        "file", "verts", "tris", "volume", "bbox_err", "open_e", "convex_e", "result")
    print(header)
    print("-" * len(header))
    failed = 0
    for path in files:
        name = os.path.relpath(path, root) if os.path.isabs(path) else path
        try:
            row, fails = check(path)
        except (OSError, ValueError) as e:
            print("%-28s %s" % (name, "FAIL: %s" % e))
            failed += 1
            continue
        result = "ok" if not fails else "FAIL: " + "; ".join(fails)
        failed += bool(fails)
        print("%-28s %5d %5d %10.6f %9.2g %6d %9.2g  %s" % (
            name, row["V"], row["F"], row["volume"], row["bbox_err"], row["open_edges"],
            row["convex_err"], result))
    print("%d file(s), %d failed" % (len(files), failed))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
