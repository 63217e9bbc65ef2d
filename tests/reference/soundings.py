"""Reference figures for two drops through measured atmospheric soundings, integrated with scipy.

What it computes
----------------
Two drops of a point mass (no parachute) through a measured sounding, the atmosphere and the
wind together:

- "humid_five_levels": five levels written as a client writes them in JSON. One level has only
  a pressure (its height is resolved), one only a height and a relative humidity (its pressure is
  resolved and the humidity converted to a dewpoint), one has no wind (interpolated).
- "perth_table": the University of Wyoming TEXT:LIST table of station 94610 YPPH, Perth Airport,
  00Z 22 March 2010 (tests/data/soundings/94610.2010032200.txt), read by this script's own parser.

The equations of motion, with the ground plane at `ground_elevation_m` above mean sea level and
the drop's geometric altitude z = ground_elevation_m + up:

    r' = v,    v' = (0, 0, -g0) - (rho(z) Cd A / (2 m)) |v - w(z)| (v - w(z)),    drift' = w(z)

integrated until up = 0, with w(z) = (east, north, 0) the sounding's wind and rho(z) its density.
For each case it prints the time of fall, the impact point and velocity, the wind drift at impact
(the integral of the wind along the fall), and the density, temperature and pressure at the
release height and at the ground, as a JSON document (indent 2, full double precision), with the
Python, numpy and scipy versions, the constants and the solver settings. For the table it also
gives the number of levels read and of rows skipped, and the levels themselves.

The sounding model (this is an independent implementation, in Python with numpy and scipy only,
of the model the service documents; it does not import or call the Rust code):

- g0 = 9.80665 m/s^2 (also the gravity of the fall), R_d = 287.05 J/(kg K), epsilon = 0.622,
  Earth radius R = 6356766 m: geopotential height h = R z / (R + z), z = R h / (R - h).
- Saturation vapour pressure (Bolton 1980): e_s(T) = 611.2 exp(17.67 Tc / (Tc + 243.5)) Pa. A
  level's vapour pressure is e_s(dewpoint), or RH/100 e_s(T) (turned into the equivalent
  dewpoint by inverting Bolton), or 0 (dry).
- Virtual temperature T_v = T / (1 - (e / p) (1 - epsilon)), density rho = p / (R_d T_v).
- Between consecutive levels the temperature, the dewpoint and the wind's east and north
  components are linear in geometric altitude (the vapour pressure itself if one end is dry).
  The wind at a level without one is interpolated (linear in z) from the levels that have one,
  held constant beyond them.
- Pressure is hydrostatic in geopotential height, d ln p / dz = -g0 / (R_d T_v) (R / (R + z))^2,
  integrated (solve_ivp DOP853, rtol = atol = 1e-13 on ln p) from each layer's lower level, and
  corrected to meet the upper level's pressure: ln p(z) = ln p_lo + I(z) + f (ln(p_hi / p_lo) -
  I(z_hi)), with I(z) the integral from z_lo and f = (z - z_lo) / (z_hi - z_lo).
  Every layer is corrected, also one with an end whose pressure was resolved (not given), as the
  service does: after the resolution each level has one pressure, and the pressure is continuous
  through it. Correcting only the layers whose two pressures were both given (the option
  --measured-only, a variant for comparison) leaves a jump at a level with a resolved pressure
  whenever the given heights and pressures are not exactly hydrostatic: at the 587 m level of
  "humid_five_levels" ln p jumps by 5.9e-4 (0.056 hPa), since the layer below starts from the
  1000 hPa level, whose height was resolved from the ground level, and the level's pressure was
  resolved from the 925 hPa level above. That moves the time of fall by 1.5 ms.
- Resolution: each level missing its height or its pressure is resolved from the nearest level
  (by list position; the lower one on a tie) that has both, stepping through the levels in
  between (in order of distance from that anchor, each from its neighbour on the anchor's
  side, which is by then resolved): a missing pressure by
  integrating the hydrostatic equation from the neighbour on the anchor's side to the level's
  height, a missing height by root-finding (brentq, xtol 1e-9 m) the height at which that
  integration reaches the level's pressure (the layer's temperature and dewpoint being linear
  between the neighbour and the trial height). The service uses the hypsometric equation with the
  log-mean virtual temperature of the two ends instead. Here that differs from the exact
  geopotential thickness by 2e-6 m (the 1000 hPa level) and 1.5e-4 m (the 587 m level); --check
  prints it.
- The falls here stay inside the span of the levels (the script fails if not): the service's
  standard lapse rate beyond the ends is not implemented.

Integration of the fall: scipy.integrate.solve_ivp, method DOP853, rtol = atol = 1e-12, layer by
layer: the crossing of each level below the release is a terminal event (direction -1) that ends
a segment, so that no step crosses a kink of the temperature or wind profile; the ground is a
terminal event (direction -1) too. The density inside a layer comes from the dense output of the
layer's ln p integration (its error is ~1e-13 relative). That integration reaches MARGIN = 150 m
beyond the layer's levels (its linear profiles continued), and the fall's steps are at most
MAX_STEP_S = 1.5 s long, so the stages of a step that ends past a level still see a smooth
right-hand side.

How to run
----------
    python3 tests/reference/soundings.py > tests/reference/soundings.json

Options (for self-checks, not needed to regenerate the JSON):
    --rtol X --atol Y    other solver tolerances of the fall (default 1e-12, 1e-12)
    --measured-only      correct only the layers whose two pressures were given (see above)
    --check              also recompute with rtol 1e-11; in one piece without the layer events
                         (steps across the profile's kinks); with method Radau; with the pressure
                         integrated to 1e-11 instead of 1e-13; with the pressure integrated by
                         adaptive quadrature instead (scipy.integrate.quad, Gauss-Kronrod, on a
                         fixed-point iteration for the weak dependence of T_v on p: a different
                         method); and with the other correction rule (--measured-only, a model
                         variant, not gated). It reports
                         the largest differences on stderr, with physical checks (the measured
                         pressures against the hydrostatic integration, the resolved levels
                         against the hypsometric equation, the continuity of the pressure), exit
                         status 1 if the rtol 1e-11 run, the one-piece run or the quadrature run
                         moves a time by 1e-6 s or a length by 1e-4 m or more, or if the pressure
                         jumps by more than 1e-12 (relative) at a level.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import sys
import time

import numpy as np
import scipy
from scipy.integrate import quad, solve_ivp
from scipy.optimize import brentq

from common import to_builtin

G0 = 9.80665  # m/s^2: standard gravity, the geopotential's and the fall's
R_D = 287.05  # J/(kg K), dry air
EPSILON = 0.622  # ratio of the gas constants of dry air and water vapour
EARTH_RADIUS = 6356766.0  # m, for geopotential height
ZERO_C = 273.15  # K
BOLTON_E0, BOLTON_A, BOLTON_B = 611.2, 17.67, 243.5  # Pa, -, deg C
MPS_PER_KNOT = 1852.0 / 3600.0
# Each layer's pressure is integrated this far beyond its levels (its profile continued
# linearly), so that the right-hand side stays smooth over the trial steps of the fall that end
# beyond the layer (the fall's steps are at most MAX_STEP_S long, 80 m at these speeds).
MARGIN = 150.0  # m
MAX_STEP_S = 1.5

HERE = os.path.dirname(os.path.abspath(__file__))
PERTH_TABLE = os.path.join(HERE, "..", "data", "soundings", "94610.2010032200.txt")
PERTH_TABLE_NAME = "tests/data/soundings/94610.2010032200.txt"

# ---------------------------------------------------------------------------------------------
# Thermodynamics
# ---------------------------------------------------------------------------------------------


def geometric(h):
    """Geometric altitude of geopotential height h, m."""
    return EARTH_RADIUS * h / (EARTH_RADIUS - h)


def geopotential(z):
    return EARTH_RADIUS * z / (EARTH_RADIUS + z)


def saturation_vapour_pressure(t_c):
    """Bolton (1980), Pa, of a temperature in deg C."""
    return BOLTON_E0 * math.exp(BOLTON_A * t_c / (t_c + BOLTON_B))


def dewpoint_of_vapour_pressure(e):
    """The inverse of Bolton's formula: the temperature (deg C) at which e is saturated."""
    a = math.log(e / BOLTON_E0)
    return BOLTON_B * a / (BOLTON_A - a)


