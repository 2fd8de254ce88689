"""Worlds of tools/gen-worlds.py's suite that are not floor plans: thin table and chair legs, a
round room, a seeded maze, walls at every angle and a seeded cave. Walls are 8 cm thick.
"""
import math

from .raster import (FREE, WALL_M, Raster, Rng, inside_polygon, regular_polygon,
                     rotated_rect)

T = WALL_M
LEG_M = 0.04


def _legs(r, x0, y0, w, d, inset=0.03):
    """Four 4 cm square legs at the corners of a w x d table or chair whose corner is (x0, y0)."""
    for x in (x0 + inset, x0 + w - inset - LEG_M):
        for y in (y0 + inset, y0 + d - inset - LEG_M):
            r.box(x, y, x + LEG_M, y + LEG_M)


def clutter_legs():
    """6 x 5 m room: three tables and eight chairs on 4 cm legs, a coat stand, a bin, two boxes."""
    r = Raster(6.0 + 2 * T, 5.0 + 2 * T, 0.01)
    r.frame(0, 0, r.width_m, r.height_m)
    o = T
    tables = [(1.4, 2.8, 1.2, 0.8), (3.6, 3.2, 1.6, 0.9), (3.7, 0.9, 0.8, 0.8)]
    for x, y, w, d in tables:
        _legs(r, o + x, o + y, w, d)
    chairs = [(1.5, 2.25), (2.2, 2.25), (1.8, 3.75), (0.85, 2.95), (3.9, 2.65), (4.6, 4.25),
              (4.6, 1.0), (3.1, 1.05)]
    for x, y in chairs:
        _legs(r, o + x, o + y, 0.42, 0.42, inset=0.0)
    r.disc(o + 5.5, o + 2.5, 0.03)                     # coat stand pole
    r.disc(o + 0.4, o + 4.6, 0.15)                     # bin in the corner
    r.box(o + 5.4, o, o + 6.0, o + 0.5)                # boxes against the walls
    r.box(o, o + 1.6, o + 0.4, o + 2.1)
    start = (o + 0.8, o + 0.8, 0.785)
    return (r, start, "HandyMap clutter_legs: 6 x 5 m room, tables and chairs on 4 cm legs (1 cm)",
            (), ())


def round_room():
    """A round room 4 m across inside an 8 cm circular wall, with a round 0.4 m pillar."""
    r = Raster(4.4, 4.4, 0.01)
    c = 2.2
    r.ring(c, c, 2.0, 2.0 + T)
    r.disc(c + 0.7, c + 0.4, 0.2)
    start = (c - 0.8, c - 0.3, 0.0)
    return (r, start, "HandyMap round_room: circular room 4 m across with a round pillar (1 cm)",
            (), ())


def maze(seed=14, n=6):
    """A perfect maze (one path between any two cells) of n x n cells with 1 m clear corridors,
    carved by a seeded depth-first search."""
    pitch = 1.0 + T
    r = Raster(n * pitch + T, n * pitch + T, 0.01)
    rng = Rng(seed)
    # Walls: east[i][j] between cell (i, j) and (i + 1, j); north[i][j] between (i, j), (i, j + 1).
    east = [[True] * n for _ in range(n)]
    north = [[True] * n for _ in range(n)]
    seen = [[False] * n for _ in range(n)]
    stack = [(0, 0)]
    seen[0][0] = True
    while stack:
        i, j = stack[-1]
        nbrs = [(a, b) for a, b in ((i + 1, j), (i - 1, j), (i, j + 1), (i, j - 1))
                if 0 <= a < n and 0 <= b < n and not seen[a][b]]
        if not nbrs:
            stack.pop()
            continue
        a, b = nbrs[rng.below(len(nbrs))]
        if a != i:
            east[min(a, i)][j] = False
        else:
            north[i][min(b, j)] = False
        seen[a][b] = True
        stack.append((a, b))
    line = [T / 2 + k * pitch for k in range(n + 1)]  # wall centrelines
    r.frame(0, 0, r.width_m, r.height_m)
    for i in range(n):
        for j in range(n):
            if east[i][j] and i < n - 1:
                r.wall_y(line[j], line[j + 1], line[i + 1])
            if north[i][j] and j < n - 1:
                r.wall_x(line[i], line[i + 1], line[j + 1])
    start = (line[0] + pitch / 2, line[0] + pitch / 2, 0.0)
    return (r, start, "HandyMap maze: seeded perfect maze of 6 x 6 cells, 1 m corridors (1 cm)",
            (), ())


