"""Schemathesis checks of .ci/service.sh: the built-in positive_data_acceptance and
negative_data_rejection, with the exclusions below and nothing else excused.

Every single-field range and every form of the requests is in the OpenAPI document, so a
schema-valid request the server refuses breaks a rule JSON Schema cannot state. Each such rule is
listed here with the operations it may excuse, matched on the problem's pointer and detail: a
422 whose every error is excused does not fail positive_data_acceptance. Everything excused is
counted, per rule, into $SCHEMATHESIS_EXCUSED (a JSON file) for the CI log and the closing note.
"""

import atexit
import json
import os
import re
import sys
from collections import Counter

import schemathesis
from schemathesis.specs.openapi import checks as builtin

# A batch's schema nests every request of every kind: the coverage phase walks it deeper than
# Python's default recursion limit allows.
sys.setrecursionlimit(20_000)

SCENARIO = ("POST /v1/impact", "POST /v1/time-to-target", "POST /v1/trajectory", "POST /v1/dispersion")
PLANNING = SCENARIO + ("POST /v1/release-point",)

# (rule, operations, pointer pattern, detail pattern): why JSON Schema cannot say it.
POSITIVE_EXCLUSIONS = [
    ("a height given as altitude_msl_m must be above ground_elevation_m (two fields)", PLANNING,
     r"/(release/position|aircraft)/up_m$|/up_m$", r"must be above the ground plane"),
    ("the release, and its climb, stay below the 11 km ceiling above mean sea level (height plus elevation)",
     PLANNING, r"/up_m$|/up_mps$|/vertical_speed_mps$", r"ceiling"),
    ("in calm air the approach needs a track or a heading (depends on the wind)", ("POST /v1/release-point",),
     r"/aircraft/velocity/(track|heading)_deg$", r"required in calm air"),
    ("GeoJSON needs positions on the earth (the query and the body together)",
     ("POST /v1/trajectory", "POST /v1/release-point"), r"^/origin$", r"GeoJSON needs positions on the earth"),
    ("a geodetic point needs a geodetic frame (another field gives it)", PLANNING + ("POST /v1/dispersion",),
     r"", r"needs a geodetic frame"),
    ("two forms of one point must agree (local and geodetic, up_m and altitude_msl_m)", PLANNING,
     r"", r"disagree"),
    ("a height trigger below the release height (above the reference plane, or above the ground under it)", PLANNING, r"/(cargo|stick/bundles/\d+)/parachutes/\d+", r"below the release height"),
    ("a dewpoint at most its temperature", PLANNING, r"dewpoint_c$", r"temperature_c\] C"),
    ("a constant wind vector's speed (two components) at most 50 m/s", PLANNING, r"/wind", r"exceeds the 50 m/s"),
    ("layers at distinct heights", PLANNING, r"/wind", r"share the height"),
    ("a shear law's reference height above its roughness length, above the ground for a power law", PLANNING,
     r"/wind", r"must be above the"),
    ("an ensemble's weights match its members and are not all 0", PLANNING, r"/wind/weights", r""),
    ("a sounding's levels strictly ordered and hydrostatically consistent, inside the model where the fall passes",
     PLANNING, r"^/sounding", r""),
    ("a stage's drag area from its rate of descent or canopy (through the mass, or two fields) within range",
     PLANNING, r"/(cargo|stick/bundles/\d+)/parachutes/\d+/drag_area_m2$", r""),
    ("a random draw 4 sigma out must stay in the model's range (the sigma against the scenario)", PLANNING,
     r"^/uncertainty|^/release|^/cargo|^/stick", r"draw|4 sigma|leaves the model's range|nothing to scale"),
    ("the vacuum model has no parachutes, the analytic model no climbing release (model against cargo and velocity)",
     PLANNING, r"^/model$", r""),
    ("an indicated airspeed made true at the release's density within the release speeds (the airspeed against "
     "the height and the air)", PLANNING, r"/indicated_airspeed_mps$|/velocity$", r"gives a true airspeed"),
    ("a trajectory's samples fit the server's limit (interval against the time of fall)", ("POST /v1/trajectory",),
     r"^/sampling", r"points|samples"),
    ("a geodetic point within 1000 km of the frame's origin (its coordinates against the origin's)", PLANNING,
     r"/(target|current_position|release/position)/(east|north)_m$", r"\[-1000000, 1000000\]"),
    ("a drop zone is a simple polygon of 3 to 200 distinct vertices at most 50 km across, a GeoJSON ring closed "
     "and on the earth (its vertices together, and the frame)", ("POST /v1/dispersion", "POST /v1/release-point"),
     r"^/drop_zone",
     r"drop zone|GeoJSON (zone|ring)"),
    ("a stick's count agrees with its bundles listed, its later exits released above the ground, and its exit "
     "jitter an uncertainty only above 0 on two or more bundles (fields together)",
     ("POST /v1/dispersion", "POST /v1/release-point"),
     r"^/stick|^/uncertainty$", r"number of bundles listed|released .* s after the first|needs an uncertainty"),
    ("the work and output budgets (the request's cost; a batch's costliest parts as shares of the request)",
     PLANNING + ("POST /v1/batch",), r"", r"budget|% of the request$"),
    ("the integrator's step limit (a fall too long to integrate)", PLANNING, r"^$", r"steps"),
    ("a heading search needs a heading left free; the window needs a release that reaches the target", (
        "POST /v1/release-point",), r"^/(aircraft|heading_range|target_radius_m|probability)", r""),
    ("a sounding table's grammar (a text/plain body)", ("POST /v1/soundings",), r"^$", r""),
    ("\"ground\": \"terrain\" needs the server's loaded models, a position on the earth (the release's, the "
     "target's or an origin) and no ground_elevation_m, a release above the terrain, a path over it and a release "
     "point that reaches the target (fields together, and the models)", PLANNING,
     r"^/(ground|ground_elevation_m|uncertainty|origin|release/position|target|aircraft/up_m|optimize)$",
     r"terrain|elevation model|position on the earth"),
]

