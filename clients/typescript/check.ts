// What a frontend writes against the types openapi-typescript generates from openapi/openapi.json
// (generated/api.d.ts, made by .ci/typescript.sh, not committed). Nothing here runs: `tsc --strict
// --noEmit` is the test. Every operation of the document gets a request body typed as that
// operation's request body (the document's own examples, as object literals) and a reader of its
// 200 answer; the `@ts-expect-error` lines are wrong requests that must not compile (tsc fails on
// one that does compile, so a loosened type shows up here). The last section lists wrong requests
// the generated types cannot reject: they compile, and the server answers them with a 422.

import type { components, operations, paths } from "./generated/api";

type Schemas = components["schemas"];

// ---------------------------------------------------------------------------------------------
// The operations: exactly these, so an operation added to the document fails here until it is
// covered below.

type Equal<A, B> = (<T>() => T extends A ? 1 : 2) extends <T>() => T extends B ? 1 : 2 ? true : false;
type Assert<T extends true> = T;

type Path = keyof paths;
type Method<P extends Path> = Exclude<keyof paths[P], "parameters">;
/** "POST /v1/impact" for every method a path really has (the others are `?: never`). */
type Endpoint = {
    [P in Path]: {
        [M in Method<P>]-?: [paths[P][M]] extends [undefined] ? never : `${Uppercase<M & string>} ${P}`;
    }[Method<P>];
}[Path];

export type CoveredEndpoints = Assert<
    Equal<
        Endpoint,
        | "GET /healthz"
        | "GET /readyz"
        | "GET /metrics"
        | "POST /v1/impact"
        | "POST /v1/time-to-target"
        | "POST /v1/release-point"
        | "POST /v1/trajectory"
        | "POST /v1/dispersion"
        | "POST /v1/batch"
        | "POST /v1/soundings"
        | "GET /v1/parachutes"
        | "GET /v1/terrain"
        | "GET /v1/terrain/elevation"
    >
>;
export type CoveredOperations = Assert<
    Equal<
        keyof operations,
        | "healthz"
        | "readyz"
        | "metrics"
        | "impact"
        | "time_to_target"
        | "release_point"
        | "trajectory"
        | "dispersion"
        | "batch"
        | "soundings"
        | "parachutes"
        | "terrain_models"
        | "terrain_elevation"
    >
>;

// ---------------------------------------------------------------------------------------------
// Request and answer types, taken through `paths` the way a client library does.

type JsonPostPath = {
    [P in Path]: paths[P]["post"] extends { requestBody: { content: { "application/json": unknown } } } ? P : never;
}[Path];
type JsonRequest<P extends JsonPostPath> = paths[P]["post"]["requestBody"]["content"]["application/json"];
type Ok<P extends Path, M extends Method<P>> = paths[P][M] extends { responses: { 200: { content: infer C } } }
    ? C
    : never;

export type ImpactRequest = JsonRequest<"/v1/impact">;
export type TimeToTargetRequest = JsonRequest<"/v1/time-to-target">;
export type ReleasePointRequest = JsonRequest<"/v1/release-point">;
export type TrajectoryRequest = JsonRequest<"/v1/trajectory">;
export type DispersionRequest = JsonRequest<"/v1/dispersion">;
export type BatchRequest = JsonRequest<"/v1/batch">;
export type SoundingsRequest = paths["/v1/soundings"]["post"]["requestBody"]["content"]["text/plain"];

export type ImpactOk = Ok<"/v1/impact", "post">["application/json"];
export type TimeToTargetOk = Ok<"/v1/time-to-target", "post">["application/json"];
export type ReleasePointOk = Ok<"/v1/release-point", "post">["application/json"];
export type ReleasePointGeoJson = Ok<"/v1/release-point", "post">["application/geo+json"];
export type TrajectoryOk = Ok<"/v1/trajectory", "post">["application/json"];
export type TrajectoryGeoJson = Ok<"/v1/trajectory", "post">["application/geo+json"];
export type TrajectoryCsv = Ok<"/v1/trajectory", "post">["text/csv"];
export type DispersionOk = Ok<"/v1/dispersion", "post">["application/json"];
export type BatchOk = Ok<"/v1/batch", "post">["application/json"];
export type BatchNdjsonLine = Ok<"/v1/batch", "post">["application/x-ndjson"];
export type SoundingsOk = Ok<"/v1/soundings", "post">["application/json"];
export type HealthzOk = Ok<"/healthz", "get">["application/json"];
export type ParachutesOk = Ok<"/v1/parachutes", "get">["application/json"];
export type TerrainModelsOk = Ok<"/v1/terrain", "get">["application/geo+json"];
export type ElevationOk = Ok<"/v1/terrain/elevation", "get">["application/json"];
export type ReadyzOk = Ok<"/readyz", "get">["application/json"];
export type MetricsOk = Ok<"/metrics", "get">["text/plain"];
export type Problem = operations["impact"]["responses"][422]["content"]["application/problem+json"];
export type ShuttingDown = operations["readyz"]["responses"][503]["content"]["application/problem+json"];

