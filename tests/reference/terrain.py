"""Reference figures for three drops onto real terrain, integrated with scipy.

What it computes
----------------
Three drops onto the SRTM 3-arc-second model `tests/data/terrain/srtm_ref.tif` (eastern
Anatolia), each released at a geodetic point with `"ground": "terrain"`:

- `slope`: a 10 kg bundle released 300 m above the terrain at 40 m/s east, toward a slope
  rising about 300 m over 400 m;
- `ridge_flank`: a 1000 kg load released 80 m above the terrain at 70 m/s toward rising ground,
  which it strikes on the flank;
- `canopy_drift`: a 100 kg load under a canopy (7 m/s rated descent, opened by timer with line
  stretch and a Pflanz filling) drifting about 55 s in a 10 m/s wind over rising terrain.

A point mass under gravity and quadratic drag on its velocity through the air (constant density
and wind), as in `parachutes.py`:

    r' = v,    v' = (0, 0, -g) - (rho D(t) / (2 m)) |v - w| (v - w)

The service's conventions, restated from the issue and `src/api/geodesy.rs`, `surface.rs`:

- The frame origin is the release's ground point; the reference elevation h0 is the terrain
  height there. `up_m` is the height above that reference plane, and a point's altitude is the
  flat-earth altitude h0 + up.
- The frame is the east-north-up tangent plane about the origin at ellipsoid height h0 (WGS84;
  the geoid separation ignored). A local point (east, north) stands over its ground point: the
  geodetic point at ellipsoid height h0 whose east and north in that tangent plane are (east,
  north). Its terrain height is the model's height at that latitude and longitude.
- The impact is the first instant the altitude equals the terrain height under the point.

The model: the script reads the GeoTIFF itself (uncompressed strips, parsed with `struct` and
numpy; ModelPixelScale, ModelTiepoint and the GeoKeyDirectory read from the tags, EPSG:4326
and PixelIsArea checked): a sample stands at its cell's centre, the tiepoint is the first cell's
outer corner, heights bilinear between the four surrounding samples. The ground point is found
with pymap3d's geodetic2enu by Newton steps on latitude and longitude (not the service's
method, which solves for the height under the tangent plane).

Integration: scipy.integrate.solve_ivp, DOP853, rtol = atol = 1e-12, max_step 0.02 s (a step
travels at most 1.4 m, the model's cells are 71 x 93 m, so no crossing hides between two
steps), phase by phase so that no step crosses a canopy event; the ground is a terminal event
(clearance h0 + up - terrain, direction -1) located by scipy's root find on the dense output.
It never imports or calls the Rust code.

How to run
----------
    python3 tests/reference/terrain.py > tests/reference/terrain.json
    python3 tests/reference/terrain.py --check > /dev/null   # convergence, on stderr; exit 1 on failure
"""

from __future__ import annotations

import argparse
import json
import math
import platform
import struct
import sys
from pathlib import Path

import numpy as np
import pymap3d
import scipy
from scipy.integrate import solve_ivp

from common import to_builtin

G = 9.80665
RHO = 1.225
MODEL = Path(__file__).resolve().parents[1] / "data" / "terrain" / "srtm_ref.tif"

# ---------------------------------------------------------------------------------------------
# The elevation model
# ---------------------------------------------------------------------------------------------

TYPES = {1: "B", 2: "s", 3: "H", 4: "I", 12: "d", 16: "Q"}
SAMPLE = {(1, 16): "i2", (2, 16): "u2", (3, 32): "f4", (2, 8): "u1", (1, 32): "i4", (2, 32): "u4"}