def virtual_temperature(t_k, e, p):
    return t_k / (1.0 - (e / p) * (1.0 - EPSILON))


def dlnp_dz(z, p, t_k, e):
    """d ln p / dz, hydrostatic in geopotential height."""
    s = EARTH_RADIUS / (EARTH_RADIUS + z)
    return -G0 / (R_D * virtual_temperature(t_k, e, p)) * s * s


# ---------------------------------------------------------------------------------------------
# Levels and layers
# ---------------------------------------------------------------------------------------------


class Level:
    """A level: z geometric altitude (m) or None, p pressure (Pa) or None, t_c (deg C), td_c
    dewpoint (deg C) or None (dry), wind (east, north) m/s or None; which of z, p were given."""

    def __init__(self, z, p, t_c, td_c, wind):
        self.z, self.p, self.t_c, self.td_c, self.wind = z, p, t_c, td_c, wind
        self.z_given, self.p_given = z is not None, p is not None

    def vapour_pressure(self):
        return 0.0 if self.td_c is None else saturation_vapour_pressure(self.td_c)


def level_from_json(level):
    """A level written as the service's JSON (altitude_msl_m geometric, pressure_hpa, ...)."""
    t_c = level["temperature_c"]
    if "dewpoint_c" in level:
        td_c = level["dewpoint_c"]
    elif "relative_humidity_percent" in level:
        td_c = dewpoint_of_vapour_pressure(level["relative_humidity_percent"] / 100.0 * saturation_vapour_pressure(t_c))
    else:
        td_c = None
    wind = None
    if "wind_speed_mps" in level:
        s, d = level["wind_speed_mps"], math.radians(level["wind_from_deg"])
        wind = (-s * math.sin(d), -s * math.cos(d))
    p = level.get("pressure_hpa")
    return Level(level.get("altitude_msl_m"), None if p is None else 100.0 * p, t_c, td_c, wind)