# (rule, operations): schema-violating requests the server answers 200 by design.
NEGATIVE_EXCLUSIONS = [
    ("a batch answers a bad item with that item's problem, not the whole batch's", ("POST /v1/batch",)),
]

EXCUSED = Counter()


# (rule, operation, detail pattern): a 404 for a schema-valid request, by design.
NOT_FOUND_EXCLUSIONS = [
    ("the terrain at a point exists only where a loaded model covers it and is not void",
     "GET /v1/terrain/elevation", r"no elevation model covers|is void in"),
]


def _excused_not_found(label, response):
    try:
        detail = response.json().get("detail", "")
    except ValueError:
        return False
    for rule, operation, pattern in NOT_FOUND_EXCLUSIONS:
        if label == operation and re.search(pattern, detail):
            EXCUSED[f"positive_data_acceptance {label}: {rule}"] += 1
            return True
    return False


# (rule, operation, status, detail pattern): a binary body JSON Schema cannot describe. A GRIB2
# body's schema is any bytes (format binary): generated bytes are not a GRIB2 file, an
# octet-stream body that does not start with GRIB is not one either, and a GRIB2 body takes
# lat_deg and lon_deg, which the schema cannot require for one media type of the body only.
BINARY_EXCLUSIONS = [
    ("a GRIB2 body must be a GRIB2 file holding a profile at the point (generated bytes are not)",
     "POST /v1/soundings", 422, r"GRIB2|GRIB edition|outside the file's grid|geopotential height|valid time"),
    ("an application/octet-stream body must start with the GRIB magic", "POST /v1/soundings", 415,
     r"GRIB2 file"),
    ("a GRIB2 body takes lat_deg and lon_deg (the query against the body's media type)", "POST /v1/soundings", 400,
     r"^l(at|on)_deg is missing"),
]


def _excused_binary(label, response):
    try:
        detail = response.json().get("detail", "")
    except ValueError:
        return False
    for rule, operation, status, pattern in BINARY_EXCLUSIONS:
        if label == operation and response.status_code == status and re.search(pattern, detail):
            EXCUSED[f"positive_data_acceptance {label}: {rule}"] += 1
            return True
    return False


def _excused_positive(label, response):
    if response.status_code == 404:
        return _excused_not_found(label, response)
    if _excused_binary(label, response):
        return True
    if response.status_code != 422:
        return False
    try:
        errors = response.json().get("errors", [])
    except ValueError:
        return False
    matched = []
    for error in errors:
        rule = next(
            (rule for rule, operations, pointer, detail in POSITIVE_EXCLUSIONS
             if label in operations and re.search(pointer, error.get("pointer", ""))
             and re.search(detail, error.get("detail", ""))),
            None,
        )
        if rule is None:
            UNEXCUSED.append({"operation": label, "error": error})
            return False
        matched.append(rule)
    if not matched:
        return False
    for rule in set(matched):
        EXCUSED[f"positive_data_acceptance {label}: {rule}"] += 1
    return True


@schemathesis.check
def positive_data_acceptance_with_exclusions(ctx, response, case):
    """positive_data_acceptance, excusing the rules of POSITIVE_EXCLUSIONS."""
    if case.meta is not None and case.meta.generation.mode.is_positive and _excused_positive(
        case.operation.label, response
    ):
        return None
    return builtin.positive_data_acceptance(ctx, response, case)


@schemathesis.check
def negative_data_rejection_with_exclusions(ctx, response, case):
    """negative_data_rejection, excusing the operations of NEGATIVE_EXCLUSIONS."""
    for rule, operations in NEGATIVE_EXCLUSIONS:
        if case.operation.label in operations and response.status_code == 200:
            if case.meta is not None and case.meta.generation.mode.is_negative:
                EXCUSED[f"negative_data_rejection {case.operation.label}: {rule}"] += 1
            return None
    return builtin.negative_data_rejection(ctx, response, case)


UNEXCUSED = []


@atexit.register
def _report():
    path = os.environ.get("SCHEMATHESIS_EXCUSED")
    if path:
        with open(path, "w") as file:
            json.dump({"excused": dict(sorted(EXCUSED.items())), "refused": UNEXCUSED[:50]}, file, indent=2)
