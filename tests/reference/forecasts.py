"""Reference profiles of the two GRIB2 forecasts of tests/data/forecasts, read with ECMWF's eccodes.

An independent reading, in Python with eccodes (PyPI `eccodes`, which bundles the library) and
numpy only, of what `POST /v1/soundings` answers for a GRIB2 body; it never imports or calls the
Rust code. For each case (a file and a point) it prints the profile's levels, lowest first:

- the fields: discipline 0, product definition template 4.0; on isobaric surfaces (type 100)
  geopotential height gh (parameter 3.5), temperature t (0.0), relative humidity r (1.1), wind u
  (2.2) and v (2.3); at the surface (type 1) orography (gh, 3.5) and surface pressure (3.0); at
  2 m above ground (type 103) t, r and dewpoint (0.6); at 10 m u and v. The last message of a
  quantity and level wins. eccodes decodes every value (in double precision).
- where the point is: for the regular latitude/longitude grid (3.0) its fractional column and row
  from the first point, in the scanning directions; for the Lambert conformal grid (3.30) the
  projection on the sphere of the file's radius (Snyder 1987, 15-1 to 15-3; the cone constant
  sin(Latin1) for a tangent cone, the secant formula otherwise), checked here against eccodes'
  own latitudes and longitudes of every grid point (each must project to its whole column and
  row within 1e-6 of a cell). On a global grid the column after the last is the first.
- each value bilinear in that index space between the four grid points around the point, of the
  values as stored; winds relative to the grid (resolutionAndComponentFlags bit 5) turned at the
  point by a = n (lon - LoV): east = u cos a + v sin a, north = -u sin a + v cos a.
- heights geometric: z = R H / (R - H) with R = 6356766 m, from geopotential metres (levels and
  orography). A level is left out when its pressure is at or above the surface pressure, or its
  height at or under the orography. With orography and 2 m temperature the lowest level is the
  surface: at the orography's height, with the surface pressure, 2 m temperature and humidity
  (or dewpoint) and 10 m wind where the file has them.
- wind speed and the direction it comes from, degrees true in [0, 360).

Run: python3 tests/reference/forecasts.py > tests/reference/forecasts.json
"""

import json
import math
import sys
from pathlib import Path

import eccodes
import numpy as np

R_GEOPOTENTIAL = 6356766.0
DATA = Path(__file__).resolve().parent.parent / "data" / "forecasts"
CASES = [
    # Between grid points of the NAM's Lambert grid (grid-relative winds).
    ("nam_denver", "nam.t00z.awp21100.tm00.grib2", 39.74, -104.99),
    # Between grid points of the GFS's 2.5 degree grid.
    ("gfs_alps", "gfs.t12z.pgrbf120.2p5deg.grib2", 46.3, 8.9),
    # Across the 0 meridian: between the GFS grid's last column (357.5) and its first (0).
    ("gfs_prime_meridian", "gfs.t12z.pgrbf120.2p5deg.grib2", 51.4, -0.9),
]
QUANTITIES = {(3, 5): "gh", (0, 0): "t", (1, 1): "r", (0, 6): "dpt", (2, 2): "u", (2, 3): "v", (3, 0): "p"}


def geometric(h):
    return R_GEOPOTENTIAL * h / (R_GEOPOTENTIAL - h)


def read(path):
    """Fields by (level, quantity), level ("iso", Pa) / ("sfc",) / ("agl", m); and the grid keys."""
    fields, grid = {}, None
    # u and v share a message in these files (two fields): read each field.
    eccodes.codes_grib_multi_support_on()
    with open(path, "rb") as f:
        while True:
            h = eccodes.codes_grib_new_from_file(f)
            if h is None:
                break
            try:
                get = lambda key: eccodes.codes_get_long(h, key)
                if get("discipline") != 0 or get("productDefinitionTemplateNumber") != 0:
                    continue
                quantity = QUANTITIES.get((get("parameterCategory"), get("parameterNumber")))
                surface = get("typeOfFirstFixedSurface")
                if quantity is None or surface not in (1, 100, 103):
                    continue
                if surface == 1:
                    level = ("sfc",)
                else:
                    value = get("scaledValueOfFirstFixedSurface") * 10.0 ** -get("scaleFactorOfFirstFixedSurface")
                    level = ("iso" if surface == 100 else "agl", value)
                values = eccodes.codes_get_double_array(h, "values")
                if get("bitmapPresent"):
                    values = np.where(values == eccodes.codes_get_double(h, "missingValue"), np.nan, values)
                keys = grid_keys(h)
                if grid is None:
                    grid = keys
                fields[(level, quantity)] = values
            finally:
                eccodes.codes_release(h)
    return fields, grid