class Profile:
    """Temperature and vapour pressure between two levels, linear in z (the dewpoint when both
    ends are humid, the vapour pressure itself when one end is dry)."""

    def __init__(self, z0, t0, td0, z1, t1, td1):
        self.z0, self.z1 = z0, z1
        self.t0, self.t1, self.td0, self.td1 = t0, t1, td0, td1
        self.e0 = 0.0 if td0 is None else saturation_vapour_pressure(td0)
        self.e1 = 0.0 if td1 is None else saturation_vapour_pressure(td1)

    def fraction(self, z):
        return (z - self.z0) / (self.z1 - self.z0)

    def temperature_c(self, z):
        return self.t0 + (self.t1 - self.t0) * self.fraction(z)

    def vapour_pressure(self, z):
        f = self.fraction(z)
        if self.td0 is not None and self.td1 is not None:
            return saturation_vapour_pressure(self.td0 + (self.td1 - self.td0) * f)
        return self.e0 + (self.e1 - self.e0) * f

    def rhs(self, z, y):
        return [dlnp_dz(z, math.exp(y[0]), self.temperature_c(z) + ZERO_C, self.vapour_pressure(z))]


class Settings:
    """How the pressure is integrated: 'ivp' (solve_ivp DOP853 at `tol`) or 'quad'."""

    def __init__(self, pressure_tol=1e-13, pressure_method="ivp", correct_resolved=True):
        self.pressure_tol = pressure_tol
        self.pressure_method = pressure_method
        self.correct_resolved = correct_resolved


def lnp_function(profile, z_from, lnp_from, a, b, settings):
    """ln p as a function of z on [a, b] (a <= z_from <= b), where it is lnp_from at z_from,
    through `profile` (continued linearly beyond its levels)."""
    if settings.pressure_method == "quad":
        return lnp_quad(profile, z_from, lnp_from, a, b)
    pieces = []
    for end in (a, b):
        if end == z_from:
            pieces.append(None)
            continue
        sol = solve_ivp(
            profile.rhs,
            (z_from, end),
            [lnp_from],
            method="DOP853",
            rtol=settings.pressure_tol,
            atol=settings.pressure_tol,
            dense_output=True,
        )
        if sol.status != 0:
            raise RuntimeError(f"pressure integration failed: {sol.message}")
        pieces.append(sol.sol)
    below, above = pieces

    def at(z):
        if z == z_from:
            return lnp_from
        piece = above if z > z_from else below
        return float(piece(z)[0])

    return at


def integrate_lnp(profile, z_from, lnp_from, z_to, settings):
    """ln p at z_to, from lnp_from at z_from."""
    if z_to == z_from:
        return lnp_from
    return lnp_function(profile, z_from, lnp_from, min(z_from, z_to), max(z_from, z_to), settings)(z_to)


def lnp_quad(profile, z_from, lnp_from, a, b):
    """The same by a different method. The vapour term makes d ln p / dz depend on p, weakly
    (e / p ~ 2 %): iterate ln p = ln p_from + integral of d ln p / dz at the previous iterate's p
    (adaptive Gauss-Kronrod quadrature, quad, epsabs = epsrel = 1e-14), the previous iterate
    represented by its Chebyshev interpolant on [a, b], to a fixed point."""
    nodes = 32
    x = np.cos(np.pi * (np.arange(nodes) + 0.5) / nodes)  # Chebyshev points on [-1, 1]
    zs = 0.5 * (a + b) + 0.5 * (b - a) * x

    def to_x(z):
        return (2.0 * z - (a + b)) / (b - a)

    def integral(cheb, z):
        def integrand(zz):
            p = math.exp(cheb(to_x(zz)))
            return dlnp_dz(zz, p, profile.temperature_c(zz) + ZERO_C, profile.vapour_pressure(zz))

        return lnp_from + quad(integrand, z_from, z, epsabs=1e-14, epsrel=1e-14, limit=200)[0]

    lnp = np.full(nodes, lnp_from)
    cheb = np.polynomial.chebyshev.Chebyshev.fit(x, lnp, nodes - 1)
    for _ in range(40):
        new = np.array([integral(cheb, z) for z in zs])
        change = np.max(np.abs(new - lnp))
        lnp = new
        cheb = np.polynomial.chebyshev.Chebyshev.fit(x, lnp, nodes - 1)
        if change < 1e-15:
            break
    else:
        raise RuntimeError("the fixed point did not converge")
    return lambda z, c=cheb: integral(c, z)


