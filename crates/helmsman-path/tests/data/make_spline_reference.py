"""Reference values of scipy's CubicSpline (default bc_type='not-a-knot') for the
spline tests of helmsman-path.

Run:  python3 make_spline_reference.py > spline_reference.csv
(with numpy and scipy installed; the committed file was made with the versions printed
in its header).

Each row: case, omega, x, y, dx, dy, ddx, ddy  (position and first/second derivatives
with respect to omega). Cases:
  table3    thesis Table 3 (knots 0..5000), scale 1
  table3x2  thesis Table 3 with waypoints and knots scaled by 2
  uneven7   7 points at uneven knots
  four      4 points (smallest case with a true not-a-knot system)
  three     3 points (not-a-knot = one parabola)
"""
import sys

import numpy as np
import scipy
from scipy.interpolate import CubicSpline

T3_KNOTS = [0.0, 1000.0, 2000.0, 3000.0, 4000.0, 5000.0]
T3_PTS = [(0, 600), (-3880, -4680), (-2248, -7662), (-3878, -10644), (-2246, -13626), (0, -12000)]

CASES = {
    "table3": (T3_KNOTS, T3_PTS),
    "table3x2": ([2 * k for k in T3_KNOTS], [(2 * x, 2 * y) for x, y in T3_PTS]),
    "uneven7": (
        [0.0, 0.7, 1.9, 2.2, 4.0, 4.5, 7.25],
        [(0, 0), (3, 1), (5, -2), (6, -2.5), (4, -6), (3, -6.2), (-1, -4)],
    ),
    "four": ([0.0, 1.0, 3.0, 3.5], [(0, 0), (1, 2), (4, 1), (5, 3)]),
    "three": ([0.0, 2.0, 3.0], [(0, 0), (2, 3), (5, 2)]),
}

print(f"# numpy {np.__version__}, scipy {scipy.__version__}; CubicSpline bc_type='not-a-knot'")
print("case,omega,x,y,dx,dy,ddx,ddy")
for name, (knots, pts) in CASES.items():
    t = np.array(knots)
    p = np.array(pts, dtype=float)
    cs = CubicSpline(t, p, axis=0)  # default boundary condition: not-a-knot
    # knots, plus 7 interior points per interval
    ws = sorted(set(list(t) + [a + (b - a) * j / 8 for a, b in zip(t[:-1], t[1:]) for j in range(1, 8)]))
    for w in ws:
        v, d1, d2 = cs(w), cs(w, 1), cs(w, 2)
        print(f"{name},{float(w)!r},{float(v[0])!r},{float(v[1])!r},{float(d1[0])!r},{float(d1[1])!r},{float(d2[0])!r},{float(d2[1])!r}")
sys.stdout.flush()

# Arc length of the Table 3 path (scale 1), adaptive quadrature per knot interval; printed
# to stderr so the CSV stays clean:  python3 make_spline_reference.py 2>&1 >/dev/null
from scipy.integrate import quad

t = np.array(T3_KNOTS)
cs = CubicSpline(t, np.array(T3_PTS, dtype=float), axis=0)
speed = lambda w: float(np.hypot(*cs(w, 1)))
length = sum(quad(speed, a, b, epsabs=1e-10, epsrel=1e-13, limit=200)[0] for a, b in zip(t[:-1], t[1:]))
print(f"table3 arc length: {length!r}", file=sys.stderr)