def grid_keys(h):
    get = lambda key: eccodes.codes_get_double(h, key) if key.endswith(("Degrees", "Metres", "radius")) else eccodes.codes_get_long(h, key)
    template = get("gridDefinitionTemplateNumber")
    keys = {
        "template": template,
        "ni": get("Ni") if template == 0 else get("Nx"),
        "nj": get("Nj") if template == 0 else get("Ny"),
        "i_negative": bool(get("iScansNegatively")),
        "j_positive": bool(get("jScansPositively")),
        "grid_relative": bool(get("resolutionAndComponentFlags") & 0x08),
        "lat1": get("latitudeOfFirstGridPointInDegrees"),
        "lon1": get("longitudeOfFirstGridPointInDegrees"),
        "latitudes": eccodes.codes_get_double_array(h, "latitudes"),
        "longitudes": eccodes.codes_get_double_array(h, "longitudes"),
    }
    if template == 0:
        keys.update(di=get("iDirectionIncrementInDegrees"), dj=get("jDirectionIncrementInDegrees"))
    elif template == 30:
        keys.update(
            radius=get("radius"),
            lov=get("LoVInDegrees"),
            latin1=get("Latin1InDegrees"),
            latin2=get("Latin2InDegrees"),
            dx=get("DxInMetres"),
            dy=get("DyInMetres"),
        )
    else:
        raise SystemExit(f"grid template {template} is not in this reference")
    return keys


def cone(g):
    p1, p2 = math.radians(g["latin1"]), math.radians(g["latin2"])
    if abs(p1 - p2) < 1e-12:
        return math.sin(p1)
    return math.log(math.cos(p1) / math.cos(p2)) / math.log(
        math.tan(math.pi / 4 + p2 / 2) / math.tan(math.pi / 4 + p1 / 2)
    )


def wrap(degrees):
    return (degrees + 180.0) % 360.0 - 180.0


def lambert_xy(g, lat, lon):
    n = cone(g)
    p1 = math.radians(g["latin1"])
    scale = g["radius"] * math.cos(p1) * math.tan(math.pi / 4 + p1 / 2) ** n / n
    rho = scale / math.tan(math.pi / 4 + math.radians(lat) / 2) ** n
    theta = n * math.radians(wrap(lon - g["lov"]))
    return rho * math.sin(theta), -rho * math.cos(theta)


def index(g, lat, lon):
    """The point's fractional column and row."""
    if g["template"] == 0:
        east = ((g["lon1"] - lon) if g["i_negative"] else (lon - g["lon1"])) % 360.0 / g["di"]
        north = (lat - g["lat1"]) / g["dj"]
        return east, north if g["j_positive"] else -north
    x, y = lambert_xy(g, lat, lon)
    x0, y0 = lambert_xy(g, g["lat1"], g["lon1"])
    i, j = (x - x0) / g["dx"], (y - y0) / g["dy"]
    return (-i if g["i_negative"] else i), (j if g["j_positive"] else -j)