def profile_between(a, b):
    return Profile(a.z, a.t_c, a.td_c, b.z, b.t_c, b.td_c)


def resolve(levels, settings):
    """Fills each level's missing height or pressure from the nearest level (by list position)
    that has both, stepping through the levels in between. Returns a description per resolved
    level (for the JSON and the checks)."""
    anchors = [i for i, l in enumerate(levels) if l.z is not None and l.p is not None]
    if not anchors:
        raise ValueError("no level has both a height and a pressure")
    missing = [i for i, l in enumerate(levels) if l.z is None or l.p is None]

    def nearest(i):
        # The lower position on a tie.
        return min(anchors, key=lambda a: (abs(a - i), a))

    notes = []
    # In order of distance from its anchor: the neighbour towards the anchor is resolved first.
    for i in sorted(missing, key=lambda i: abs(nearest(i) - i)):
        a = nearest(i)
        j = i - 1 if a < i else i + 1  # the neighbour on the anchor's side
        n, l = levels[j], levels[i]
        assert n.z is not None and n.p is not None
        if l.p is None:
            lo, hi = (n, l) if j < i else (l, n)
            prof = profile_between(lo, hi)
            lnp = integrate_lnp(prof, n.z, math.log(n.p), l.z, settings)
            l.p = math.exp(lnp)
            notes.append({"level": i, "from_level": j, "resolved": "pressure_hpa", "value": l.p / 100.0})
        else:
            target = math.log(l.p)

            def miss(z):
                lo, hi = (Level(n.z, n.p, n.t_c, n.td_c, None), Level(z, None, l.t_c, l.td_c, None))
                if j > i:
                    lo, hi = hi, lo
                prof = profile_between(lo, hi)
                return integrate_lnp(prof, n.z, math.log(n.p), z, settings) - target

            guess = n.z + hypsometric_thickness(n.p, n.t_c, n.td_c, l.p, l.t_c, l.td_c)
            step = 50.0
            bracket = (guess - step, guess + step)
            if miss(bracket[0]) * miss(bracket[1]) > 0:
                raise RuntimeError(f"level {i}: no height bracketed near {guess} m")
            l.z = brentq(miss, *bracket, xtol=1e-9, rtol=4 * np.finfo(float).eps, maxiter=200)
            notes.append({"level": i, "from_level": j, "resolved": "altitude_msl_m", "value": l.z})
    return notes


def hypsometric_thickness(p0, t0_c, td0_c, p1, t1_c, td1_c):
    """Geopotential thickness between two pressures by the hypsometric equation with the log-mean
    virtual temperature of the ends, R_d Tv ln(p0 / p1) / g0: the service's method of resolving
    a level, compared in the checks, and (taken as geometric) the root-finder's first guess."""
    tv0 = virtual_temperature(t0_c + ZERO_C, 0.0 if td0_c is None else saturation_vapour_pressure(td0_c), p0)
    tv1 = virtual_temperature(t1_c + ZERO_C, 0.0 if td1_c is None else saturation_vapour_pressure(td1_c), p1)
    tv = tv0 if abs(tv1 - tv0) < 1e-12 else (tv1 - tv0) / math.log(tv1 / tv0)
    return R_D * tv * math.log(p0 / p1) / G0