// None of them is `never` (an operation whose 200 answer or body moved would make its readers vacuous).
type IsNever<T> = [T] extends [never] ? true : false;
type SomeNever<T extends unknown[]> = true extends { [K in keyof T]: IsNever<T[K]> }[number] ? true : false;
export type NoneNever = Assert<
    Equal<
        SomeNever<
            [
                ImpactRequest, TimeToTargetRequest, ReleasePointRequest, TrajectoryRequest, DispersionRequest, BatchRequest,
                SoundingsRequest, ImpactOk, TimeToTargetOk, ReleasePointOk, ReleasePointGeoJson, TrajectoryOk, TrajectoryGeoJson,
                TrajectoryCsv, DispersionOk, BatchOk, BatchNdjsonLine, SoundingsOk, HealthzOk, ReadyzOk, MetricsOk, Problem,
                ShuttingDown, ParachutesOk, TerrainModelsOk, ElevationOk,
            ]
        >,
        false
    >
>;
// The text bodies are strings.
export type TextAnswers = Assert<Equal<[TrajectoryCsv, MetricsOk, SoundingsRequest], [string, string, string]>>;
// A client sends `?format=` on the four endpoints that have more than one answer format.
export type Formats = Assert<
    Equal<
        [
            paths["/v1/release-point"]["post"]["parameters"]["query"],
            paths["/v1/trajectory"]["post"]["parameters"]["query"],
            paths["/v1/batch"]["post"]["parameters"]["query"],
            paths["/v1/dispersion"]["post"]["parameters"]["query"],
        ],
        [
            { format?: "json" | "geojson" | "svg" } | undefined,
            { format?: "json" | "csv" | "geojson" | "svg" } | undefined,
            { format?: "json" | "ndjson" } | undefined,
            { format?: "json" | "svg" } | undefined,
        ]
    >
>;

// ---------------------------------------------------------------------------------------------
// Requests: the document's examples, as a frontend writes them.

export const impactLocal: ImpactRequest = {
    atmosphere: { density_kg_m3: 1.225 },
    cargo: { drag_coefficient: 1.05, mass_kg: 10, reference_area_m2: 0.09 },
    model: "numerical",
    release: {
        position: { east_m: 0, north_m: 0, up_m: 200 },
        velocity: { east_mps: 50, north_mps: 0, up_mps: 0 },
    },
    wind: { east_mps: -3, north_mps: 5 },
};

export const impactEnsemble: ImpactRequest = {
    cargo: { drag_coefficient: 1.05, mass_kg: 10, reference_area_m2: 0.09 },
    ground_elevation_m: 20,
    release: { position: { up_m: 800 }, velocity: { airspeed_mps: 30, heading_deg: 270 } },
    wind: {
        ensemble: [
            {
                layers: [
                    { from_deg: 110, speed_mps: 4, up_m: 0 },
                    { from_deg: 60, speed_mps: 10, up_m: 800 },
                ],
            },
            {
                layers: [
                    { from_deg: 130, speed_mps: 3, up_m: 0 },
                    { from_deg: 80, speed_mps: 8, up_m: 800 },
                ],
            },
            { from_deg: 70, speed_mps: 9 },
        ],
        weights: [0.5, 0.25, 0.25],
    },
};

export const impactSounding: ImpactRequest = {
    cargo: { drag_coefficient: 1.05, mass_kg: 10, reference_area_m2: 0.09 },
    ground_elevation_m: 20,
    release: { position: { up_m: 800 }, velocity: { airspeed_mps: 30, heading_deg: 270 } },
    sounding: {
        levels: [
            { altitude_msl_m: 20, dewpoint_c: 18.2, pressure_hpa: 1014, temperature_c: 22, wind_from_deg: 115, wind_speed_mps: 3.601 },
            { altitude_msl_m: 136.003, dewpoint_c: 18.1, pressure_hpa: 1000, temperature_c: 20.6, wind_from_deg: 100, wind_speed_mps: 5.144 },
            { altitude_msl_m: 587.054, dewpoint_c: 17.2, pressure_hpa: 949, temperature_c: 17.4, wind_from_deg: 70, wind_speed_mps: 8.231 },
            { altitude_msl_m: 806.102, dewpoint_c: 16.3, pressure_hpa: 925, temperature_c: 16.4, wind_from_deg: 55, wind_speed_mps: 9.774 },
            { altitude_msl_m: 1077.183, dewpoint_c: 15, pressure_hpa: 896, temperature_c: 15, wind_from_deg: 53, wind_speed_mps: 10.289 },
        ],
    },
};

export const impactSurface: ImpactRequest = {
    atmosphere: { qnh_hpa: 1016, surface_dewpoint_c: 18, surface_temperature_c: 22 },
    cargo: { drag_coefficient: 1.05, mass_kg: 10, reference_area_m2: 0.09 },
    ground_elevation_m: 20,
    release: { position: { up_m: 800 }, velocity: { airspeed_mps: 30, heading_deg: 270 } },
    wind: { from_deg: 90, speed_mps: 7 },
};