def check_projection(g):
    """Every grid point eccodes places must project to its own column and row."""
    worst = 0.0
    for k, (lat, lon) in enumerate(zip(g["latitudes"], g["longitudes"])):
        i, j = index(g, lat, lon)
        if g["template"] == 0:
            i = (i + 0.5) % g["ni"] - 0.5
        worst = max(worst, abs(i - k % g["ni"]), abs(j - k // g["ni"]))
    if worst > 1e-6:
        raise SystemExit(f"the projection disagrees with eccodes' grid by {worst} cells")
    return worst


def profile(name, file, lat, lon):
    fields, g = read(DATA / file)
    projection_check = check_projection(g)
    x, y = index(g, lat, lon)
    ni, nj = g["ni"], g["nj"]
    global_grid = g["template"] == 0 and abs(ni * g["di"] - 360.0) < 1e-3
    i0, j0 = int(math.floor(x)), int(math.floor(y))
    i1 = (i0 + 1) % ni if global_grid else i0 + 1
    fx, fy = x - i0, y - j0
    corners = [(i0, j0, (1 - fx) * (1 - fy)), (i1, j0, fx * (1 - fy)), (i0, j0 + 1, (1 - fx) * fy), (i1, j0 + 1, fx * fy)]

    def at(level, quantity):
        values = fields.get((level, quantity))
        if values is None:
            return None
        value = sum(values[j * ni + i] * w for i, j, w in corners)
        return None if math.isnan(value) else float(value)

    alpha = cone(g) * math.radians(wrap(lon - g["lov"])) if g["template"] == 30 and g["grid_relative"] else 0.0

    def wind(level):
        u, v = at(level, "u"), at(level, "v")
        if u is None or v is None:
            return {}
        east = u * math.cos(alpha) + v * math.sin(alpha)
        north = -u * math.sin(alpha) + v * math.cos(alpha)
        speed = math.hypot(east, north)
        direction = math.degrees(math.atan2(-east, -north)) % 360.0 if speed > 0 else 0.0
        return {"wind_speed_mps": speed, "wind_from_deg": 0.0 if direction >= 360.0 else direction}

    orography = at(("sfc",), "gh")
    orography = None if orography is None else geometric(orography)
    surface_pa = at(("sfc",), "p")
    levels = []
    two_m = ("agl", 2.0)
    if orography is not None and at(two_m, "t") is not None:
        level = {"altitude_msl_m": orography, "temperature_k": at(two_m, "t")}
        if surface_pa is not None:
            level["pressure_hpa"] = surface_pa / 100.0
        if at(two_m, "r") is not None:
            level["relative_humidity_percent"] = at(two_m, "r")
        elif at(two_m, "dpt") is not None:
            level["dewpoint_k"] = at(two_m, "dpt")
        level.update(wind(("agl", 10.0)))
        levels.append(level)
    skipped = []
    pressures = sorted({level[1] for level, _ in fields if level[0] == "iso"}, reverse=True)
    for pa in pressures:
        level = ("iso", pa)
        gh, t = at(level, "gh"), at(level, "t")
        if gh is None or t is None:
            skipped.append(pa / 100.0)
            continue
        z = geometric(gh)
        if (surface_pa is not None and pa >= surface_pa) or (orography is not None and z <= orography):
            skipped.append(pa / 100.0)
            continue
        out = {"altitude_msl_m": z, "pressure_hpa": pa / 100.0, "temperature_k": t}
        if at(level, "r") is not None:
            out["relative_humidity_percent"] = at(level, "r")
        out.update(wind(level))
        levels.append(out)
    return {
        "file": file,
        "lat_deg": lat,
        "lon_deg": lon,
        "index": [x, y],
        "columns": sorted({c[0] for c in corners}),
        "wind_rotation_deg": math.degrees(alpha),
        "orography_m": orography,
        "projection_check_cells": projection_check,
        "skipped_levels_hpa": skipped,
        "levels": levels,
    }


def main():
    cases = {name: profile(name, file, lat, lon) for name, file, lat, lon in CASES}
    document = {
        "generator": "tests/reference/forecasts.py",
        "versions": {
            "python": sys.version.split()[0],
            "eccodes": eccodes.codes_get_api_version(),
            "numpy": np.__version__,
        },
        "cases": cases,
    }
    json.dump(document, sys.stdout, indent=2)
    print()


if __name__ == "__main__":
    main()