class Sounding:
    """Levels resolved and ordered by altitude; the layers' pressure; the wind."""

    def __init__(self, levels, settings):
        self.resolution = resolve(levels, settings)
        zs = [l.z for l in levels]
        if any(b <= a for a, b in zip(zs, zs[1:])):
            raise ValueError("levels not strictly rising")
        self.levels = levels
        self.z = np.array(zs)
        self.layers = []
        self.mismatch = []  # per layer: ln(p_hi / p_lo) - I(z_hi), and whether it is corrected
        for k, (lo, hi) in enumerate(zip(levels, levels[1:])):
            prof = profile_between(lo, hi)
            lnp_lo = math.log(lo.p)
            at = lnp_function(prof, lo.z, lnp_lo, lo.z - MARGIN, hi.z + MARGIN, settings)
            end = at(hi.z)
            corrected = (lo.p_given and hi.p_given) or settings.correct_resolved
            delta = (math.log(hi.p) - end) if corrected else 0.0
            self.mismatch.append({"layer": k, "corrected": bool(corrected), "ln_p_mismatch": math.log(hi.p) - end})
            self.layers.append((prof, lnp_lo, at, delta))
        winds = [(l.z, l.wind) for l in levels if l.wind is not None]
        self.wind_z = np.array([z for z, _ in winds])
        self.wind_e = np.array([w[0] for _, w in winds])
        self.wind_n = np.array([w[1] for _, w in winds])

    def layer_of(self, z):
        # A trial step of the integrator may end a little below the ground (the lowest level
        # here): the lowest layer's profile continued there. The fall itself is checked to stay
        # inside the levels.
        if z < self.z[0] - MARGIN or z > self.z[-1] + 1e-9:
            raise ValueError(f"altitude {z} m outside the sounding ({self.z[0]} to {self.z[-1]} m)")
        k = int(np.searchsorted(self.z, z, side="right")) - 1
        return min(max(k, 0), len(self.layers) - 1)

    def air(self, z, layer=None):
        """(density kg/m^3, temperature deg C, pressure Pa) at altitude z, in `layer` (its index;
        default the one holding z)."""
        k = self.layer_of(z) if layer is None else layer
        prof, lnp_lo, at, delta = self.layers[k]
        if not (prof.z0 - MARGIN <= z <= prof.z1 + MARGIN):
            raise RuntimeError(f"altitude {z} m beyond the margin of layer {k}")
        lnp = at(z) + prof.fraction(z) * delta
        p = math.exp(lnp)
        t_c = prof.temperature_c(z)
        tv = virtual_temperature(t_c + ZERO_C, prof.vapour_pressure(z), p)
        return p / (R_D * tv), t_c, p

    def wind(self, z):
        return float(np.interp(z, self.wind_z, self.wind_e)), float(np.interp(z, self.wind_z, self.wind_n))


# ---------------------------------------------------------------------------------------------
# The Wyoming table
# ---------------------------------------------------------------------------------------------


def parse_wyoming(text):
    """The TEXT:LIST table: columns by position (each name right-aligned over its 7-character
    column), rows from below the header's rule until the first line that is not a data row.
    Returns (levels as the service's JSON, number of rows skipped for want of TEMP)."""
    lines = text.split("\n")
    header = next(i for i, line in enumerate(lines) if line.split()[:3] == ["PRES", "HGHT", "TEMP"])
    names = lines[header].split()
    width = 7
    assert lines[header].rstrip() == "".join(name.rjust(width) for name in names), "not 7-character columns"
    column = {name: (k * width, (k + 1) * width) for k, name in enumerate(names)}
    assert set(lines[header + 2].strip()) == {"-"}, "no rule below the units"

    def is_row(line):
        fields = [line[k * width : (k + 1) * width].strip() for k in range(len(names))]
        if not line.strip() or len(line.rstrip()) > width * len(names):
            return False
        try:
            [float(f) for f in fields if f]
        except ValueError:
            return False
        return True

    levels, skipped = [], 0
    for line in lines[header + 3 :]:
        if not is_row(line):
            break

        def field(name):
            a, b = column[name]
            text = line[a:b].strip()
            return float(text) if text else None

        pres, hght, temp, dwpt = field("PRES"), field("HGHT"), field("TEMP"), field("DWPT")
        drct, sknt = field("DRCT"), field("SKNT")
        if temp is None:
            skipped += 1
            continue
        level = {}
        if pres is not None:
            level["pressure_hpa"] = pres
        if hght is not None:
            level["altitude_msl_m"] = round(geometric(hght), 3)
        level["temperature_c"] = temp
        if dwpt is not None:
            level["dewpoint_c"] = dwpt
        elif field("RELH") is not None:
            level["relative_humidity_percent"] = field("RELH")
        if drct is not None and sknt is not None:
            level["wind_speed_mps"] = round(sknt * MPS_PER_KNOT, 3)
            level["wind_from_deg"] = 0.0 if drct == 360.0 else drct
        levels.append(level)
    return levels, skipped


# ---------------------------------------------------------------------------------------------
# The fall
# ---------------------------------------------------------------------------------------------

# State: east, north, up (m), v_east, v_north, v_up (m/s), drift_east, drift_north (m).
E, N, U, VE, VN, VU, DE, DN = range(8)