export const timeToTargetParachute: TimeToTargetRequest = {
    cargo: {
        drag_coefficient: 1,
        mass_kg: 100,
        parachutes: [
            {
                deploy_after_s: 1,
                inflation_exponent: 2,
                inflation_time_s: 1.5,
                line_stretch_s: 0.5,
                name: "cargo canopy",
                rate_of_descent_mps: 7,
            },
        ],
        reference_area_m2: 0.5,
    },
    release: { position: { up_m: 150 }, velocity: { ground_speed_mps: 60, track_deg: 90 } },
    wind: { from_deg: 270, speed_mps: 5 },
};

export const timeToTargetGeodetic: TimeToTargetRequest = {
    atmosphere: { model: "isa", temperature_deviation_k: 5 },
    cargo: { ballistic_coefficient_kg_m2: 60, mass_kg: 5 },
    ground_elevation_m: 408,
    release: {
        position: { altitude_msl_m: 608, lat_deg: 47.3769, lon_deg: 8.5417 },
        velocity: { airspeed_mps: 35, heading_deg: 250 },
    },
    wind: {
        layers: [
            { from_deg: 240, speed_mps: 3, up_m: 10 },
            { from_deg: 255, speed_mps: 7, up_m: 200 },
        ],
    },
};

export const releasePointGeodetic: ReleasePointRequest = {
    aircraft: { altitude_msl_m: 558, velocity: { ground_speed_mps: 25, track_deg: 270 } },
    cargo: { drag_coefficient: 1.05, mass_kg: 10, reference_area_m2: 0.09 },
    current_position: { lat_deg: 47.3775, lon_deg: 8.57 },
    ground_elevation_m: 408,
    target: { lat_deg: 47.3769, lon_deg: 8.5417 },
    wind: { from_deg: 300, speed_mps: 6 },
};

export const releasePointDrogueAndMain: ReleasePointRequest = {
    aircraft: { up_m: 2000, velocity: { airspeed_mps: 70 } },
    cargo: {
        ballistic_coefficient_kg_m2: 800,
        mass_kg: 500,
        parachutes: [
            { deploy_after_s: 0.5, drag_coefficient: 0.5, fill_constant: 6, name: "drogue", nominal_diameter_m: 2 },
            { deploy_at_up_m: 400, inflation_exponent: 6, inflation_time_s: 3, line_stretch_s: 0.8, name: "main", rate_of_descent_mps: 8 },
        ],
    },
    target: { east_m: 0, north_m: 0 },
    wind: {
        layers: [
            { from_deg: 200, speed_mps: 4, up_m: 0 },
            { from_deg: 250, speed_mps: 12, up_m: 2000 },
        ],
    },
};

const uncertainty: Schemas["UncertaintyInput"] = {
    drag_coefficient_relative: 0.05,
    mass_relative: 0.01,
    release_horizontal_m: 3,
    release_timing_s: 0.2,
    release_velocity_mps: 0.5,
    release_vertical_m: 2,
    wind_direction_deg: 10,
    wind_mps: 1.5,
};

export const releasePointOptimized: ReleasePointRequest = {
    aircraft: { up_m: 150, velocity: { airspeed_mps: 30 } },
    cargo: { drag_coefficient: 1.05, mass_kg: 10, reference_area_m2: 0.09 },
    current_position: { east_m: 2000, north_m: 0 },
    optimize: "dispersion",
    probability: 0.9,
    target: { east_m: 1000, north_m: 500 },
    target_radius_m: 25,
    uncertainty,
    wind: { from_deg: 300, speed_mps: 6 },
};
export const releasePointAsGeoJson: paths["/v1/release-point"]["post"]["parameters"]["query"] = { format: "geojson" };

export const trajectoryGeodetic: TrajectoryRequest = {
    atmosphere: { model: "isa", temperature_deviation_k: 5 },
    cargo: { ballistic_coefficient_kg_m2: 60, mass_kg: 5 },
    ground_elevation_m: 408,
    release: {
        position: { altitude_msl_m: 608, lat_deg: 47.3769, lon_deg: 8.5417 },
        velocity: { airspeed_mps: 35, heading_deg: 250 },
    },
    sampling: { points: 20 },
    wind: {
        layers: [
            { from_deg: 240, speed_mps: 3, up_m: 10 },
            { from_deg: 255, speed_mps: 7, up_m: 200 },
        ],
    },
};

export const trajectoryLocal: TrajectoryRequest = {
    atmosphere: { density_kg_m3: 1.225 },
    cargo: { drag_coefficient: 1.05, mass_kg: 10, reference_area_m2: 0.09 },
    model: "numerical",
    release: {
        position: { east_m: 0, north_m: 0, up_m: 200 },
        velocity: { east_mps: 50, north_mps: 0, up_mps: 0 },
    },
    sampling: { interval_s: 0.5 },
    wind: { east_mps: -3, north_mps: 5 },
};
export const trajectoryAsCsv: paths["/v1/trajectory"]["post"]["parameters"]["query"] = { format: "csv" };

