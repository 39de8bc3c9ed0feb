#!/usr/bin/env python3
"""Generates data/worlds/flat.pgm + flat.yaml (map_server format): a flat of 10 x 8 m with a
hallway, bathroom, living room, kitchen and bedroom, doors 0.9-1.0 m wide, some furniture.

    python3 data/worlds/make_flat.py [OUT_DIR]     # default: the script's directory

Free interior [0, 10] x [0, 8] m in the map frame; 0.05 m cells; outside the outer walls is
unknown. Deterministic (no randomness): rerunning reproduces the committed files byte for byte.
The places in config/places.yaml are checked here to be at least 0.35 m from any obstacle.
"""
import math
import os
import sys

RES = 0.05
ORIGIN = (-0.25, -0.25)
WIDTH, HEIGHT = 210, 170  # 10.5 x 8.5 m
FREE, OCCUPIED, UNKNOWN = 254, 0, 205

# Boxes (x0, y0, x1, y1) in metres: a cell is filled when its centre lies inside.
OUTER = [(-0.15, -0.15, 10.15, 0.0), (-0.15, 8.0, 10.15, 8.15),
         (-0.15, -0.15, 0.0, 8.15), (10.0, -0.15, 10.15, 8.15)]
# Interior walls with their doors: (wall box, [door intervals along the wall]).
WALLS = [
    ((0.0, 1.6, 8.4, 1.7), [(1.8, 2.8), (6.8, 7.7)]),   # hallway | living room, kitchen
    ((8.4, 0.0, 8.5, 1.7), [(0.35, 1.25)]),             # hallway | bathroom
    ((8.4, 1.6, 10.0, 1.7), []),                         # bathroom | kitchen
    ((5.0, 1.7, 5.1, 8.0), [(2.2, 3.1)]),               # living room | kitchen, bedroom
    ((5.1, 5.0, 10.0, 5.1), [(8.4, 9.3)]),              # kitchen | bedroom
]
FURNITURE = {
    "fridge": (5.9, 4.3, 6.6, 5.0),
    "kitchen counter": (9.4, 1.7, 10.0, 4.2),
    "kitchen table": (7.2, 2.6, 8.2, 3.4),
    "sofa": (0.0, 4.0, 0.9, 6.2),
    "coffee table": (2.2, 4.6, 3.0, 5.6),
    "shelf": (3.0, 7.6, 5.0, 8.0),
    "bed": (7.5, 6.4, 9.5, 8.0),
    "wardrobe": (5.1, 6.5, 5.7, 8.0),
    "shoe cabinet": (3.5, 0.0, 4.5, 0.35),
    "bathtub": (8.5, 0.0, 10.0, 0.3),
}
PLACES_FILE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "config",
                           "places.yaml")


def cell_centre(cx, cy):
    return ORIGIN[0] + (cx + 0.5) * RES, ORIGIN[1] + (cy + 0.5) * RES


def fill(grid, box, value):
    x0, y0, x1, y1 = box
    for cy in range(HEIGHT):
        for cx in range(WIDTH):
            x, y = cell_centre(cx, cy)
            if x0 <= x <= x1 and y0 <= y <= y1:
                grid[cy][cx] = value


def wall_with_doors(grid, box, doors):
    x0, y0, x1, y1 = box
    horizontal = (x1 - x0) > (y1 - y0)
    for cy in range(HEIGHT):
        for cx in range(WIDTH):
            x, y = cell_centre(cx, cy)
            if not (x0 <= x <= x1 and y0 <= y <= y1):
                continue
            along = x if horizontal else y
            if any(a < along < b for a, b in doors):
                continue
            grid[cy][cx] = OCCUPIED


def build():
    grid = [[UNKNOWN] * WIDTH for _ in range(HEIGHT)]  # row 0 = lowest y
    fill(grid, (0.0, 0.0, 10.0, 8.0), FREE)
    for box in OUTER:
        fill(grid, box, OCCUPIED)
    for box, doors in WALLS:
        for a, b in doors:
            assert b - a >= 0.8, "door narrower than 0.8 m"
        wall_with_doors(grid, box, doors)
    for box in FURNITURE.values():
        fill(grid, box, OCCUPIED)
    return grid


def read_places(path):
    places = {}
    with open(path) as f:
        for line in f:
            line = line.split("#")[0].strip()
            if ":" in line and "[" in line:
                name, value = line.split(":", 1)
                places[name.strip()] = [float(v) for v in value.strip(" []\n").split(",")]
    return places


def clearance(grid, x, y):
    best = float("inf")
    for cy in range(HEIGHT):
        for cx in range(WIDTH):
            if grid[cy][cx] != FREE:
                ox, oy = cell_centre(cx, cy)
                best = min(best, math.hypot(ox - x, oy - y) - RES / 2)
    return best


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else os.path.dirname(os.path.abspath(__file__))
    grid = build()
    if os.path.exists(PLACES_FILE):
        for name, (x, y, _) in read_places(PLACES_FILE).items():
            c = clearance(grid, x, y)
            assert c >= 0.35, "place %s has only %.2f m clearance" % (name, c)
    with open(os.path.join(out, "flat.pgm"), "wb") as f:
        f.write(b"P5\n# sparse_nav demo flat (data/worlds/make_flat.py)\n%d %d\n255\n"
                % (WIDTH, HEIGHT))
        for row in reversed(grid):  # image row 0 is the top = highest y
            f.write(bytes(row))
    with open(os.path.join(out, "flat.yaml"), "w") as f:
        f.write("image: flat.pgm\nresolution: %.6f\norigin: [%.6f, %.6f, 0.000000]\n"
                "negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n"
                % (RES, ORIGIN[0], ORIGIN[1]))


if __name__ == "__main__":
    main()