def fall(case, settings, rtol, atol, method="DOP853", by_layer=True):
    sounding = Sounding([level_from_json(l) for l in case["levels"]], settings)
    ground = case["ground_elevation_m"]
    k_area = case["drag_coefficient"] * case["reference_area_m2"] / (2.0 * case["mass_kg"])
    z_release = ground + case["release_up_m"]
    if not (sounding.z[0] <= ground and z_release <= sounding.z[-1]):
        raise ValueError(f"the fall ({ground} to {z_release} m) leaves the sounding ({sounding.z[0]} to {sounding.z[-1]} m)")
    stats = {"evaluations": 0, "segments": 0}

    def rhs_in(layer):
        def rhs(t, y):
            stats["evaluations"] += 1
            z = ground + y[U]
            we, wn = sounding.wind(z)
            rho = sounding.air(z, layer)[0]
            re, rn, ru = y[VE] - we, y[VN] - wn, y[VU]
            k = rho * k_area * math.sqrt(re * re + rn * rn + ru * ru)
            return [y[VE], y[VN], y[VU], -k * re, -k * rn, -G0 - k * ru, we, wn]

        return rhs

    y = np.array([0.0, 0.0, case["release_up_m"], *case["release_velocity"], 0.0, 0.0])
    t = 0.0
    horizon = 1.0e5
    # The layer boundaries below the release, highest first, down to the ground.
    layer = sounding.layer_of(z_release)
    while True:
        stats["segments"] += 1
        floor_z = max(sounding.z[layer], ground) if by_layer else ground

        def bottom(t, y, f=floor_z - ground):
            return y[U] - f

        bottom.terminal, bottom.direction = True, -1.0

        def top(t, y, c=(sounding.z[layer + 1] - ground) if by_layer else None):
            return (c - y[U]) if c is not None else 1.0

        top.terminal, top.direction = True, -1.0
        sol = solve_ivp(
            rhs_in(layer if by_layer else None),
            (t, t + horizon),
            y,
            method=method,
            rtol=rtol,
            atol=atol,
            max_step=MAX_STEP_S,
            events=[bottom, top],
        )
        if sol.status < 0:
            raise RuntimeError(f"solve_ivp failed: {sol.message}")
        if len(sol.t_events[1]):
            raise RuntimeError("the drop rose through the top of its layer (not handled)")
        if not len(sol.t_events[0]):
            raise RuntimeError("the drop did not reach the bottom of its layer")
        t, y = sol.t_events[0][0], sol.y_events[0][0].copy()
        if floor_z <= ground:
            y[U] = 0.0 if abs(y[U]) < 1e-9 else y[U]
            break
        y[U] = floor_z - ground  # exactly on the level (the event's root is within 1e-12 m)
        layer -= 1
    if ground < sounding.z[0] - 1e-9:
        raise ValueError("the fall left the sounding below its lowest level")

    def air_out(z):
        rho, t_c, p = sounding.air(z)
        return {"altitude_msl_m": z, "density_kg_m3": rho, "temperature_c": t_c, "pressure_hpa": p / 100.0}

    result = {
        "time_of_fall_s": t,
        "impact": {"east_m": y[E], "north_m": y[N]},
        "impact_velocity": {"east_mps": y[VE], "north_mps": y[VN], "up_mps": y[VU]},
        "drift": {"east_m": y[DE], "north_m": y[DN]},
        "air": {"release": {"up_m": case["release_up_m"], **air_out(z_release)}, "ground": {"up_m": 0.0, **air_out(ground)}},
    }
    return result, sounding, stats


# ---------------------------------------------------------------------------------------------
# The two cases
# ---------------------------------------------------------------------------------------------

HUMID_FIVE_LEVELS = [
    {"pressure_hpa": 1014.0, "altitude_msl_m": 20.0, "temperature_c": 22.0, "dewpoint_c": 18.2, "wind_speed_mps": 3.6, "wind_from_deg": 115.0},
    {"pressure_hpa": 1000.0, "temperature_c": 20.6, "dewpoint_c": 18.1, "wind_speed_mps": 5.1, "wind_from_deg": 100.0},
    {"altitude_msl_m": 587.0, "temperature_c": 17.4, "relative_humidity_percent": 99.0, "wind_speed_mps": 8.2, "wind_from_deg": 70.0},
    {"pressure_hpa": 925.0, "altitude_msl_m": 806.1, "temperature_c": 16.4, "dewpoint_c": 16.3},
    {"pressure_hpa": 896.0, "altitude_msl_m": 1077.2, "temperature_c": 15.0, "dewpoint_c": 15.0, "wind_speed_mps": 10.3, "wind_from_deg": 53.0},
]