export const dispersionLinearized: DispersionRequest = {
    atmosphere: { density_kg_m3: 1.225 },
    cargo: { drag_coefficient: 1.05, mass_kg: 10, reference_area_m2: 0.09 },
    model: "numerical",
    release: {
        position: { east_m: 0, north_m: 0, up_m: 200 },
        velocity: { east_mps: 50, north_mps: 0, up_mps: 0 },
    },
    uncertainty,
    wind: { east_mps: -3, north_mps: 5 },
};

export const dispersionMonteCarlo: DispersionRequest = {
    atmosphere: { model: "isa", temperature_deviation_k: 5 },
    cargo: { ballistic_coefficient_kg_m2: 60, mass_kg: 5 },
    ground_elevation_m: 408,
    keep_points: 50,
    method: "monte_carlo",
    release: {
        position: { altitude_msl_m: 608, lat_deg: 47.3769, lon_deg: 8.5417 },
        velocity: { airspeed_mps: 35, heading_deg: 250 },
    },
    samples: 2000,
    seed: 7,
    uncertainty,
    wind: {
        layers: [
            { from_deg: 240, speed_mps: 3, up_m: 10 },
            { from_deg: 255, speed_mps: 7, up_m: 200 },
        ],
    },
};

export const batch: BatchRequest = {
    items: [
        { id: "local", kind: "impact", request: impactLocal },
        { id: "geodetic", kind: "time_to_target", request: timeToTargetGeodetic },
        { id: "plan", kind: "release_point", request: releasePointGeodetic },
        { id: "path", kind: "trajectory", request: trajectoryLocal },
        {
            // The document's deliberately bad item: a negative mass is a 422 for that item alone,
            // but no TypeScript type says "positive" (see the last section).
            id: "bad",
            kind: "impact",
            request: {
                cargo: { drag_coefficient: 1.05, mass_kg: -10, reference_area_m2: 0.09 },
                release: { position: { up_m: 200 }, velocity: { east_mps: 50 } },
            },
        },
    ],
};
export const batchAsNdjson: paths["/v1/batch"]["post"]["parameters"]["query"] = { format: "ndjson" };

export const soundingTable: SoundingsRequest = [
    "94610 YPPH Perth Airport Observations at 00Z 22 Mar 2010",
    "",
    "-----------------------------------------------------------------------------",
    "   PRES   HGHT   TEMP   DWPT   RELH   MIXR   DRCT   SKNT   THTA   THTE   THTV",
    "    hPa     m      C      C      %    g/kg    deg   knot     K      K      K ",
    "-----------------------------------------------------------------------------",
    " 1014.0     20   22.0   18.2     79  13.14    115      7  294.0  331.7  296.3",
    " 1000.0    136   20.6   18.1     86  13.24    100     10  293.8  331.7  296.1",
    "  949.0    587   17.4   17.2     99  13.18     70     16  294.9  332.9  297.3",
    "",
].join("\n");

/** One request per JSON endpoint: a key missing here (a new endpoint) does not compile. */
export const oneRequestPerJsonEndpoint: { [P in JsonPostPath]: JsonRequest<P> } = {
    "/v1/impact": impactLocal,
    "/v1/time-to-target": timeToTargetParachute,
    "/v1/release-point": releasePointOptimized,
    "/v1/trajectory": trajectoryGeodetic,
    "/v1/dispersion": dispersionMonteCarlo,
    "/v1/batch": batch,
};
export type JsonEndpointsAreTheSix = Assert<
    Equal<JsonPostPath, "/v1/impact" | "/v1/time-to-target" | "/v1/release-point" | "/v1/trajectory" | "/v1/dispersion" | "/v1/batch">
>;

// ---------------------------------------------------------------------------------------------
// Readers of the 200 answers: the fields a frontend shows. Optional fields must be narrowed.

export function readImpact(r: ImpactOk): string {
    const geodetic = r.impact.lat_deg !== undefined && r.impact.lon_deg !== undefined
        ? ` (${r.impact.lat_deg.toFixed(6)}, ${r.impact.lon_deg.toFixed(6)})`
        : "";
    const stages = (r.stages ?? []).map((s) => `${s.name}: ${s.deployed ? "deployed" : "not deployed"}, fails → ${s.if_fails.time_of_fall_s} s`);
    const members = (r.ensemble_impacts ?? []).map((m) => `#${m.member} ×${m.weight}: ${m.offset_m} m`);
    return [
        `falls ${r.time_of_fall_s.toFixed(2)} s to ${r.impact.east_m.toFixed(1)} m E, ${r.impact.north_m.toFixed(1)} m N${geodetic}`,
        `ballistic wind ${r.ballistic_wind.speed_mps} m/s from ${r.ballistic_wind.from_deg}°`,
        `air at release ${r.air.release.density_kg_m3} kg/m³, on the ground ${r.air.ground.density_kg_m3} kg/m³`,
        `hits at ${r.impact_velocity.speed_mps} m/s with ${r.impact_energy_j} J; drift ${r.drift_m} m, throw ${r.forward_throw_m} m`,
        `model ${r.model}, ${r.solver.steps} steps`,
        ...stages,
        ...members,
        ...r.notes,
    ].join("\n");
}

