#!/usr/bin/env python3
"""Writes a few synthetic 3D lidar scans of a box-shaped room (floor, ceiling, walls, a pillar)
as PCD files, half ASCII and half binary with an extra intensity field, plus the true poses as
TUM (poses.tum). For the map3d end-to-end test (test/tools/map3d_tool_test.sh).
Usage: make_synthetic_pcds.py DIR [SCANS]"""
import math
import random
import struct
import sys


def surface(step):
    pts = []

    def plane(o, u, v):
        nu = int(math.dist((0, 0, 0), u) / step)
        nv = int(math.dist((0, 0, 0), v) / step)
        for i in range(nu + 1):
            for j in range(nv + 1):
                pts.append(tuple(o[k] + u[k] * i / nu + v[k] * j / nv for k in range(3)))

    plane((-6, -4, 0), (12, 0, 0), (0, 8, 0))
    plane((-6, -4, 3), (12, 0, 0), (0, 8, 0))
    plane((-6, -4, 0), (12, 0, 0), (0, 0, 3))
    plane((-6, 4, 0), (12, 0, 0), (0, 0, 3))
    plane((-6, -4, 0), (0, 8, 0), (0, 0, 3))
    plane((6, -4, 0), (0, 8, 0), (0, 0, 3))
    for o, u in (((2, 1, 0), (0.6, 0, 0)), ((2, 1.6, 0), (0.6, 0, 0)),
                 ((2, 1, 0), (0, 0.6, 0)), ((2.6, 1, 0), (0, 0.6, 0))):
        plane(o, u, (0, 0, 3))
    plane((-3, -2, 0), (1.5, 0, 0), (0, 0, 1))
    plane((-3, -1, 0), (1.5, 0, 0), (0, 0, 1))
    plane((-3, -2, 1), (1.5, 0, 0), (0, 1, 0))
    return pts


def pose(i):
    """Sensor i: moving along x with a slow turn and a small climb and pitch."""
    yaw, pitch = 0.05 * i, 0.01 * i
    return (-3.0 + 0.4 * i, -0.5 + 0.05 * i, 1.2 + 0.02 * i), yaw, pitch


def rotation(yaw, pitch):
    cy, sy, cp, sp = math.cos(yaw), math.sin(yaw), math.cos(pitch), math.sin(pitch)
    return ((cy * cp, -sy, cy * sp), (sy * cp, cy, sy * sp), (-sp, 0.0, cp))  # Rz(yaw) Ry(pitch)


def quaternion(r):
    w = math.sqrt(max(0.0, 1.0 + r[0][0] + r[1][1] + r[2][2])) / 2.0
    return ((r[2][1] - r[1][2]) / (4 * w), (r[0][2] - r[2][0]) / (4 * w),
            (r[1][0] - r[0][1]) / (4 * w), w)


def header(n, fields, binary):
    sizes = " ".join("4" for _ in fields)
    types = " ".join("F" for _ in fields)
    counts = " ".join("1" for _ in fields)
    return ("# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS %s\nSIZE %s\nTYPE %s\n"
            "COUNT %s\nWIDTH %d\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS %d\nDATA %s\n"
            % (" ".join(fields), sizes, types, counts, n, n, "binary" if binary else "ascii"))


def main():
    out = sys.argv[1]
    scans = int(sys.argv[2]) if len(sys.argv) > 2 else 6
    rng = random.Random(1)
    world = surface(0.1)
    lines = ["# stamp x y z qx qy qz qw: the true sensor poses"]
    first = None
    for i in range(scans):
        t, yaw, pitch = pose(i)
        r = rotation(yaw, pitch)
        local = []
        for p in world:
            d = [p[k] - t[k] for k in range(3)]
            q = tuple(sum(r[k][m] * d[k] for k in range(3)) + rng.gauss(0, 0.01) for m in range(3))
            if math.dist((0, 0, 0), q) < 10.0:
                local.append(q)
        binary = i % 2 == 1
        name = "%s/scan_%03d.pcd" % (out, i)
        if binary:
            with open(name, "wb") as f:
                f.write(header(len(local), ["x", "y", "z", "intensity"], True).encode())
                for q in local:
                    f.write(struct.pack("<4f", q[0], q[1], q[2], 1.0))
        else:
            with open(name, "w") as f:
                f.write(header(len(local), ["x", "y", "z"], False))
                for q in local:
                    f.write("%.5f %.5f %.5f\n" % q)
        # The reference in the first scan's frame, as the map3d output is.
        if first is None:
            first = (t, r)
        t0, r0 = first
        d = [t[k] - t0[k] for k in range(3)]
        tl = tuple(sum(r0[k][m] * d[k] for k in range(3)) for m in range(3))
        rl = tuple(tuple(sum(r0[k][a] * r[k][b] for k in range(3)) for b in range(3))
                   for a in range(3))
        qx, qy, qz, qw = quaternion(rl)
        lines.append("%.3f %.6f %.6f %.6f %.9f %.9f %.9f %.9f" % ((i,) + tl + (qx, qy, qz, qw)))
    with open(out + "/poses.tum", "w") as f:
        f.write("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
