"""Rasters for tools/gen-worlds.py: shapes drawn by testing pixel centres, a seeded generator and
the checks every generated world must pass (start clear of walls, walls closed around the start).

Frames: metres, x right, y up, origin at the lower-left corner of the lower-left pixel. Pixel
column c, row r (counted from the bottom) has its centre at ((c + 0.5) * res, (r + 0.5) * res); a
shape covers the pixels whose centre lies inside it, so a rotated wall is as thick at every angle
and two shapes that overlap in metres overlap in pixels.
"""
import math
import re

FREE = 254
WALL = 0
WALL_M = 0.08


class Rng:
    """splitmix64: the same numbers on every Python version and platform."""

    MASK = (1 << 64) - 1

    def __init__(self, seed):
        self.state = seed & self.MASK

    def next(self):
        self.state = (self.state + 0x9E3779B97F4A7C15) & self.MASK
        z = self.state
        z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & self.MASK
        z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & self.MASK
        return z ^ (z >> 31)

    def uniform(self, a, b):
        return a + (b - a) * (self.next() >> 11) / float(1 << 53)

    def below(self, n):
        return self.next() % n


def inside_polygon(x, y, pts):
    """Even-odd test of the point against the closed polygon pts [(x, y), ...]."""
    inside = False
    n = len(pts)
    for i in range(n):
        x0, y0 = pts[i]
        x1, y1 = pts[(i + 1) % n]
        if (y0 <= y) != (y1 <= y) and x < x0 + (y - y0) * (x1 - x0) / (y1 - y0):
            inside = not inside
    return inside


def regular_polygon(cx, cy, r, n, phase_rad):
    """Vertices of a regular n-gon with circumradius r, the first at phase_rad."""
    return [(cx + r * math.cos(phase_rad + 2 * math.pi * k / n),
             cy + r * math.sin(phase_rad + 2 * math.pi * k / n)) for k in range(n)]


def rotated_rect(cx, cy, w, h, angle_rad):
    """Corners of a w x h rectangle centred at (cx, cy), turned by angle_rad (CCW)."""
    c, s = math.cos(angle_rad), math.sin(angle_rad)
    return [(cx + c * dx - s * dy, cy + s * dx + c * dy)
            for dx, dy in ((-w / 2, -h / 2), (w / 2, -h / 2), (w / 2, h / 2), (-w / 2, h / 2))]