export function readTimeToTarget(r: TimeToTargetOk): string {
    const first = r.models[0];
    const others = r.models.map((m) => `${m.model}: ${m.time_of_fall_s ?? m.unavailable ?? "?"}`);
    return `${r.time_of_fall_s} s (${r.model}); first model ${first.model}; ${others.join(", ")}; t0 ${r.t0_s} s`;
}

export function readReleasePoint(r: ReleasePointOk): string {
    const when = r.time_to_release_s === undefined ? "no current position given" : `release in ${r.time_to_release_s.toFixed(1)} s`;
    const window = r.release_window?.probable ? `window ${r.release_window.probable.length_m} m` : "no window";
    const optimized = r.optimization ? `best heading ${r.optimization.heading_deg}° (CEP90 ${r.optimization.cep90_m} m)` : "";
    return [
        `release at ${r.release_point.east_m} m E, ${r.release_point.north_m} m N, ${r.release_point.up_m} m up`,
        when,
        `heading ${r.heading_deg}°, track ${r.track_deg}°, miss ${r.miss_distance_m} m`,
        window,
        optimized,
    ].join("; ");
}

/** A GeoJSON answer (release point or trajectory) drawn on a map. */
export function readGeoJson(r: ReleasePointGeoJson | TrajectoryGeoJson): [number, number][] {
    const points: [number, number][] = [];
    for (const f of r.features) {
        const kind = f.properties["kind"]; // `unknown` only because generation uses --empty-objects-unknown
        if (typeof kind !== "string") continue;
        if (f.geometry.type === "Point") {
            const [lon, lat] = f.geometry.coordinates;
            if (lon !== undefined && lat !== undefined) points.push([lon, lat]);
        } else if (f.geometry.type === "LineString") {
            for (const [lon, lat] of f.geometry.coordinates) {
                if (lon !== undefined && lat !== undefined) points.push([lon, lat]);
            }
        } else if (f.geometry.type === "Polygon") {
            // A Polygon (a release plan's drop zone): its rings' positions.
            for (const ring of f.geometry.coordinates) {
                for (const [lon, lat] of ring) {
                    if (lon !== undefined && lat !== undefined) points.push([lon, lat]);
                }
            }
        } else {
            // A MultiPolygon (the acceptability region): its parts' rings' positions.
            for (const part of f.geometry.coordinates) {
                for (const ring of part) {
                    for (const [lon, lat] of ring) {
                        if (lon !== undefined && lat !== undefined) points.push([lon, lat]);
                    }
                }
            }
        }
    }
    return points;
}

export function readTrajectory(r: TrajectoryOk): string {
    const first = r.samples[0];
    const last = r.samples[r.samples.length - 1];
    // Over terrain only: the terrain under the impact and the height left above it.
    const terrain = last.terrain_msl_m !== undefined ? `; lands on terrain at ${last.terrain_msl_m} m (${last.height_above_terrain_m ?? 0} m above)` : "";
    return `${r.samples.length} samples from t=${first.t_s} s (${first.up_m} m up) to t=${last.t_s} s; impact ${r.impact.time_of_fall_s} s; ${r.model}${terrain}`;
}

export function readTrajectoryCsv(csv: TrajectoryCsv): string[] {
    return csv.split("\n")[0].split(",");
}

export function readDispersion(r: DispersionOk): string {
    const d = r.dispersion;
    const budget = d.error_budget.map((c) => `${c.input}: ${(c.fraction * 100).toFixed(0)} %`);
    const points = d.points?.length ?? 0;
    return `CEP90 around the target ${d.cep_around_target.cep90_m} m (around the mean ${d.cep_around_mean.cep50_m}/${d.cep_around_mean.cep90_m} m), ellipse ${d.ellipse_2sigma.semi_major_m}×${d.ellipse_2sigma.semi_minor_m} m at ${d.ellipse_2sigma.orientation_deg}°, ${d.method}, ${points} points; nominal ${r.nominal.time_of_fall_s} s; ${budget.join(", ")}`;
}

export function readBatch(r: BatchOk): string[] {
    const lines = [`${r.succeeded} succeeded, ${r.failed} failed; first status ${r.results[0].status}`];
    for (const item of r.results) lines.push(readBatchResult(item));
    return lines;
}

