"""Reference figures for two parachute drops, integrated with scipy.

What it computes
----------------
Two staged parachute drops ("static_line" and "drogue_then_main") of a point mass under gravity
and quadratic drag on its velocity through the air:

    r' = v,    v' = (0, 0, -g) - (rho(up) D(t) / (2 m)) |v - w(up)| (v - w(up)),    drift' = w(up)

with the wind w(up) horizontal (constant or layered, interpolated linearly in height and held at
the end values), the density rho constant or the ISA / US Standard Atmosphere 1976 troposphere,
and the drag area D(t) the cargo's own until the first stage opens, then growing stage by stage
by Pflanz's law D(t) = D_s + (D_k - D_s) ((t - t_s) / t_f)^j during each filling interval.
For each case it prints the time of fall, the impact point and velocity, the wind drift at
impact, and for each stage its deploy, inflation-start and full-open times and positions and its
peak drag force 0.5 rho D(t) |v - w|^2 over the filling interval, as a JSON document (indent 2),
with the Python, numpy and scipy versions and the solver settings.

This is an independent implementation, in Python with numpy and scipy only, of the model
described in the repository's README and in `src/ballistics/model/parachute.rs` (stage ordering,
triggers, line stretch, filling time, Pflanz's law). It does not import or call the Rust code;
it exists to check the Rust solver against.

Integration: scipy.integrate.solve_ivp, method DOP853, rtol = atol = 1e-12 (positions in m,
velocities in m/s), segment by segment so that no step crosses an event: time events (time
triggers, start and end of each filling) end a segment's time span exactly; height triggers and
the ground are terminal solve_ivp events with direction -1. The peak drag force of a stage is
taken on the dense output of its filling segment: 20,000 points over [t_s, t_s + t_f] (end
points included), the best refined by bounded scalar maximisation (xatol 1e-9).

How to run
----------
    python3 tests/reference/parachutes.py > tests/reference/parachutes.json

Options (for self-checks, not needed to regenerate the JSON):
    --rtol X --atol Y   other solver tolerances (default 1e-12, 1e-12)
    --check             also recompute with rtol 1e-11, with the wind extended linearly below
                        the ground (smooth through the impact) and with method Radau, and
                        report the largest differences on stderr (exit status 1 if the rtol
                        1e-11 run moves a time by 1e-6 s or a length by 1e-4 m or more)
"""

from __future__ import annotations

import argparse
import json
import math
import platform
import sys

import numpy as np
import scipy
from scipy.integrate import solve_ivp
from scipy.optimize import minimize_scalar

from common import to_builtin

G = 9.80665  # gravity, m/s^2 (also the ISA's g0)

# ---------------------------------------------------------------------------------------------
# Environment
# ---------------------------------------------------------------------------------------------

# ISA / US Standard Atmosphere 1976 troposphere, ground plane at mean sea level.
ISA_T0 = 288.15  # K
ISA_P0 = 101325.0  # Pa
ISA_LAPSE = 0.0065  # K/m
ISA_R_AIR = 287.05  # J/(kg K): the service uses one gas constant of dry air throughout
ISA_EARTH_RADIUS = 6356766.0  # m
ISA_RHO0 = ISA_P0 / (ISA_R_AIR * ISA_T0)
ISA_EXPONENT = G / (ISA_R_AIR * ISA_LAPSE) - 1.0


def isa_density(up):
    """ISA density at geometric altitude `up` (m above mean sea level), kg/m^3 (array-aware)."""
    h = ISA_EARTH_RADIUS * up / (ISA_EARTH_RADIUS + up)  # geopotential height
    t = ISA_T0 - ISA_LAPSE * h
    return ISA_RHO0 * (t / ISA_T0) ** ISA_EXPONENT


def constant_density(value):
    def rho(up):
        return value + 0.0 * np.asarray(up, dtype=float) if np.ndim(up) else value

    return rho


def wind_from(speed, from_deg):
    """(east, north) of a wind of `speed` blowing from bearing `from_deg` (clockwise from north)."""
    b = math.radians(from_deg)
    return (-speed * math.sin(b), -speed * math.cos(b))


