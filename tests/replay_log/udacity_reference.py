#!/usr/bin/env python3
"""The Udacity RoboND occupancy-grid solution's map, recomputed from its published algorithm
(PROVENANCE.md of udacity-8sonar-poses: 100 mm cells over 30 x 15 m, robot offset x0 = 6 m,
y0 = 5 m, l0 = 0, locc = +0.4, lfree = -0.4, alpha = 200 mm, beta = 20 deg, Zmin 170, Zmax 5000),
and agreement of a HandyMap map with it.

  udacity_reference.py DATA_DIR MAP_YAML [--upstream-beta] [--pgm OUT.pgm]

Each cell takes the range of the sensor whose bearing is nearest its direction; it is occupied
evidence within alpha/2 of that range, free before it, inside the beam. --upstream-beta compares
the beam half-width in radians against 10 as upstream's solution.cpp does (beta / 2 with beta in
degrees), so that no cell is ever outside a beam: that is the map of Map_reference.png. Prints the
figures as JSON: cells known in each map, both known, class agreement on those, and our
occupied cells with a reference occupied cell within one cell.
"""
import json, math, re, sys

def read_pgm(p):
    d = open(p, 'rb').read()
    m = re.match(rb'P5\s+(?:#.*\s+)*(\d+)\s+(\d+)\s+(\d+)\s', d)
    w, h = int(m.group(1)), int(m.group(2))
    return w, h, d[m.end():m.end() + w * h]

data, map_yaml = sys.argv[1], sys.argv[2]
upstream_beta = '--upstream-beta' in sys.argv
meas = [[float(v) for v in l.split()] for l in open(data + '/measurement.txt') if l.strip()]
poses = [[float(v) for v in l.split()] for l in open(data + '/poses.txt') if l.strip()]
W, H, RES, X0, Y0 = 300, 150, 100.0, 30000 / 5, 15000 / 3
ZMIN, ZMAX, ALPHA, BETA = 170.0, 5000.0, 200.0, math.radians(20.0)
BEAR = [math.radians(b) for b in (-90, -37.5, -22.5, -7.5, 7.5, 22.5, 37.5, 90)]
l = [[0.0] * H for _ in range(W)]
for m, p in zip(meas, poses):
    x, y, th = p[1], p[2], math.radians(p[3] / 10.0)
    z = m[1:]
    # cells whose centre lies within Zmax of the robot
    for i in range(W):
        xi = i * RES + RES / 2 - X0
        if abs(xi - x) > ZMAX: continue
        for j in range(H):
            yi = -(j * RES + RES / 2) + Y0
            if abs(yi - y) > ZMAX: continue
            r = math.hypot(xi - x, yi - y)
            if r > ZMAX: continue
            phi = math.atan2(yi - y, xi - x) - th
            if not upstream_beta:
                phi = math.atan2(math.sin(phi), math.cos(phi))
            k = min(range(8), key=lambda s: abs(phi - BEAR[s]))
            zk, dk = z[k], abs(phi - BEAR[k])
            half = 10.0 if upstream_beta else BETA / 2
            if r > min(ZMAX, zk + ALPHA / 2) or dk > half or zk > ZMAX or zk < ZMIN:
                continue
            if zk < ZMAX and abs(r - zk) < ALPHA / 2:
                l[i][j] += 0.4
            elif r <= zk:
                l[i][j] -= 0.4
if '--pgm' in sys.argv:
    # The reference grid as a PGM, north up as map_server draws it (row 0 = largest world y =
    # grid row j = 0): free 254, occupied 0, unknown 205.
    with open(sys.argv[sys.argv.index('--pgm') + 1], 'wb') as f:
        f.write(b'P5\n%d %d\n255\n' % (W, H))
        f.write(bytes(254 if l[i][j] < 0 else (0 if l[i][j] > 0 else 205)
                      for j in range(H) for i in range(W)))
# Our map: map_server trinary PGM in the frame of the first pose (which is the log's origin).
Y = {a.split(':')[0]: a.split(':', 1)[1].strip() for a in open(map_yaml) if ':' in a and not a.startswith('#')}
res = float(Y['resolution'])
ox, oy = [float(v) for v in Y['origin'].strip('[]').split(',')[:2]]
mw, mh, mp = read_pgm(map_yaml.rsplit('/', 1)[0] + '/' + Y['image'])
p0 = poses[0]
c0, s0 = math.cos(math.radians(p0[3] / 10)), math.sin(math.radians(p0[3] / 10))
def ours(xm, ym):
    """class at world point (m, the log's frame) of our map: 'o', 'f', 'u'."""
    dx, dy = xm - p0[1] / 1000, ym - p0[2] / 1000
    mx, my = c0 * dx + s0 * dy, -s0 * dx + c0 * dy
    ix, iy = int(math.floor((mx - ox) / res)), int(math.floor((my - oy) / res))
    if ix < 0 or iy < 0 or ix >= mw or iy >= mh: return 'u'
    v = mp[(mh - 1 - iy) * mw + ix]
    return 'o' if v == 0 else ('f' if v >= 254 else 'u')
ref_known = our_known = both = agree = 0
occ_ours = occ_near = 0
ref_occ = set()
for i in range(W):
    for j in range(H):
        if l[i][j] > 0: ref_occ.add((i, j))
for i in range(W):
    for j in range(H):
        xm = (i * RES + RES / 2 - X0) / 1000
        ym = (-(j * RES + RES / 2) + Y0) / 1000
        r = 'o' if l[i][j] > 0 else ('f' if l[i][j] < 0 else 'u')
        o = ours(xm, ym)
        ref_known += r != 'u'
        our_known += o != 'u'
        if r != 'u' and o != 'u':
            both += 1
            agree += r == o
        if o == 'o':
            occ_ours += 1
            occ_near += any((i + a, j + b) in ref_occ for a in (-1, 0, 1) for b in (-1, 0, 1))
print(json.dumps({"reference": "upstream solution.cpp (beta not applied)" if upstream_beta else "upstream model, 20 deg beam",
                  "reference_known_cells": ref_known, "our_known_cells": our_known,
                  "both_known": both, "agreement": round(agree / max(1, both), 4),
                  "our_occupied": occ_ours,
                  "our_occupied_near_reference_occupied": round(occ_near / max(1, occ_ours), 4)}))