/** A result, as it comes in the JSON answer or on one NDJSON line. */
export function readBatchResult(item: BatchNdjsonLine): string {
    const label = `${item.index} ${item.id ?? ""}: ${item.status}`;
    if (item.problem) return `${label} ${item.problem.title}: ${item.problem.detail}`;
    const result = item.result;
    if (result === undefined) return `${label} (no result)`;
    // The four answers are told apart by their fields (BatchOutput is a oneOf without a discriminator).
    if ("samples" in result) return `${label} trajectory of ${result.samples.length} samples`;
    if ("release_point" in result) return `${label} release ${readReleasePoint(result)}`;
    if ("models" in result) return `${label} ${readTimeToTarget(result)}`;
    return `${label} ${readImpact(result)}`;
}

export function readSoundingTable(r: SoundingsOk): string {
    const first = r.levels[0];
    // A table's answer or a forecast's (a oneOf without a discriminator), told apart by their fields.
    if ("source" in r) {
        const s = r.source;
        return `${s.centre_name ?? s.centre} valid ${s.valid_time} on grid ${s.grid.template}: ${r.levels.length} levels (${r.skipped_levels.length} skipped), lowest ${first.temperature_c} °C at ${first.altitude_msl_m ?? s.orography_m}`;
    }
    return `${r.title ?? "sounding"}: ${r.levels.length} levels (${r.skipped_rows} rows skipped), lowest ${first.temperature_c} °C at ${first.altitude_msl_m ?? first.pressure_hpa}`;
}

export function readCatalogue(c: ParachutesOk): string[] {
    return c.canopies.map((canopy) => {
        const diameter = canopy.nominal_diameter_m === undefined ? "" : ` D0 ${canopy.nominal_diameter_m} m (${canopy.sources["nominal_diameter_m"]?.as_published})`;
        return `${canopy.id}: ${canopy.name}${diameter}`;
    });
}

export function readTerrain(models: TerrainModelsOk, here: ElevationOk): string[] {
    const listed = models.features.map((model) => {
        const [west, south] = model.geometry.coordinates[0][0];
        const p = model.properties;
        return `${p.file}: from ${west}, ${south}, cells ${p.resolution_east_m} x ${p.resolution_north_m} m, ${p.min_elevation_msl_m ?? "void"} to ${p.max_elevation_msl_m ?? "void"} m`;
    });
    const aspect = here.aspect_deg === undefined ? "level" : `facing ${here.aspect_deg} deg`;
    return [...listed, `${here.elevation_msl_m} m (${here.model}), slope ${here.slope_deg} deg, ${aspect}`];
}

export function readHealth(healthz: HealthzOk, readyz: ReadyzOk, down: ShuttingDown): string {
    return `${healthz.status} ${healthz.version}; ${readyz.status}; ${down.status} ${down.title}`;
}

export function readMetrics(text: MetricsOk): number {
    return text.split("\n").filter((line) => line.startsWith("http_requests_total")).length;
}

export function readProblem(p: Problem): string[] {
    return (p.errors ?? []).map((e) => `${e.pointer}: ${e.detail}`);
}

// ---------------------------------------------------------------------------------------------
// Wrong requests the generated types reject.

// @ts-expect-error TS2322: a mass as a string
export const massAsString: ImpactRequest = { ...impactLocal, cargo: { drag_coefficient: 1.05, mass_kg: "10", reference_area_m2: 0.09 } };

export const unknownField: ImpactRequest = {
    ...impactLocal,
    // @ts-expect-error TS2353: an unknown field (the excess property check of an object literal)
    colour: "red",
};

export const unknownCargoField: ImpactRequest = {
    ...impactLocal,
    // @ts-expect-error TS2353: an unknown field in one of the cargo forms: in no member of the union
    cargo: { drag_coefficient: 1.05, mass_kg: 10, reference_area_m2: 0.09, colour: "red" },
};

// @ts-expect-error TS2741: no cargo
export const missingCargo: ImpactRequest = { release: impactLocal.release };

// @ts-expect-error TS2741: no release
export const missingRelease: TrajectoryRequest = { cargo: impactLocal.cargo };

// @ts-expect-error TS2741: a release point without its target
export const missingTarget: ReleasePointRequest = { aircraft: releasePointGeodetic.aircraft, cargo: releasePointGeodetic.cargo };

// @ts-expect-error TS2322: a drag cargo without its reference area (and no ballistic coefficient)
export const incompleteCargo: ImpactRequest = { ...impactLocal, cargo: { drag_coefficient: 1.05, mass_kg: 10 } };

// @ts-expect-error TS2322: a model that does not exist
export const unknownModel: ImpactRequest = { ...impactLocal, model: "rk4" };

// @ts-expect-error TS2322: a null (the document has no nulls: leave the field out)
export const nullElevation: ImpactRequest = { ...impactLocal, ground_elevation_m: null };

// @ts-expect-error TS2322: a direction as text
export const directionAsText: ImpactRequest = { ...impactLocal, wind: { from_deg: "NW", speed_mps: 6 } };

// @ts-expect-error TS2322: a constant wind without its speed
export const windWithoutSpeed: ImpactRequest = { ...impactLocal, wind: { from_deg: 300 } };