def constant_wind(east, north):
    def w(up):
        if np.ndim(up):
            up = np.asarray(up, dtype=float)
            return np.full_like(up, east), np.full_like(up, north)
        return east, north

    return w


def layered_wind(layers, extend_below=False):
    """Layers [(up_m, speed, from_deg)], east/north interpolated linearly in height, the end values
    held below the lowest and above the highest layer. `extend_below` (a self-check only)
    continues the lowest interval's line below the lowest layer instead: the same wind above it,
    a smooth right-hand side through the ground plane."""
    layers = sorted(layers)
    ups = np.array([l[0] for l in layers], dtype=float)
    comps = np.array([wind_from(l[1], l[2]) for l in layers], dtype=float)  # (n, 2)

    def interp(up, c):
        values = comps[:, c]
        if len(ups) == 1:
            return np.full_like(np.asarray(up, dtype=float), values[0])
        out = np.interp(up, ups, values)
        if extend_below:
            slope = (values[1] - values[0]) / (ups[1] - ups[0])
            out = np.where(up < ups[0], values[0] + slope * (np.asarray(up) - ups[0]), out)
        return out

    def w(up):
        if np.ndim(up):
            return interp(up, 0), interp(up, 1)
        return float(interp(up, 0)), float(interp(up, 1))

    return w


# ---------------------------------------------------------------------------------------------
# Drag-area laws
# ---------------------------------------------------------------------------------------------


class ConstantArea:
    def __init__(self, area):
        self.area = area

    def __call__(self, t):
        return self.area + 0.0 * np.asarray(t, dtype=float) if np.ndim(t) else self.area


class PflanzArea:
    """D(t) = D_s + (D_k - D_s) ((t - t_s) / t_f)^j on [t_s, t_s + t_f] (clipped to it)."""

    def __init__(self, start, duration, area_from, area_to, exponent):
        self.start, self.duration = start, duration
        self.area_from, self.area_to, self.exponent = area_from, area_to, exponent

    def __call__(self, t):
        x = np.clip((np.asarray(t, dtype=float) - self.start) / self.duration, 0.0, 1.0)
        d = self.area_from + (self.area_to - self.area_from) * x**self.exponent
        return d if np.ndim(t) else float(d)


# ---------------------------------------------------------------------------------------------
# The fall
# ---------------------------------------------------------------------------------------------

# State: east, north, up (m), v_east, v_north, v_up (m/s), drift_east, drift_north (m).
E, N, U, VE, VN, VU, DE, DN = range(8)


