#!/usr/bin/env python3
"""Writes step_block.stl: the closed surface of a stepped block (non-convex), the union
of the boxes [0.10, 0.30] x [0.15, 0.25] x [0, 0.10] and [0.10, 0.20] x [0.15, 0.25] x
[0.10, 0.20] (m), as the faces between its 0.05 m voxels and the outside, two triangles
each, outward normals. Run from this folder: python3 make_step_block.py"""

S = 0.05
VOX = {(i, j, k) for i in range(2, 6) for j in range(3, 5) for k in range(0, 2)}
VOX |= {(i, j, k) for i in range(2, 4) for j in range(3, 5) for k in range(2, 4)}

# For each axis and direction: the quad's corners (counter-clockwise seen from outside).
FACES = {
    (1, 0, 0): [(1, 0, 0), (1, 1, 0), (1, 1, 1), (1, 0, 1)],
    (-1, 0, 0): [(0, 0, 0), (0, 0, 1), (0, 1, 1), (0, 1, 0)],
    (0, 1, 0): [(0, 1, 0), (0, 1, 1), (1, 1, 1), (1, 1, 0)],
    (0, -1, 0): [(0, 0, 0), (1, 0, 0), (1, 0, 1), (0, 0, 1)],
    (0, 0, 1): [(0, 0, 1), (1, 0, 1), (1, 1, 1), (0, 1, 1)],
    (0, 0, -1): [(0, 0, 0), (0, 1, 0), (1, 1, 0), (1, 0, 0)],
}

lines = ["solid step_block"]
for (i, j, k) in sorted(VOX):
    for n, quad in FACES.items():
        if (i + n[0], j + n[1], k + n[2]) in VOX:
            continue
        c = [tuple(round(S * (v + d), 6) for v, d in zip((i, j, k), q)) for q in quad]
        for tri in ((c[0], c[1], c[2]), (c[0], c[2], c[3])):
            lines.append(f"  facet normal {n[0]} {n[1]} {n[2]}")
            lines.append("    outer loop")
            lines += [f"      vertex {x:.6f} {y:.6f} {z:.6f}" for x, y, z in tri]
            lines.append("    endloop")
            lines.append("  endfacet")
lines.append("endsolid step_block")
with open("step_block.stl", "w") as f:
    f.write("\n".join(lines) + "\n")