def _corridor(r, p, q, width, rooms):
    """A corridor of centreline spacing width from p to q (both inside rooms) through the room
    walls: carve it, then wall its sides outside the rooms' polygons."""
    dx, dy = q[0] - p[0], q[1] - p[1]
    length = math.hypot(dx, dy)
    nx, ny = -dy / length * width / 2, dx / length * width / 2
    r.polygon([(p[0] + nx, p[1] + ny), (q[0] + nx, q[1] + ny),
               (q[0] - nx, q[1] - ny), (p[0] - nx, p[1] - ny)], FREE)
    keep = lambda x, y: any(inside_polygon(x, y, room) for room in rooms)
    for s in (1, -1):
        r.segment((p[0] + s * nx, p[1] + s * ny), (q[0] + s * nx, q[1] + s * ny), keep=keep)


def angled_walls():
    """A rectangle room turned 23 degrees and an octagon room joined by a corridor along the
    rectangle's axis, a hexagonal island and partitions at 83 and 150 degrees."""
    r = Raster(9.2, 6.4, 0.01)
    a = math.radians(23)
    cx, cy = 2.5, 2.6

    def along(u, v):
        """The point u metres along the rectangle's axis and v across it from its centre."""
        return (cx + u * math.cos(a) - v * math.sin(a), cy + u * math.sin(a) + v * math.cos(a))

    rect = rotated_rect(cx, cy, 3.6, 2.6, a)
    octagon = regular_polygon(*along(5.2, 0.0), r=1.6, n=8, phase_rad=math.radians(22.5))
    r.outline(rect)
    r.outline(octagon)
    _corridor(r, along(1.0, 0.0), along(4.4, 0.0), 1.0, [rect, octagon])
    r.outline(regular_polygon(7.6, 5.0, 0.35, 6, math.radians(10)))   # hexagonal island
    p = along(-0.9, -1.3)                                              # on the south wall
    r.segment(p, (p[0] + math.cos(a + math.radians(60)), p[1] + math.sin(a + math.radians(60))))
    r.segment((7.79, 3.73), (7.79 + 0.7 * math.cos(math.radians(150)),
                             3.73 + 0.7 * math.sin(math.radians(150))))
    start = along(0.3, 0.3) + (a,)
    return (r, start, "HandyMap angled_walls: rooms with walls at 0, 23, 45, 83, 113, 150 degrees "
            "and more, a corridor at 23 degrees, an octagon (1 cm)", (), ())


def cave(seed=9, size_m=16.0, margin_m=0.2):
    """A size_m x size_m cave: a closed seeded blob of low harmonics with rock pillars inside."""
    rng = Rng(seed)
    harmonics = [(k, rng.uniform(0.08, 0.5) / k ** 0.6, rng.uniform(0, 2 * math.pi))
                 for k in range(2, 9)]
    pts = []
    for i in range(720):
        a = 2 * math.pi * i / 720
        rad = 6.0 + sum(amp * math.cos(k * a + ph) for k, amp, ph in harmonics)
        pts.append((rad * math.cos(a), rad * math.sin(a)))
    # Stretch the blob to span size_m on both axes.
    xs, ys = [p[0] for p in pts], [p[1] for p in pts]
    sx, sy = size_m / (max(xs) - min(xs)), size_m / (max(ys) - min(ys))
    pts = [(margin_m + (x - min(xs)) * sx, margin_m + (y - min(ys)) * sy) for x, y in pts]
    r = Raster(size_m + 2 * margin_m, size_m + 2 * margin_m, 0.02)
    r.outline(pts)
    centre = (margin_m + size_m / 2, margin_m + size_m / 2)
    pillars = []
    for _ in range(10000):
        cx, cy = rng.uniform(1.0, size_m - 1.0), rng.uniform(1.0, size_m - 1.0)
        rad = rng.uniform(0.3, 0.8)
        clear = all(math.hypot(cx - x, cy - y) > rad + 1.2 for x, y in pts[::4])
        apart = all(math.hypot(cx - x, cy - y) > rad + pr + 1.2 for x, y, pr in pillars)
        if (inside_polygon(cx, cy, pts) and clear and apart and
                math.hypot(cx - centre[0], cy - centre[1]) > rad + 1.0):
            pillars.append((cx, cy, rad))
        if len(pillars) == 6:
            break
    else:
        raise ValueError("cave: no room for six pillars with seed %d" % seed)
    for cx, cy, rad in pillars:
        lumps = [(k, rng.uniform(0.0, 0.15), rng.uniform(0, 2 * math.pi)) for k in (2, 3, 5)]
        rock = []
        for i in range(48):
            a = 2 * math.pi * i / 48
            rr = rad * (1.0 + sum(amp * math.cos(k * a + ph) for k, amp, ph in lumps))
            rock.append((cx + rr * math.cos(a), cy + rr * math.sin(a)))
        r.polygon(rock)
    start = (centre[0], centre[1], 0.0)
    return (r, start, "HandyMap cave: 16 x 16 m seeded cave with rounded walls and rock pillars "
            "(2 cm)", (), ())