class Fall:
    def __init__(self, case, rtol, atol, method="DOP853", extend_wind_below=False):
        self.case = case
        self.mass = case["mass_kg"]
        self.rho = case["density"]
        self.wind = case["wind_fn"](extend_wind_below)
        self.rtol, self.atol, self.method = rtol, atol, method
        self.area = ConstantArea(case["own_drag_area_m2"])
        self.evaluations = 0

    def rhs(self, t, y):
        self.evaluations += 1
        up = y[U]
        we, wn = self.wind(up)
        re, rn, ru = y[VE] - we, y[VN] - wn, y[VU]
        speed = math.sqrt(re * re + rn * rn + ru * ru)
        k = self.rho(up) * self.area(t) / (2.0 * self.mass) * speed
        return [y[VE], y[VN], y[VU], -k * re, -k * rn, -G - k * ru, we, wn]

    def airspeed(self, y):
        we, wn = self.wind(y[U])
        return math.sqrt((y[VE] - we) ** 2 + (y[VN] - wn) ** 2 + y[VU] ** 2)

    def drag_force(self, t, y):
        """0.5 rho(up) D(t) |v - w|^2, array-aware over columns of y."""
        we, wn = self.wind(y[U])
        v2 = (y[VE] - we) ** 2 + (y[VN] - wn) ** 2 + y[VU] ** 2
        return 0.5 * self.rho(y[U]) * self.area(t) * v2

    def segment(self, t0, y0, t1, level=None, dense=False):
        """Integrates from (t0, y0) to t1, or to the first downward crossing of `level` (a
        height trigger) or of the ground. Returns (t, y, what, solution): what is "time",
        "level" or "ground"."""

        def ground(t, y):
            return y[U]

        ground.terminal, ground.direction = True, -1.0
        events = [ground]
        if level is not None:

            def trigger(t, y):
                return y[U] - level

            trigger.terminal, trigger.direction = True, -1.0
            events.append(trigger)
        sol = solve_ivp(
            self.rhs,
            (t0, t1),
            np.asarray(y0, dtype=float),
            method=self.method,
            rtol=self.rtol,
            atol=self.atol,
            events=events,
            dense_output=dense,
        )
        if sol.status < 0:
            raise RuntimeError(f"solve_ivp failed: {sol.message}")
        for what, index in (("ground", 0), ("level", 1)):
            if index < len(sol.t_events) and len(sol.t_events[index]):
                return sol.t_events[index][0], sol.y_events[index][0].copy(), what, sol
        return sol.t[-1], sol.y[:, -1].copy(), "time", sol

    def peak_force(self, sol, t_start, t_end, points=20_000):
        """Largest drag force over [t_start, t_end] on the dense output `sol` of that segment."""
        ts = np.linspace(t_start, t_end, points)
        forces = self.drag_force(ts, sol.sol(ts))
        i = int(np.argmax(forces))
        best_t, best = ts[i], forces[i]
        lo, hi = ts[max(i - 1, 0)], ts[min(i + 1, points - 1)]
        if hi > lo:
            res = minimize_scalar(
                lambda t: -float(self.drag_force(np.array([t]), sol.sol(np.array([t])))[0]),
                bounds=(lo, hi),
                method="bounded",
                options={"xatol": 1e-9},
            )
            if -res.fun > best:
                best_t, best = float(res.x), -float(res.fun)
        # The end points of the interval, exactly.
        for t in (t_start, t_end):
            f = float(self.drag_force(np.array([t]), sol.sol(np.array([t])))[0])
            if f > best:
                best_t, best = t, f
        return best, best_t

    def run(self):
        case = self.case
        t = 0.0
        y = np.array([0.0, 0.0, case["release_up_m"], *case["release_velocity"], 0.0, 0.0])
        outcomes = []
        landed = False
        horizon = 1.0e5  # s, longer than any fall here

        for stage in case["stages"]:
            outcome = {"name": stage["name"]}
            outcomes.append(outcome)
            armed_at = t
            # Trigger.
            if "after_s" in stage:
                t_fire = max(stage["after_s"], armed_at)
                if t_fire > t:
                    t, y, what, _ = self.segment(t, y, t_fire)
                    landed = what == "ground"
            else:
                level = stage["at_up_m"]
                if y[U] > level:
                    t, y, what, _ = self.segment(t, y, t + horizon, level=level)
                    landed = what == "ground"
            if landed:
                break
            outcome["deploy_time_s"] = t
            outcome["deploy_position"] = position(y)
            # Line stretch.
            t_s = t + stage["line_stretch_s"]
            if t_s > t:
                t, y, what, _ = self.segment(t, y, t_s)
                landed = what == "ground"
                if landed:
                    break
            outcome["inflation_start_time_s"] = t
            area_start = self.area(t)
            airspeed = self.airspeed(y)
            if "filling_time_s" in stage:
                t_f = stage["filling_time_s"]
            else:
                t_f = stage["fill_constant"] * stage["nominal_diameter_m"] / airspeed
            outcome["filling_time_s"] = t_f
            # Filling.
            if t_f > 0.0:
                self.area = PflanzArea(t, t_f, area_start, stage["drag_area_m2"], stage["exponent"])
                t_start = t
                t, y, what, sol = self.segment(t, y, t + t_f, dense=True)
                peak, peak_t = self.peak_force(sol, t_start, t)
                outcome["peak_drag_force_n"] = peak
                outcome["peak_drag_force_time_s"] = peak_t
                if what == "ground":
                    landed = True
                    break
            else:
                before = float(self.drag_force(t, y))
                self.area = ConstantArea(stage["drag_area_m2"])
                outcome["peak_drag_force_n"] = max(before, float(self.drag_force(t, y)))
                outcome["peak_drag_force_time_s"] = t
            self.area = ConstantArea(stage["drag_area_m2"])
            outcome["full_open_time_s"] = t
            outcome["full_open_position"] = position(y)

        if not landed:
            t, y, what, _ = self.segment(t, y, t + horizon)
            assert what == "ground", what
        return {
            "time_of_fall_s": t,
            "impact": {"east_m": y[E], "north_m": y[N]},
            "impact_velocity": {"east_mps": y[VE], "north_mps": y[VN], "up_mps": y[VU]},
            "drift": {"east_m": y[DE], "north_m": y[DN]},
            "stages": outcomes,
        }