class GeoTiff:
    """An uncompressed, stripped, single-band GeoTIFF in EPSG:4326, PixelIsArea."""

    def __init__(self, path):
        data = Path(path).read_bytes()
        order = {b"II": "<", b"MM": ">"}[data[:2]]
        assert struct.unpack(order + "H", data[2:4])[0] == 42, "classic TIFF only"
        ifd = struct.unpack(order + "I", data[4:8])[0]
        count = struct.unpack(order + "H", data[ifd : ifd + 2])[0]
        tags = {}
        for i in range(count):
            entry = data[ifd + 2 + 12 * i : ifd + 14 + 12 * i]
            tag, kind, n = struct.unpack(order + "HHI", entry[:8])
            fmt = TYPES[kind]
            size = struct.calcsize(fmt) * n
            raw = entry[8 : 8 + size] if size <= 4 else data[struct.unpack(order + "I", entry[8:12])[0] :][:size]
            if fmt == "s":
                tags[tag] = raw.rstrip(b"\0").decode()
            else:
                tags[tag] = struct.unpack(order + fmt * n, raw)
        width, height = tags[256][0], tags[257][0]
        assert tags.get(259, (1,))[0] == 1, "uncompressed only"
        assert tags.get(277, (1,))[0] == 1, "one band only"
        dtype = np.dtype(order + SAMPLE[(tags.get(339, (1,))[0], tags[258][0])])
        strips = [np.frombuffer(data, dtype, c // dtype.itemsize, o) for o, c in zip(tags[273], tags[279])]
        self.z = np.concatenate(strips)[: width * height].reshape(height, width).astype(float)
        self.nodata = float(tags[42113]) if 42113 in tags else None
        keys = tags[34735]
        geokeys = {keys[4 + 4 * k]: keys[4 + 4 * k + 3] for k in range(keys[3]) if keys[4 + 4 * k + 1] == 0}
        assert geokeys.get(1024) == 2, "geographic model type"
        assert geokeys.get(2048) == 4326, "EPSG:4326"
        assert geokeys.get(1025, 1) == 1, "PixelIsArea"
        self.step_lon, self.step_lat = tags[33550][0], tags[33550][1]
        i, j, _, lon, lat, _ = tags[33922][:6]
        # The outer corner of cell (0, 0); the sample of cell (r, c) stands at its centre.
        self.west = lon - i * self.step_lon
        self.north = lat + j * self.step_lat
        self.shape = (height, width)

    def height(self, lat, lon):
        """Bilinear height at (lat, lon), degrees; raises outside the samples' centres."""
        x = (lon - self.west) / self.step_lon - 0.5
        y = (self.north - lat) / self.step_lat - 0.5
        c, r = math.floor(x), math.floor(y)
        if not (0 <= c < self.shape[1] - 1 and 0 <= r < self.shape[0] - 1):
            raise ValueError(f"({lat}, {lon}) is not inside the model")
        fx, fy = x - c, y - r
        z00, z10 = self.z[r, c], self.z[r, c + 1]
        z01, z11 = self.z[r + 1, c], self.z[r + 1, c + 1]
        if self.nodata is not None and self.nodata in (z00, z10, z01, z11):
            raise ValueError(f"({lat}, {lon}) is void")
        return z00 * (1 - fx) * (1 - fy) + z10 * fx * (1 - fy) + z01 * (1 - fx) * fy + z11 * fx * fy


# ---------------------------------------------------------------------------------------------
# The local frame
# ---------------------------------------------------------------------------------------------

WGS84_A = 6378137.0
WGS84_E2 = 6.69437999014e-3


class Frame:
    """The east-north-up tangent plane about (lat0, lon0) at ellipsoid height h0."""

    def __init__(self, lat0, lon0, h0):
        self.lat0, self.lon0, self.h0 = lat0, lon0, h0
        w = 1.0 - WGS84_E2 * math.sin(math.radians(lat0)) ** 2
        prime = WGS84_A / math.sqrt(w)
        meridian = prime * (1.0 - WGS84_E2) / w
        # Metres per degree at the origin: the fixed Jacobian of the Newton steps below.
        self.per_lat = math.radians(1.0) * (meridian + h0)
        self.per_lon = math.radians(1.0) * (prime + h0) * math.cos(math.radians(lat0))

    def local(self, lat, lon):
        e, n, _ = pymap3d.geodetic2enu(lat, lon, self.h0, self.lat0, self.lon0, self.h0, deg=True)
        return e, n

    def ground_point(self, east, north):
        """(lat, lon) of the point at height h0 whose tangent-plane east and north are given."""
        lat, lon = self.lat0 + north / self.per_lat, self.lon0 + east / self.per_lon
        for _ in range(30):
            e, n = self.local(lat, lon)
            de, dn = east - e, north - n
            # ECEF coordinates of 6.4e6 m carry about 1e-9 m of rounding.
            if abs(de) < 1e-8 and abs(dn) < 1e-8:
                return lat, lon
            lat += dn / self.per_lat
            lon += de / self.per_lon
        raise RuntimeError(f"ground point of ({east}, {north}) did not converge")


# ---------------------------------------------------------------------------------------------
# The fall
# ---------------------------------------------------------------------------------------------

E, N, U, VE, VN, VU = range(6)


def wind_from(speed, from_deg):
    b = math.radians(from_deg)
    return (-speed * math.sin(b), -speed * math.cos(b))


class Fall:
    def __init__(self, case, dem, rtol, atol, max_step):
        self.case, self.dem = case, dem
        self.rtol, self.atol, self.max_step = rtol, atol, max_step
        lat0, lon0 = case["release"]["lat_deg"], case["release"]["lon_deg"]
        self.h0 = dem.height(lat0, lon0)
        self.frame = Frame(lat0, lon0, self.h0)
        self.mass = case["mass_kg"]
        self.wind = wind_from(*case["wind"]) if case.get("wind") else (0.0, 0.0)

    def terrain(self, east, north):
        """Terrain height MSL under the local point."""
        return self.dem.height(*self.frame.ground_point(east, north))

    def clearance(self, t, y):
        return self.h0 + y[U] - self.terrain(y[E], y[N])

    def segment(self, t0, y0, t1, area):
        m, (we, wn) = self.mass, self.wind

        def rhs(t, y):
            re, rn, ru = y[VE] - we, y[VN] - wn, y[VU]
            k = RHO * area(t) / (2.0 * m) * math.sqrt(re * re + rn * rn + ru * ru)
            return [y[VE], y[VN], y[VU], -k * re, -k * rn, -G - k * ru]

        ground = lambda t, y: self.clearance(t, y)  # noqa: E731
        ground.terminal, ground.direction = True, -1.0
        sol = solve_ivp(rhs, (t0, t1), y0, method="DOP853", rtol=self.rtol, atol=self.atol,
                        max_step=self.max_step, events=[ground])
        if sol.status < 0:
            raise RuntimeError(sol.message)
        if len(sol.t_events[0]):
            return sol.t_events[0][0], sol.y_events[0][0], True
        return sol.t[-1], sol.y[:, -1], False

    def run(self):
        case = self.case
        release = case["release"]
        y = np.array([0.0, 0.0, release["up_m"], *release["velocity"]], dtype=float)
        assert self.clearance(0.0, y) > 0.0
        t, own = 0.0, case["drag_area_m2"]
        area = lambda t: own  # noqa: E731
        landed = False
        canopy = case.get("canopy")
        if canopy:
            # Timer, then line stretch, then Pflanz filling from the cargo's own drag area to the
            # canopy's: D = D_s + (D_k - D_s) ((t - t_s) / t_f)^j; then the canopy's alone.
            t_s = canopy["deploy_after_s"] + canopy["line_stretch_s"]
            t_f, j = canopy["inflation_time_s"], canopy["inflation_exponent"]
            full = 2.0 * self.mass * G / (RHO * canopy["rate_of_descent_mps"] ** 2)
            t, y, landed = self.segment(t, y, t_s, area)
            if not landed:
                filling = lambda s: own + (full - own) * ((s - t_s) / t_f) ** j  # noqa: E731
                t, y, landed = self.segment(t, y, t_s + t_f, filling)
            area = lambda s: full  # noqa: E731
        if not landed:
            t, y, landed = self.segment(t, y, t + 1.0e4, area)
        assert landed
        lat, lon = self.frame.ground_point(y[E], y[N])
        terrain = self.dem.height(lat, lon)
        return {
            "time_of_fall_s": t,
            "impact": {
                "east_m": y[E],
                "north_m": y[N],
                "up_m": y[U],
                "altitude_msl_m": self.h0 + y[U],
                "lat_deg": lat,
                "lon_deg": lon,
            },
            "impact_velocity": {"east_mps": y[VE], "north_mps": y[VN], "up_mps": y[VU]},
            "reference_elevation_m": self.h0,
            "impact_terrain_msl_m": terrain,
        }


# ---------------------------------------------------------------------------------------------
# The cases: the physics above, and the request that states it to the service
# ---------------------------------------------------------------------------------------------


def cell(r, c):
    """A point inside cell (r, c) of the model, off its centre (degrees)."""
    return 40.0 - (r + 0.3) / 1200.0, 40.0 + (c + 0.7) / 1200.0


def cases():
    slope, ridge, drift = cell(770, 580), cell(760, 420), cell(490, 400)
    return {
        "slope": {
            "mass_kg": 10.0,
            "drag_area_m2": 1.05 * 0.09,
            "release": {"lat_deg": slope[0], "lon_deg": slope[1], "up_m": 300.0, "velocity": (40.0, 0.0, 0.0)},
            "request": {
                "release": {"position": {"lat_deg": slope[0], "lon_deg": slope[1], "up_m": 300},
                            "velocity": {"east_mps": 40, "north_mps": 0, "up_mps": 0}},
                "cargo": {"mass_kg": 10, "drag_coefficient": 1.05, "reference_area_m2": 0.09},
            },
        },
        "ridge_flank": {
            "mass_kg": 1000.0,
            "drag_area_m2": 1.0 * 1.2,
            "release": {"lat_deg": ridge[0], "lon_deg": ridge[1], "up_m": 80.0, "velocity": (-68.0, -15.0, 0.0)},
            "request": {
                "release": {"position": {"lat_deg": ridge[0], "lon_deg": ridge[1], "up_m": 80},
                            "velocity": {"east_mps": -68, "north_mps": -15, "up_mps": 0}},
                "cargo": {"mass_kg": 1000, "drag_coefficient": 1.0, "reference_area_m2": 1.2},
            },
        },
        "canopy_drift": {
            "mass_kg": 100.0,
            "drag_area_m2": 1.0 * 0.5,
            "release": {"lat_deg": drift[0], "lon_deg": drift[1], "up_m": 650.0, "velocity": (-30.0, 50.0, 0.0)},
            "wind": (10.0, 150.0),
            "canopy": {"rate_of_descent_mps": 7.0, "deploy_after_s": 1.0, "line_stretch_s": 0.5,
                       "inflation_time_s": 1.5, "inflation_exponent": 2.0},
            "request": {
                "release": {"position": {"lat_deg": drift[0], "lon_deg": drift[1], "up_m": 650},
                            "velocity": {"east_mps": -30, "north_mps": 50, "up_mps": 0}},
                "cargo": {"mass_kg": 100, "drag_coefficient": 1.0, "reference_area_m2": 0.5, "parachutes": [
                    {"name": "cargo canopy", "rate_of_descent_mps": 7, "deploy_after_s": 1, "line_stretch_s": 0.5,
                     "inflation_time_s": 1.5, "inflation_exponent": 2}]},
                "wind": {"speed_mps": 10, "from_deg": 150},
            },
        },
    }


def request(case):
    body = json.loads(json.dumps(case["request"]))
    body.update({"atmosphere": {"density_kg_m3": RHO}, "model": "numerical", "ground": "terrain"})
    return body


def compute(rtol=1e-12, atol=1e-12, max_step=0.02):
    dem = GeoTiff(MODEL)
    return {name: Fall(case, dem, rtol, atol, max_step).run() for name, case in cases().items()}


# ---------------------------------------------------------------------------------------------
# Self-checks
# ---------------------------------------------------------------------------------------------


def check(reference):
    ok = True
    dem = GeoTiff(MODEL)
    # The reader: samples the service's own test reads from the strips (tests/it/terrain/real.rs).
    for (r, c), expected in {(500, 300): 2202.0, (500, 301): 2214.0, (501, 300): 2152.0, (501, 301): 2174.0}.items():
        got = dem.height(40.0 - (r + 0.5) / 1200.0, 40.0 + (c + 0.5) / 1200.0)
        print(f"sample ({r}, {c}): {got} (expected {expected})", file=sys.stderr)
        ok &= abs(got - expected) < 1e-9
    # The ground point: round trip, and against the tangent plane's own inverse at height h0.
    frame = Frame(*cell(490, 400), 2000.0)
    lat, lon = frame.ground_point(-1234.5, 876.5)
    e, n = frame.local(lat, lon)
    print(f"ground point round trip: {math.hypot(e + 1234.5, n - 876.5):.2e} m", file=sys.stderr)
    ok &= math.hypot(e + 1234.5, n - 876.5) < 1e-8
    for label, kwargs in (("DOP853 rtol=atol=1e-11, max_step 0.02 s", dict(rtol=1e-11, atol=1e-11)),
                          ("DOP853 rtol=atol=1e-12, max_step 0.005 s", dict(max_step=0.005)),
                          ("DOP853 rtol=atol=1e-10, max_step 0.1 s", dict(rtol=1e-10, atol=1e-10, max_step=0.1))):
        other = compute(**kwargs)
        dt = max(abs(reference[k]["time_of_fall_s"] - other[k]["time_of_fall_s"]) for k in reference)
        dx = max(math.dist([reference[k]["impact"][a] for a in ("east_m", "north_m", "up_m")],
                           [other[k]["impact"][a] for a in ("east_m", "north_m", "up_m")]) for k in reference)
        print(f"{label}: max time change {dt:.2e} s, max impact change {dx:.2e} m", file=sys.stderr)
        ok &= dt < 1e-6 and dx < 1e-4
    for name, result in reference.items():
        print(f"{name}: t {result['time_of_fall_s']:.6f} s, impact {result['impact']}, "
              f"terrain {result['impact_terrain_msl_m']:.6f}, h0 {result['reference_elevation_m']:.6f}",
              file=sys.stderr)
        ok &= abs(result["impact"]["altitude_msl_m"] - result["impact_terrain_msl_m"]) < 1e-6
    return ok


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true")
    args = parser.parse_args()
    results = compute()
    document = {
        "description": "Reference figures of three drops onto the SRTM model tests/data/terrain/srtm_ref.tif, "
        "integrated independently of the Rust solver (tests/reference/terrain.py)",
        "versions": {"python": platform.python_version(), "numpy": np.__version__, "scipy": scipy.__version__,
                     "pymap3d": pymap3d.__version__},
        "solver": {"function": "scipy.integrate.solve_ivp", "method": "DOP853", "rtol": 1e-12, "atol": 1e-12,
                   "max_step_s": 0.02, "ground": "terminal event on h0 + up - terrain, direction -1"},
        "model": "tests/data/terrain/srtm_ref.tif",
        "cases": {name: {"request": request(case), **results[name]} for name, case in cases().items()},
    }
    json.dump(to_builtin(document), sys.stdout, indent=2)
    sys.stdout.write("\n")
    if args.check and not check(results):
        sys.exit(1)


if __name__ == "__main__":
    main()