// @ts-expect-error TS2353: layers as one object rather than a list
export const layersNotAList: ImpactRequest = { ...impactLocal, wind: { layers: { from_deg: 240, speed_mps: 3, up_m: 10 } } };

// @ts-expect-error TS2322: a release velocity as an airspeed without the heading (the aircraft form, which may omit it)
export const releaseWithoutHeading: ImpactRequest = { ...impactLocal, release: { position: { up_m: 200 }, velocity: { airspeed_mps: 35 } } };

// @ts-expect-error TS2322: an ISA atmosphere named otherwise
export const notIsa: ImpactRequest = { ...impactLocal, atmosphere: { model: "us76" } };

// @ts-expect-error TS2741: a sounding level without its temperature
export const levelWithoutTemperature: ImpactRequest = { ...impactSounding, sounding: { levels: [{ altitude_msl_m: 20 }, { altitude_msl_m: 136 }] } };

// @ts-expect-error TS2741: a parachute without its name
export const parachuteWithoutName: TimeToTargetRequest = { ...timeToTargetParachute, cargo: { mass_kg: 100, ballistic_coefficient_kg_m2: 60, parachutes: [{ deploy_after_s: 1, rate_of_descent_mps: 7 }] } };

// @ts-expect-error TS2322: a dispersion method that does not exist
export const unknownMethod: DispersionRequest = { ...dispersionMonteCarlo, method: "bootstrap" };

// @ts-expect-error TS2322: a trajectory sampled by a count given as text
export const samplingAsText: TrajectoryRequest = { ...trajectoryLocal, sampling: { points: "20" } };

export const optimizeWhat: ReleasePointRequest = {
    ...releasePointOptimized,
    // @ts-expect-error TS2322: the release point optimizes dispersion only
    optimize: "time",
};

// @ts-expect-error TS2322: a batch kind that does not exist (dispersion is not batched)
export const batchOfDispersion: BatchRequest = { items: [{ kind: "dispersion", request: dispersionLinearized }] };

// @ts-expect-error TS2322: a batch item whose request is not of its kind: `kind` discriminates the union
export const batchKindMismatch: BatchRequest = { items: [{ kind: "impact", request: releasePointGeodetic }] };

// @ts-expect-error TS2322: a batch item without its kind
export const batchWithoutKind: BatchRequest = { items: [{ id: "x", request: impactLocal }] };

// @ts-expect-error TS2322: the sounding table is text, not JSON
export const soundingAsJson: SoundingsRequest = { levels: [] };

// @ts-expect-error TS2322: a format the trajectory does not answer in
export const trajectoryAsXml: paths["/v1/trajectory"]["post"]["parameters"]["query"] = { format: "xml" };

// @ts-expect-error TS2820: NDJSON is for the batch only
export const releasePointAsNdjson: paths["/v1/release-point"]["post"]["parameters"]["query"] = { format: "ndjson" };

// Wrong reads of the answers.
export function wrongReads(impact: ImpactOk, plan: ReleasePointOk, path: TrajectoryOk, batchAnswer: BatchOk): void {
    // @ts-expect-error TS2551: a field the answer does not have
    impact.time_of_fall.toFixed();
    // @ts-expect-error TS18048: an optional field used without checking it is there
    plan.time_to_release_s.toFixed();
    // @ts-expect-error TS18048: an impact's frame is there only for geodetic requests
    impact.frame.lat_deg.toFixed();
    // @ts-expect-error TS2339: a sample's time is a number
    path.samples[0].t_s.toUpperCase();
    // @ts-expect-error TS2532: a sample's terrain height is there only over terrain
    path.samples[0].terrain_msl_m.toFixed();
    // @ts-expect-error TS2339: a batch result is one of four answers: narrow it before reading
    batchAnswer.results[0].result?.time_of_fall_s.toFixed();
}

// ---------------------------------------------------------------------------------------------
// Wrong requests the generated types accept (the server answers 422). These compile; should one
// stop compiling (the document or the generator learnt to express it), tsc fails here and the
// case moves up to the `@ts-expect-error` lines. Why they compile:
//  - a oneOf is generated as a plain union `A | B`, which is not exclusive, and
//    `additionalProperties: false` is not generated (TypeScript object types are open): an object
//    literal with the fields of two forms passes as long as each field belongs to some form;
//  - `allOf` entries that are only `required`, `not: {required}`, `anyOf`/`oneOf` of `required`
//    lists, or `minProperties`, are generated as `unknown` and vanish (`T & unknown` is `T`);
//  - TypeScript has no type for a range (minimum, maximum, exclusive bounds), an integer, or an
//    array length (minItems/maxItems; --array-length would make tuples, not used here).