def position(y):
    return {"east_m": float(y[E]), "north_m": float(y[N]), "up_m": float(y[U])}


# ---------------------------------------------------------------------------------------------
# The two cases
# ---------------------------------------------------------------------------------------------


def cases():
    static_wind = wind_from(5.0, 270.0)
    return {
        "static_line": {
            "mass_kg": 100.0,
            "own_drag_area_m2": 1.0 * 0.5,
            "density": constant_density(1.225),
            "density_description": "constant 1.225 kg/m^3",
            "wind_fn": lambda extend_below: constant_wind(*static_wind),
            "wind_description": "constant 5 m/s from 270 deg",
            "release_up_m": 150.0,
            "release_velocity": (60.0, 0.0, 0.0),
            "stages": [
                {
                    "name": "cargo canopy",
                    "drag_area_m2": 2.0 * 100.0 * G / (1.225 * 7.0**2),
                    "after_s": 1.0,
                    "line_stretch_s": 0.5,
                    "filling_time_s": 1.5,
                    "exponent": 2.0,
                }
            ],
        },
        "drogue_then_main": {
            "mass_kg": 500.0,
            "own_drag_area_m2": 500.0 / 800.0,
            "density": isa_density,
            "density_description": "ISA troposphere, ground elevation 0",
            "wind_fn": lambda extend_below: layered_wind(
                [(0.0, 4.0, 200.0), (2000.0, 12.0, 250.0)], extend_below=extend_below
            ),
            "wind_description": "layers: up 0 m 4 m/s from 200 deg; up 2000 m 12 m/s from 250 deg",
            "release_up_m": 2000.0,
            "release_velocity": (40.0, 0.0, 0.0),
            "stages": [
                {
                    "name": "drogue",
                    "drag_area_m2": 0.5 * math.pi * 2.0**2 / 4.0,
                    "after_s": 0.5,
                    "line_stretch_s": 0.0,
                    "fill_constant": 6.0,
                    "nominal_diameter_m": 2.0,
                    "exponent": 1.0,
                },
                {
                    "name": "main",
                    "drag_area_m2": 2.0 * 500.0 * G / (1.225 * 8.0**2),
                    "at_up_m": 400.0,
                    "line_stretch_s": 0.8,
                    "filling_time_s": 3.0,
                    "exponent": 6.0,
                },
            ],
        },
    }


def compute(rtol, atol, method="DOP853", extend_wind_below=False):
    return {
        name: Fall(case, rtol, atol, method, extend_wind_below).run() for name, case in cases().items()
    }


def describe_inputs():
    out = {}
    for name, case in cases().items():
        out[name] = {
            "mass_kg": case["mass_kg"],
            "own_drag_area_m2": case["own_drag_area_m2"],
            "atmosphere": case["density_description"],
            "wind": case["wind_description"],
            "release": {
                "position": {"east_m": 0.0, "north_m": 0.0, "up_m": case["release_up_m"]},
                "velocity": dict(zip(("east_mps", "north_mps", "up_mps"), case["release_velocity"])),
            },
            "stages": case["stages"],
        }
    return out


# ---------------------------------------------------------------------------------------------
# Self-checks
# ---------------------------------------------------------------------------------------------


