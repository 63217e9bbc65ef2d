"""Reference probabilities for a stick of three bundles over a rectangular drop zone.

What it computes
----------------
A Monte Carlo run, in Python with numpy only, of a stick of three identical bundles (10 kg, Cd
1.05, 0.09 m^2) released from 200 m at 50 m/s east, one second apart, in a constant wind of
(-3, 5) m/s over constant air (1.225 kg/m^3), under the uncertainty of README's dispersion
example and a 0.2 s exit jitter. Each pass draws once what the pass shares (the wind's two
components and its direction, the release timing, the release position and height, the release
velocity's three components) and per bundle its own mass and drag errors and, after the first,
its exit's jitter; every draw is a standard normal clamped at 4 and scaled by its standard
deviation. The errors enter as the service documents (src/ballistics/uncertainty/inputs.rs and
README): the wind turned clockwise by the direction error and then shifted by the component
errors; bundle k released at the release point plus the aircraft's velocity times (k intervals +
the timing error + its jitter), plus the position errors; the velocity errors added to the
release velocity; mass and drag area scaled by one plus their errors.

Each fall, r' = v, v' = (0, 0, -g) - (rho D / (2 m)) |v - w| (v - w), is integrated by the
classical fourth-order Runge-Kutta method with a fixed step of 5 ms, all falls at once as numpy
arrays, and the ground contact is found by bisection on the cubic Hermite interpolant of the
height over the step that crosses it (the horizontal position likewise). It prints, as JSON, per
bundle the share of passes landing inside the zone (or on its edge) and the share in which all
three do, each with its binomial standard error, and the share the product of the three
per-bundle shares would predict, with the versions and settings.

It does not import or call the Rust code; tests/it/reference/sticks.rs holds the service's Monte
Carlo to these shares within three standard errors of the difference.

How to run
----------
    python3 tests/reference/sticks.py > tests/reference/sticks.json

Options (for self-checks): --step S (default 0.005 s), --passes N (default 10000), --check
(also with a step of 2.5 ms: exit status 1 if any impact moves by 1e-6 m or more).
"""

from __future__ import annotations

import argparse
import json
import platform
import sys

import numpy as np

from common import to_builtin

G = 9.80665
RHO = 1.225
MASS_KG, CD, AREA_M2 = 10.0, 1.05, 0.09
RELEASE = np.array([0.0, 0.0, 200.0])
VELOCITY = np.array([50.0, 0.0, 0.0])
WIND = np.array([-3.0, 5.0])
BUNDLES, INTERVAL_S, JITTER_S = 3, 1.0, 0.2
SIGMAS = {
    "wind_mps": 1.5, "wind_direction_deg": 10.0, "release_timing_s": 0.2, "release_horizontal_m": 3.0,
    "release_vertical_m": 2.0, "release_velocity_mps": 0.5, "drag_coefficient_relative": 0.05,
    "mass_relative": 0.01,
}
# The zone: west, south, east, north, m (around the nominal pattern, which runs east from about
# (173, 22) to (273, 22)).
ZONE = (140.0, 5.0, 300.0, 40.0)
SEED = 20261224


def draw(rng, shape, sigma):
    """Standard normals clamped at 4, times `sigma`."""
    return np.clip(rng.standard_normal(shape), -4.0, 4.0) * sigma


def falls(position, velocity, wind, k_drag, step):
    """Where falls from `position` at `velocity` (arrays n x 3) in winds `wind` (n x 2) with drag
    factors `k_drag` (n) land: their impact points (n x 2)."""
    n = len(position)
    state = np.concatenate([position, velocity], axis=1)
    w3 = np.concatenate([wind, np.zeros((n, 1))], axis=1)

    def rates(s, w, k):
        rel = s[:, 3:] - w
        speed = np.linalg.norm(rel, axis=1)
        acc = -(k * speed)[:, None] * rel
        acc[:, 2] -= G
        return np.concatenate([s[:, 3:], acc], axis=1)

    impact = np.full((n, 2), np.nan)
    falling = np.ones(n, dtype=bool)
    while falling.any():
        s, w, k = state[falling], w3[falling], k_drag[falling]
        k1 = rates(s, w, k)
        k2 = rates(s + 0.5 * step * k1, w, k)
        k3 = rates(s + 0.5 * step * k2, w, k)
        k4 = rates(s + step * k3, w, k)
        new = s + step / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
        landed = new[:, 2] <= 0.0
        if landed.any():
            a, b = s[landed], new[landed]
            fa, fb = k1[landed], rates(b, w[landed], k[landed])
            # Cubic Hermite over the step, in theta in [0, 1]; bisect the height's root.
            lo, hi = np.zeros(len(a)), np.ones(len(a))

            def hermite(i, theta):
                h00 = 2 * theta**3 - 3 * theta**2 + 1
                h10 = theta**3 - 2 * theta**2 + theta
                h01 = -2 * theta**3 + 3 * theta**2
                h11 = theta**3 - theta**2
                return h00 * a[:, i] + h10 * step * fa[:, i] + h01 * b[:, i] + h11 * step * fb[:, i]

            for _ in range(60):
                mid = 0.5 * (lo + hi)
                above = hermite(2, mid) > 0.0
                lo = np.where(above, mid, lo)
                hi = np.where(above, hi, mid)
            theta = 0.5 * (lo + hi)
            index = np.flatnonzero(falling)[landed]
            impact[index, 0] = hermite(0, theta)
            impact[index, 1] = hermite(1, theta)
        state[falling] = new
        falling[np.flatnonzero(falling)[landed]] = False
    return impact