def cases():
    with open(PERTH_TABLE, encoding="ascii") as f:
        perth_levels, perth_skipped = parse_wyoming(f.read())
    return {
        "humid_five_levels": {
            "levels": HUMID_FIVE_LEVELS,
            "ground_elevation_m": 20.0,
            "release_up_m": 800.0,
            "release_velocity": (30.0, 0.0, 0.0),
            "mass_kg": 10.0,
            "drag_coefficient": 1.05,
            "reference_area_m2": 0.09,
        },
        "perth_table": {
            "table": PERTH_TABLE_NAME,
            "levels_read": len(perth_levels),
            "skipped_rows": perth_skipped,
            "levels": perth_levels,
            "ground_elevation_m": 20.0,
            "release_up_m": 1500.0,
            "release_velocity": (40.0, 0.0, 0.0),
            "mass_kg": 25.0,
            "drag_coefficient": 0.8,
            "reference_area_m2": 0.2,
        },
    }


def compute(settings, rtol, atol, method="DOP853", by_layer=True):
    out, details = {}, {}
    for name, case in cases().items():
        result, sounding, stats = fall(case, settings, rtol, atol, method, by_layer)
        if "levels_read" in case:
            result = {"levels_read": case["levels_read"], "skipped_rows": case["skipped_rows"], **result}
        out[name] = result
        details[name] = (sounding, stats)
    return out, details


def describe_inputs():
    out = {}
    for name, case in cases().items():
        d = {k: v for k, v in case.items() if k not in ("release_up_m", "release_velocity", "levels")}
        d["release"] = {
            "position": {"east_m": 0.0, "north_m": 0.0, "up_m": case["release_up_m"]},
            "velocity": dict(zip(("east_mps", "north_mps", "up_mps"), case["release_velocity"])),
        }
        d["levels"] = case["levels"]
        out[name] = d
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
    """Largest |a - b| over times (_s), lengths (_m) and the others (velocities, air)."""
    fb = dict(flatten(b))
    worst = {"time_s": (0.0, ""), "length_m": (0.0, ""), "velocity_mps": (0.0, ""), "air (relative)": (0.0, "")}
    for key, value in flatten(a):
        diff = abs(value - fb[key])
        if key.endswith("_s"):
            kind = "time_s"
        elif key.endswith("_m"):
            kind = "length_m"
        elif key.endswith("_mps"):
            kind = "velocity_mps"
        else:
            kind = "air (relative)"
            diff /= max(abs(value), 1.0)
        if diff > worst[kind][0]:
            worst[kind] = (diff, key)
    return worst


