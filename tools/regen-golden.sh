#!/usr/bin/env bash
# Regenerates the mapping core's golden trace and its hash:
#   tests/golden/grid_trace.bin   poses + sonar readings (format: mcu/core/include/hm/core/grid_trace.hpp)
#   tests/golden/grid_trace.hash  FNV-1a hash of the replay on the host (hex, one line)
# The trace is a deterministic simulation (integer LCG, no randomness from the environment) of a
# robot with the 8-sonar ring driving a loop through a walled room with boxes. Run after a change
# that legitimately alters the map (HIMM rules, line rule, VFH); explain the diff in the commit.
# Usage: tools/regen-golden.sh [host-build-dir]   (default build/h-golden, configured if needed)
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build/h-golden}
python3 - <<'PY'
import math, struct
W = H = 96
walls = [((0, 0), (9000, 0)), ((9000, 0), (9000, 7000)), ((9000, 7000), (0, 7000)), ((0, 7000), (0, 0))]
def box(x0, y0, x1, y1):
    return [((x0, y0), (x1, y0)), ((x1, y0), (x1, y1)), ((x1, y1), (x0, y1)), ((x0, y1), (x0, y0))]
segs = walls + box(3000, 2500, 3600, 3300) + box(6200, 4200, 7000, 4700) + box(5000, 1000, 5300, 1600)
def cast(px, py, a):
    dx, dy = math.cos(a), math.sin(a)
    best = None
    for (ax, ay), (bx, by) in segs:
        ex, ey = bx - ax, by - ay
        den = dx * ey - dy * ex
        if abs(den) < 1e-12:
            continue
        t = ((ax - px) * ey - (ay - py) * ex) / den
        u = ((ax - px) * dy - (ay - py) * dx) / den
        if t > 0 and 0 <= u <= 1 and (best is None or t < best):
            best = t
    return best
lcg = 12345
def rnd(n):
    global lcg
    lcg = (lcg * 1103515245 + 12345) & 0x7FFFFFFF
    return (lcg >> 8) % n
out = bytearray(b'HMG1' + bytes([W, H]))
path = [(1500, 1500), (7500, 1500), (7500, 5800), (1500, 5800), (1500, 1500), (4500, 4000)]
x, y = path[0]
step = 0
for (tx, ty) in path[1:]:
    while True:
        d = math.hypot(tx - x, ty - y)
        if d < 60:
            break
        heading = math.atan2(ty - y, tx - x)
        x += 60 * (tx - x) / d
        y += 60 * (ty - y) / d
        hb = int(round(heading / (2 * math.pi) * 65536)) & 0xFFFF
        out += b'P' + struct.pack('<iiH', int(round(x)), int(round(y)), hb)
        for i in range(8):
            a = heading + i * math.pi / 4
            sx, sy = x + 100 * math.cos(a), y + 100 * math.sin(a)
            r = cast(sx, sy, a)
            status = 0
            rng = 0 if r is None else int(round(r)) + rnd(41) - 20
            if r is None or rng > 4000:
                status, rng = 4, 0          # no echo
            k = rnd(100)
            if k == 0:
                status = 3                  # flagged invalid
            elif k == 1:
                status, rng = 0, 12         # below min range
            elif k == 2:
                status, rng = 0, 4300       # beyond max range
            out += b'S' + struct.pack('<BHB', i, max(0, rng), status)
        if step % 10 == 0:
            tb = int(round(math.atan2(4000 - y, 4500 - x) / (2 * math.pi) * 65536)) & 0xFFFF
            out += b'V' + struct.pack('<H', tb)
        if step % 97 == 96:
            out += b'D'
        step += 1
open('tests/golden/grid_trace.bin', 'wb').write(out)
print(f'tests/golden/grid_trace.bin: {len(out)} bytes, {step} poses')
PY
if [ ! -f "$build/CMakeCache.txt" ]; then
  cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Debug >/dev/null
fi
cmake --build "$build" -j2 --target hm_grid_tests
HM_GOLDEN_WRITE=1 "$build/bin/hm_grid_tests" --gtest_filter='GridGolden.*'
echo "tests/golden/grid_trace.hash: $(cat tests/golden/grid_trace.hash)"