// oneOf forms not exclusive:
export const gapWindInTwoForms: ImpactRequest = { ...impactLocal, wind: { east_mps: -3, speed_mps: 6 } };
export const gapWindMixingForms: ImpactRequest = { ...impactLocal, wind: { east_mps: -3, from_deg: 300 } };
export const gapCargoInTwoForms: ImpactRequest = { ...impactLocal, cargo: { drag_coefficient: 1.05, mass_kg: 10, reference_area_m2: 0.09, ballistic_coefficient_kg_m2: 60 } };
export const gapVelocityInTwoForms: ImpactRequest = { ...impactLocal, release: { position: { up_m: 200 }, velocity: { east_mps: 50, ground_speed_mps: 60, track_deg: 90 } } };
export const gapAtmosphereInTwoForms: ImpactRequest = { ...impactLocal, atmosphere: { density_kg_m3: 1.225, model: "isa" } };
export const gapSamplingInTwoForms: TrajectoryRequest = { ...trajectoryLocal, sampling: { interval_s: 0.5, points: 20 } };
// minProperties:
export const gapEmptyWind: ImpactRequest = { ...impactLocal, wind: {} };
export const gapEmptyVelocity: ImpactRequest = { ...impactLocal, release: { position: { up_m: 200 }, velocity: {} } };
// allOf of required / anyOf / oneOf / not:
export const gapPositionWithoutHeight: ImpactRequest = { ...impactLocal, release: { position: { east_m: 0, north_m: 0 }, velocity: { east_mps: 50 } } };
export const gapLatitudeWithoutLongitude: ImpactRequest = { ...impactLocal, release: { position: { lat_deg: 47.3769, altitude_msl_m: 608 }, velocity: { east_mps: 50 } } };
export const gapAircraftWithoutHeight: ReleasePointRequest = { ...releasePointGeodetic, aircraft: { velocity: { airspeed_mps: 30 } } };
export const gapSoundingWithWind: ImpactRequest = { ...impactSounding, wind: { from_deg: 90, speed_mps: 7 } };
export const gapSoundingWithAtmosphere: ImpactRequest = { ...impactSounding, atmosphere: { density_kg_m3: 1.225 } };
export const gapQnhAndSurfacePressure: ImpactRequest = { ...impactLocal, atmosphere: { qnh_hpa: 1016, surface_pressure_hpa: 1014, surface_temperature_c: 22 } };
export const gapSurfaceWithoutPressure: ImpactRequest = { ...impactLocal, atmosphere: { surface_temperature_c: 22 } };
export const gapParachuteWithTwoTriggers: ImpactRequest = { ...impactLocal, cargo: { mass_kg: 100, ballistic_coefficient_kg_m2: 60, parachutes: [{ name: "main", deploy_after_s: 1, deploy_at_up_m: 400, rate_of_descent_mps: 7 }] } };
export const gapParachuteWithoutDrag: ImpactRequest = { ...impactLocal, cargo: { mass_kg: 100, ballistic_coefficient_kg_m2: 60, parachutes: [{ name: "main", deploy_after_s: 1 }] } };
export const gapLevelWithoutHeightOrPressure: ImpactRequest = { ...impactSounding, sounding: { levels: [{ temperature_c: 22 }, { temperature_c: 20 }] } };
export const gapLevelWithHalfAWind: ImpactRequest = { ...impactSounding, sounding: { levels: [{ altitude_msl_m: 20, pressure_hpa: 1014, temperature_c: 22, wind_speed_mps: 3 }, { altitude_msl_m: 136, pressure_hpa: 1000, temperature_c: 20 }] } };
export const gapDispersionWithoutUncertainty: DispersionRequest = { cargo: impactLocal.cargo, release: impactLocal.release };
export const gapSamplesWhenLinearized: DispersionRequest = { ...dispersionLinearized, samples: 2000 };
export const gapHeadingRangeWithoutOptimize: ReleasePointRequest = { ...releasePointGeodetic, heading_range: { from_deg: 300, to_deg: 60 } };
export const gapOptimizeWithoutUncertainty: ReleasePointRequest = { ...releasePointGeodetic, optimize: "dispersion" };
export const gapProbabilityWithoutRadius: ReleasePointRequest = { ...releasePointGeodetic, probability: 0.9, uncertainty };
// Ranges, integers, array lengths:
export const gapNegativeMass: ImpactRequest = { ...impactLocal, cargo: { drag_coefficient: 1.05, mass_kg: -10, reference_area_m2: 0.09 } };
export const gapDirectionOutOfRange: ImpactRequest = { ...impactLocal, wind: { from_deg: 360, speed_mps: 6 } };
export const gapFractionalSamples: DispersionRequest = { ...dispersionMonteCarlo, samples: 2000.5 };
export const gapOneMemberEnsemble: ImpactRequest = { ...impactLocal, wind: { ensemble: [{ from_deg: 70, speed_mps: 9 }] } };
export const gapOneLevelSounding: ImpactRequest = { ...impactSounding, sounding: { levels: [{ altitude_msl_m: 20, pressure_hpa: 1014, temperature_c: 22 }] } };
export const gapEmptyBatch: BatchRequest = { items: [] };