def check(reference, details, rtol, atol, base):
    ok = True
    cr = base.correct_resolved
    variants = [
        ("DOP853 rtol=1e-11", dict(settings=base, rtol=1e-11, atol=atol), True),
        ("DOP853 in one piece (no layer events, steps across the kinks)", dict(settings=base, rtol=rtol, atol=atol, by_layer=False), True),
        ("Radau rtol=1e-10 atol=1e-10", dict(settings=base, rtol=1e-10, atol=1e-10, method="Radau"), False),
        ("pressure integrated at 1e-11", dict(settings=Settings(pressure_tol=1e-11, correct_resolved=cr), rtol=rtol, atol=atol), False),
        ("pressure by quad (fixed point, Chebyshev)", dict(settings=Settings(pressure_method="quad", correct_resolved=cr), rtol=rtol, atol=atol), True),
        ("the other correction rule (a model variant, not a convergence check)", dict(settings=Settings(correct_resolved=not cr), rtol=rtol, atol=atol), False),
    ]
    for label, kwargs, gate in variants:
        t0 = time.perf_counter()
        other, _ = compute(**kwargs)
        elapsed = time.perf_counter() - t0
        worst = largest_differences(reference, other)
        print(f"{label} ({elapsed:.1f} s):", file=sys.stderr)
        for kind, (diff, key) in worst.items():
            print(f"  max |diff| {kind:15s} {diff:.3e}  at {key}", file=sys.stderr)
        if gate and (worst["time_s"][0] >= 1e-6 or worst["length_m"][0] >= 1e-4):
            print("  FAILED", file=sys.stderr)
            ok = False
    # Physical checks.
    for name, (sounding, stats) in details.items():
        print(f"{name}: {len(sounding.levels)} levels, {stats['segments']} segments, {stats['evaluations']} evaluations", file=sys.stderr)
        for note in sounding.resolution:
            l, n = sounding.levels[note["level"]], sounding.levels[note["from_level"]]
            lo, hi = (n, l) if n.z < l.z else (l, n)
            hyps = hypsometric_thickness(lo.p, lo.t_c, lo.td_c, hi.p, hi.t_c, hi.td_c)
            exact_h = geopotential(hi.z) - geopotential(lo.z)
            print(
                f"  level {note['level']} {note['resolved']} = {note['value']!r} from level {note['from_level']}; "
                f"the hypsometric (log-mean Tv) geopotential thickness differs from the exact by {hyps - exact_h:+.3e} m",
                file=sys.stderr,
            )
        mismatches = [m for m in sounding.mismatch if m["corrected"]]
        if mismatches:
            worst = max(mismatches, key=lambda m: abs(m["ln_p_mismatch"]))
            print(
                f"  corrected layers: {len(mismatches)}, largest |ln(p_hi/p_lo) - I(z_hi)| {abs(worst['ln_p_mismatch']):.3e} (layer {worst['layer']})",
                file=sys.stderr,
            )
        for m in sounding.mismatch:
            if not m["corrected"]:
                print(f"  layer {m['layer']} not corrected: ln p mismatch at its top {m['ln_p_mismatch']:+.3e}", file=sys.stderr)
        # Continuity of the pressure at the levels (both layers' ends agree).
        jump = 0.0
        for k in range(1, len(sounding.layers)):
            z = sounding.z[k]
            jump = max(jump, abs(math.log(sounding.air(z, k - 1)[2] / sounding.air(z, k)[2])))
        print(f"  largest |ln p| jump at a level between its two layers: {jump:.3e}", file=sys.stderr)
        if cr and jump > 1e-12:
            print("  FAILED: the pressure is not continuous", file=sys.stderr)
            ok = False
        r = reference[name]
        v = r["impact_velocity"]
        print(f"  impact velocity ({v['east_mps']:.6f}, {v['north_mps']:.6f}, {v['up_mps']:.6f}) m/s", file=sys.stderr)
        # Near the ground the drop is close to its terminal velocity relative to the ground wind.
        g = r["air"]["ground"]
        case = cases()[name]
        terminal = math.sqrt(2 * case["mass_kg"] * G0 / (g["density_kg_m3"] * case["drag_coefficient"] * case["reference_area_m2"]))
        print(f"  terminal velocity in the ground air {terminal:.4f} m/s", file=sys.stderr)
    # Bolton's inverse.
    td = dewpoint_of_vapour_pressure(0.99 * saturation_vapour_pressure(17.4))
    print(f"99 % at 17.4 C: dewpoint {td!r} C (e_s(Td) / e_s(T) = {saturation_vapour_pressure(td) / saturation_vapour_pressure(17.4)!r})", file=sys.stderr)
    return ok


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rtol", type=float, default=1e-12)
    parser.add_argument("--atol", type=float, default=1e-12)
    parser.add_argument("--measured-only", action="store_true")
    parser.add_argument("--check", action="store_true")
    args = parser.parse_args()

    settings = Settings(correct_resolved=not args.measured_only)
    results, details = compute(settings, args.rtol, args.atol)
    document = {
        "description": "Reference figures of two drops through measured soundings, integrated independently "
        "of the Rust solver with scipy (tests/reference/soundings.py)",
        "versions": {"python": platform.python_version(), "numpy": np.__version__, "scipy": scipy.__version__},
        "solver": {
            "function": "scipy.integrate.solve_ivp",
            "method": "DOP853",
            "rtol": args.rtol,
            "atol": args.atol,
            "segments": "one per layer of the sounding; the crossing of each level and the ground are "
            "terminal events with direction -1",
            "pressure": "ln p integrated per layer from its lower level with solve_ivp DOP853, rtol = atol = "
            f"{settings.pressure_tol}, dense output; corrected linearly in the fraction of the layer to meet "
            "the upper level's pressure in "
            + ("every layer (given or resolved pressures)" if settings.correct_resolved else "the layers whose two pressures were given"),
            "resolution": "a missing pressure by the same integration from the neighbour towards the nearest "
            "level with both; a missing height by brentq (xtol 1e-9 m) on that integration",
        },
        "constants": {
            "gravity_mps2": G0,
            "R_dry_J_per_kg_K": R_D,
            "epsilon": EPSILON,
            "earth_radius_m": EARTH_RADIUS,
            "zero_c_K": ZERO_C,
            "bolton": {"e0_Pa": BOLTON_E0, "a": BOLTON_A, "b_C": BOLTON_B},
            "mps_per_knot": MPS_PER_KNOT,
        },
        "inputs": describe_inputs(),
        "resolved": {name: sounding.resolution for name, (sounding, _) in details.items()},
        "cases": results,
    }
    json.dump(to_builtin(document), sys.stdout, indent=2)
    sys.stdout.write("\n")
    if args.check and not check(results, details, args.rtol, args.atol, settings):
        sys.exit(1)


if __name__ == "__main__":
    main()