def flatten(node, prefix=""):
    if isinstance(node, dict):
        for key, value in node.items():
            yield from flatten(value, f"{prefix}/{key}")
    elif isinstance(node, list):
        for i, value in enumerate(node):
            yield from flatten(value, f"{prefix}/{i}")
    elif isinstance(node, float):
        yield prefix, node


def largest_differences(a, b):
    """Largest |a - b| over times (keys ending _s), lengths (_m) and others (velocities, forces)."""
    fb = dict(flatten(b))
    worst = {"time_s": (0.0, ""), "length_m": (0.0, ""), "other": (0.0, "")}
    for key, value in flatten(a):
        diff = abs(value - fb[key])
        kind = "time_s" if key.endswith("_s") else "length_m" if key.endswith("_m") else "other"
        if diff > worst[kind][0]:
            worst[kind] = (diff, key)
    return worst


def check(reference, rtol, atol):
    ok = True
    variants = [
        ("DOP853 rtol=1e-11", dict(rtol=1e-11, atol=atol), True),
        ("DOP853, wind extended linearly below the ground", dict(rtol=rtol, atol=atol, extend_wind_below=True), False),
        ("Radau rtol=1e-10 atol=1e-10", dict(rtol=1e-10, atol=1e-10, method="Radau"), False),
    ]
    for label, kwargs, gate in variants:
        other = compute(**kwargs)
        worst = largest_differences(reference, other)
        print(f"{label}:", file=sys.stderr)
        for kind, (diff, key) in worst.items():
            print(f"  max |diff| {kind:9s} {diff:.3e}  at {key}", file=sys.stderr)
        if gate and (worst["time_s"][0] >= 1e-6 or worst["length_m"][0] >= 1e-4):
            ok = False
    # Physical sanity: near the ground the fully open canopy descends at its rated speed in
    # sea-level air and drifts with the wind.
    for name, expected in (("static_line", (5.0, 0.0, -7.0)), ("drogue_then_main", (*wind_from(4.0, 200.0), -8.0))):
        v = reference[name]["impact_velocity"]
        got = (v["east_mps"], v["north_mps"], v["up_mps"])
        print(
            f"{name} impact velocity: (%.6f, %.6f, %.6f), expect about (%.3f, %.3f, %.3f)" % (*got, *expected),
            file=sys.stderr,
        )
    print("ISA density at 0 m: %.10f, at 2000 m: %.10f" % (isa_density(0.0), isa_density(2000.0)), file=sys.stderr)
    return ok


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rtol", type=float, default=1e-12)
    parser.add_argument("--atol", type=float, default=1e-12)
    parser.add_argument("--check", action="store_true")
    args = parser.parse_args()

    results = compute(args.rtol, args.atol)
    document = {
        "description": "Reference figures of two parachute drops, integrated independently of the "
        "Rust solver with scipy (tests/reference/parachutes.py)",
        "versions": {"python": platform.python_version(), "numpy": np.__version__, "scipy": scipy.__version__},
        "solver": {
            "function": "scipy.integrate.solve_ivp",
            "method": "DOP853",
            "rtol": args.rtol,
            "atol": args.atol,
            "segments": "one per phase; time events end a segment's span exactly, height triggers "
            "and the ground are terminal events with direction -1",
            "peak_drag_force": "max of 0.5 rho D(t) |v - w|^2 on the filling segment's dense output: "
            "20000 points over [t_s, t_s + t_f] incl. end points, refined by "
            "minimize_scalar(method='bounded', xatol=1e-9)",
        },
        "constants": {
            "gravity_mps2": G,
            "isa": {
                "T0_K": ISA_T0,
                "P0_Pa": ISA_P0,
                "lapse_K_per_m": ISA_LAPSE,
                "R_air_J_per_kg_K": ISA_R_AIR,
                "earth_radius_m": ISA_EARTH_RADIUS,
                "rho0_kg_m3": ISA_RHO0,
            },
        },
        "inputs": describe_inputs(),
        "cases": results,
    }
    json.dump(to_builtin(document), sys.stdout, indent=2)
    sys.stdout.write("\n")
    if args.check and not check(results, args.rtol, args.atol):
        sys.exit(1)


if __name__ == "__main__":
    main()
