#!/usr/bin/env python3
"""Writes fixture.stl (binary STL, millimetres): a clamping fixture of a base plate with two
slotted posts and a locating ring, tessellated to 1,344 triangles (configs/fixture_cell.json).

  make_fixture.py [OUT]   (default: fixture.stl beside this script)

Deterministic: the same bytes on every run.
"""
import math
import os
import struct
import sys


def box(x0, y0, z0, x1, y1, z1, n):
    """The six faces of an axis-aligned box, each an n × n grid of quads (two triangles each)."""
    tris = []
    lo, hi = (x0, y0, z0), (x1, y1, z1)
    for axis in range(3):
        u, v = (axis + 1) % 3, (axis + 2) % 3
        for side in (lo[axis], hi[axis]):
            for i in range(n):
                for j in range(n):
                    def p(di, dj):
                        q = [0.0, 0.0, 0.0]
                        q[axis] = side
                        q[u] = lo[u] + (hi[u] - lo[u]) * (i + di) / n
                        q[v] = lo[v] + (hi[v] - lo[v]) * (j + dj) / n
                        return tuple(q)
                    tris.append((p(0, 0), p(1, 0), p(1, 1)))
                    tris.append((p(0, 0), p(1, 1), p(0, 1)))
    return tris


def ring(cx, cy, z0, z1, r_in, r_out, segments):
    """A tube: outer and inner walls and both annular ends."""
    tris = []
    for k in range(segments):
        # (k + 1) % segments: the seam shares its corners exactly, so the tube is closed.
        a, b = 2 * math.pi * k / segments, 2 * math.pi * ((k + 1) % segments) / segments
        def at(r, ang, z):
            return (cx + r * math.cos(ang), cy + r * math.sin(ang), z)
        for r in (r_out, r_in):
            tris.append((at(r, a, z0), at(r, b, z0), at(r, b, z1)))
            tris.append((at(r, a, z0), at(r, b, z1), at(r, a, z1)))
        for z in (z0, z1):
            tris.append((at(r_in, a, z), at(r_out, a, z), at(r_out, b, z)))
            tris.append((at(r_in, a, z), at(r_out, b, z), at(r_in, b, z)))
    return tris


def fixture():
    tris = box(-150, -100, 0, 150, 100, 20, 6)             # base plate, 432 triangles
    tris += box(-140, -20, 20, -110, 20, 120, 4)            # left post, 192
    tris += box(110, -20, 20, 140, 20, 120, 4)              # right post, 192
    tris += ring(0, 0, 20, 45, 40, 55, 66)                  # locating ring, 528
    return tris


def write_stl(path, tris):
    with open(path, "wb") as f:
        f.write(b"cellsched fixture (configs/meshes/make_fixture.py), mm".ljust(80, b" "))
        f.write(struct.pack("<I", len(tris)))
        for a, b, c in tris:
            u = [b[i] - a[i] for i in range(3)]
            v = [c[i] - a[i] for i in range(3)]
            n = [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]]
            length = math.sqrt(sum(x * x for x in n)) or 1.0
            f.write(struct.pack("<3f", *(x / length for x in n)))
            for p in (a, b, c):
                f.write(struct.pack("<3f", *p))
            f.write(b"\0\0")


if __name__ == "__main__":
    out = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), "fixture.stl")
    tris = fixture()
    write_stl(out, tris)
    print(f"{out}: {len(tris)} triangles")