class Raster:
    """A map raster in metres; (x, y) with y up, like the map frame."""

    def __init__(self, width_m, height_m, res_m):
        self.res = res_m
        self.w = int(round(width_m / res_m))
        self.h = int(round(height_m / res_m))
        self.px = bytearray([FREE]) * (self.w * self.h)

    @property
    def width_m(self):
        return self.w * self.res

    @property
    def height_m(self):
        return self.h * self.res

    def box(self, x0, y0, x1, y1, value=WALL):
        """Fill the axis-aligned box [x0, x1) x [y0, y1) (metres, map frame)."""
        c0 = max(0, int(round(x0 / self.res)))
        c1 = min(self.w, int(round(x1 / self.res)))
        r0 = max(0, int(round(y0 / self.res)))
        r1 = min(self.h, int(round(y1 / self.res)))
        for r in range(r0, r1):
            row = self.h - 1 - r  # image row 0 is the top
            self.px[row * self.w + c0:row * self.w + c1] = bytes([value]) * (c1 - c0)

    def frame(self, x0, y0, x1, y1, t=WALL_M):
        """Walls of thickness t just inside the rectangle."""
        self.box(x0, y0, x1, y0 + t)
        self.box(x0, y1 - t, x1, y1)
        self.box(x0, y0, x0 + t, y1)
        self.box(x1 - t, y0, x1, y1)

    def wall_x(self, x0, x1, y, gaps=(), t=WALL_M):
        """A wall of thickness t centred on the line y from x0 to x1 (each end t/2 longer, so it
        closes a corner), open where gaps [(x_centre, clear_width), ...] say."""
        cuts = sorted((c - g / 2, c + g / 2) for c, g in gaps)
        a = x0 - t / 2
        for g0, g1 in cuts + [(x1 + t / 2, None)]:
            if g0 > a:
                self.box(a, y - t / 2, g0, y + t / 2)
            a = g1
        return self

    def wall_y(self, y0, y1, x, gaps=(), t=WALL_M):
        """wall_x turned: centred on the line x from y0 to y1, gaps [(y_centre, clear_width)]."""
        cuts = sorted((c - g / 2, c + g / 2) for c, g in gaps)
        a = y0 - t / 2
        for g0, g1 in cuts + [(y1 + t / 2, None)]:
            if g0 > a:
                self.box(x - t / 2, a, x + t / 2, g0)
            a = g1
        return self

    def _rows(self, y0, y1):
        """Rows (from the bottom) whose centre lies in [y0, y1], with the centre's y."""
        r0 = max(0, int(math.ceil(y0 / self.res - 0.5)))
        r1 = min(self.h - 1, int(math.floor(y1 / self.res - 0.5)))
        return [(r, (r + 0.5) * self.res) for r in range(r0, r1 + 1)]

    def _span(self, r, xa, xb, value, keep):
        """Set the pixels of row r whose centre x is in [xa, xb], except where keep(x, y)."""
        c0 = max(0, int(math.ceil(xa / self.res - 0.5)))
        c1 = min(self.w - 1, int(math.floor(xb / self.res - 0.5)))
        if c1 < c0:
            return
        base = (self.h - 1 - r) * self.w
        if keep is None:
            self.px[base + c0:base + c1 + 1] = bytes([value]) * (c1 - c0 + 1)
            return
        y = (r + 0.5) * self.res
        for c in range(c0, c1 + 1):
            if not keep((c + 0.5) * self.res, y):
                self.px[base + c] = value

    def polygon(self, pts, value=WALL, keep=None):
        """Fill the pixels whose centre is inside the polygon (even-odd rule)."""
        ys = [p[1] for p in pts]
        n = len(pts)
        for r, y in self._rows(min(ys), max(ys)):
            xs = []
            for i in range(n):
                (x0, y0), (x1, y1) = pts[i], pts[(i + 1) % n]
                if (y0 <= y) != (y1 <= y):
                    xs.append(x0 + (y - y0) * (x1 - x0) / (y1 - y0))
            xs.sort()
            for k in range(0, len(xs) - 1, 2):
                # Half-open [xa, xb) like inside_polygon: nudge the right end below xb.
                self._span(r, xs[k], xs[k + 1] - 1e-9, value, keep)

    def disc(self, cx, cy, radius, value=WALL, keep=None):
        """Fill the pixels whose centre is within radius of (cx, cy)."""
        for r, y in self._rows(cy - radius, cy + radius):
            half = math.sqrt(max(0.0, radius * radius - (y - cy) ** 2))
            self._span(r, cx - half, cx + half, value, keep)

    def ring(self, cx, cy, r_in, r_out, value=WALL):
        """Fill the pixels whose centre is between r_in and r_out from (cx, cy): a round wall."""
        for r, y in self._rows(cy - r_out, cy + r_out):
            dy2 = (y - cy) ** 2
            ho = math.sqrt(max(0.0, r_out * r_out - dy2))
            if dy2 >= r_in * r_in:
                self._span(r, cx - ho, cx + ho, value, None)
                continue
            hi = math.sqrt(r_in * r_in - dy2)
            self._span(r, cx - ho, cx - hi - 1e-9, value, None)
            self._span(r, cx + hi + 1e-9, cx + ho, value, None)

    def segment(self, p, q, t=WALL_M, value=WALL, keep=None):
        """A wall of thickness t centred on p-q with round ends: the pixels within t/2 of it."""
        dx, dy = q[0] - p[0], q[1] - p[1]
        length = math.hypot(dx, dy)
        if length > 0:
            nx, ny = -dy / length * t / 2, dx / length * t / 2
            self.polygon([(p[0] + nx, p[1] + ny), (q[0] + nx, q[1] + ny),
                          (q[0] - nx, q[1] - ny), (p[0] - nx, p[1] - ny)], value, keep)
        self.disc(p[0], p[1], t / 2, value, keep)
        self.disc(q[0], q[1], t / 2, value, keep)

    def outline(self, pts, t=WALL_M, closed=True, value=WALL, keep=None):
        """Walls of thickness t centred on every edge of the polyline pts."""
        n = len(pts) if closed else len(pts) - 1
        for i in range(n):
            self.segment(pts[i], pts[(i + 1) % len(pts)], t, value, keep)

    def pgm(self):
        return b"P5\n%d %d\n255\n" % (self.w, self.h) + bytes(self.px)


def check_world(name, raster, start, clearance_m=0.3):
    """Raise ValueError unless no wall pixel comes within clearance_m of the start and the
    free pixels 8-connected to the start never touch the image border (the walls are closed)."""
    x, y = start[0], start[1]
    res = raster.res
    if not (clearance_m <= x <= raster.width_m - clearance_m and
            clearance_m <= y <= raster.height_m - clearance_m):
        raise ValueError("%s: start (%.3f, %.3f) is within %.2f m of the map edge"
                         % (name, x, y, clearance_m))
    for r in range(int((y - clearance_m) / res), int((y + clearance_m) / res) + 1):
        base = (raster.h - 1 - r) * raster.w
        dy = max(r * res - y, 0.0, y - (r + 1) * res)
        for c in range(int((x - clearance_m) / res), int((x + clearance_m) / res) + 1):
            dx = max(c * res - x, 0.0, x - (c + 1) * res)  # to the nearest point of the pixel
            if math.hypot(dx, dy) < clearance_m and raster.px[base + c] == WALL:
                raise ValueError("%s: a wall is within %.2f m of the start (%.3f, %.3f)"
                                 % (name, clearance_m, x, y))
    # Runs of open pixels per image row, joined across rows when they touch (8-connected).
    open_run = re.compile(b"[^\\x00]+")
    runs = []
    for i in range(raster.h):
        base = i * raster.w
        runs.append([(m.start() - base, m.end() - base)
                     for m in open_run.finditer(raster.px, base, base + raster.w)])
    row = raster.h - 1 - int(y / res)
    col = int(x / res)
    seed = [k for k, (a, b) in enumerate(runs[row]) if a <= col < b]
    seen = {(row, k) for k in seed}
    todo = list(seen)
    while todo:
        i, k = todo.pop()
        a, b = runs[i][k]
        if i == 0 or i == raster.h - 1 or a == 0 or b == raster.w:
            raise ValueError("%s: the walls around the start (%.3f, %.3f) have a gap"
                             % (name, x, y))
        for j in (i - 1, i + 1):
            for m, (c, d) in enumerate(runs[j]):
                if c <= b and d >= a and (j, m) not in seen:  # overlap or touch at a corner
                    seen.add((j, m))
                    todo.append((j, m))