def run(passes, step):
    rng = np.random.default_rng(SEED)
    s = SIGMAS
    # Shared per pass.
    wind_error = draw(rng, (passes, 2), s["wind_mps"])
    turn = np.radians(draw(rng, passes, s["wind_direction_deg"]))
    timing = draw(rng, passes, s["release_timing_s"])
    offset = np.concatenate(
        [draw(rng, (passes, 2), s["release_horizontal_m"]), draw(rng, (passes, 1), s["release_vertical_m"])], axis=1
    )
    velocity_error = draw(rng, (passes, 3), s["release_velocity_mps"])
    # Per bundle.
    drag_error = draw(rng, (BUNDLES, passes), s["drag_coefficient_relative"])
    mass_error = draw(rng, (BUNDLES, passes), s["mass_relative"])
    jitter = draw(rng, (BUNDLES, passes), JITTER_S)
    jitter[0] = 0.0

    sin, cos = np.sin(turn), np.cos(turn)
    wind = np.stack([WIND[0] * cos + WIND[1] * sin, WIND[1] * cos - WIND[0] * sin], axis=1) + wind_error
    inside = np.zeros((BUNDLES, passes), dtype=bool)
    impacts = []
    for k in range(BUNDLES):
        delay = k * INTERVAL_S + timing + jitter[k]
        position = RELEASE + VELOCITY * delay[:, None] + offset
        velocity = VELOCITY + velocity_error
        k_drag = 0.5 * RHO * CD * AREA_M2 * (1.0 + drag_error[k]) / (MASS_KG * (1.0 + mass_error[k]))
        at = falls(position, velocity, wind, k_drag, step)
        impacts.append(at)
        west, south, east, north = ZONE
        inside[k] = (at[:, 0] >= west) & (at[:, 0] <= east) & (at[:, 1] >= south) & (at[:, 1] <= north)
    return inside, impacts


def share(hits):
    p = hits.mean()
    return {"probability": p, "standard_error": np.sqrt(p * (1 - p) / hits.size)}


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--step", type=float, default=0.005)
    parser.add_argument("--passes", type=int, default=10000)
    parser.add_argument("--check", action="store_true")
    args = parser.parse_args()
    inside, impacts = run(args.passes, args.step)
    each = [share(inside[k]) for k in range(BUNDLES)]
    result = {
        "python": platform.python_version(),
        "numpy": np.__version__,
        "method": f"Monte Carlo, {args.passes} passes, seed {SEED}; RK4 step {args.step} s, Hermite contact",
        "zone": {"west_m": ZONE[0], "south_m": ZONE[1], "east_m": ZONE[2], "north_m": ZONE[3]},
        "passes": args.passes,
        "probability_inside": each,
        "probability_all_inside": share(inside.all(axis=0)),
        "product_of_each": float(np.prod([e["probability"] for e in each])),
    }
    json.dump(to_builtin(result), sys.stdout, indent=2)
    print()
    if args.check:
        _, finer = run(args.passes, args.step / 2)
        moved = max(float(np.max(np.linalg.norm(a - b, axis=1))) for a, b in zip(impacts, finer))
        print(f"largest impact change at half the step: {moved:.3e} m", file=sys.stderr)
        if moved >= 1e-6:
            sys.exit(1)


if __name__ == "__main__":
    main()
