"use strict";
// The planner page of airdrop-planner: forms that build the JSON bodies of the API, the answer as a
// table, the SVG plots as blob: images, downloads, "copy as curl", and the server's problem+json
// errors shown by the fields they name. Vanilla JS, no build step, nothing loaded from elsewhere:
// the page runs under a Content-Security-Policy of 'self' only (no inline script or style).
//
// How the forms map to JSON: a container with `data-path` (a JSON pointer such as "/cargo") holds
// inputs with `data-key` (the field name), or `data-key-select` (the id of a <select> whose value is
// the field name, for "one of these fields" choices). Only filled, visible, enabled inputs are
// sent. Each input also gets `data-pointer` (path + key), which is how a server error finds it.

(() => {
  // -------------------------------------------------------------------------------------------
  // Small helpers
  // -------------------------------------------------------------------------------------------

  const $ = (selector, root = document) => root.querySelector(selector);
  const $$ = (selector, root = document) => Array.from(root.querySelectorAll(selector));

  /** Creates an element with attributes and children (strings become text, never HTML). */
  function el(tag, attrs = {}, ...children) {
    const node = document.createElement(tag);
    for (const [name, value] of Object.entries(attrs)) {
      if (name === "class") node.className = value;
      else node.setAttribute(name, value);
    }
    node.append(...children.filter((child) => child !== undefined && child !== null));
    return node;
  }

  /** A number with `digits` decimals, or a dash when it is missing. */
  function fmt(x, digits = 1) {
    return typeof x === "number" && Number.isFinite(x) ? x.toFixed(digits) : "–";
  }

  /** A tiny number (a miss distance of 1e-8 m) in exponent form, others with two decimals. */
  function fmtSmall(x) {
    return typeof x === "number" && x !== 0 && Math.abs(x) < 0.01 ? x.toExponential(1) : fmt(x, 2);
  }

  const isEmpty = (object) => Object.keys(object).length === 0;

  /** Session storage that never throws (storage can be disabled). */
  const KEY_STORAGE = "airdrop-planner.access-key";
  function storedKey() {
    try {
      return sessionStorage.getItem(KEY_STORAGE) || "";
    } catch {
      return "";
    }
  }
  function storeKey(key) {
    try {
      if (key) sessionStorage.setItem(KEY_STORAGE, key);
      else sessionStorage.removeItem(KEY_STORAGE);
    } catch {
      // Without storage the key cannot be kept; the form asks again on the next 401.
    }
  }

  // -------------------------------------------------------------------------------------------
  // Examples (the README's drops)
  // -------------------------------------------------------------------------------------------

  // The first rows of the Perth Airport sounding, 00Z 22 March 2010 (station 94610, University of
  // Wyoming TEXT:LIST), as in tests/data/soundings of the repository.
  const PERTH = [
    "94610 YPPH Perth Airport Observations at 00Z 22 Mar 2010",
    "",
    "-----------------------------------------------------------------------------",
    "   PRES   HGHT   TEMP   DWPT   RELH   MIXR   DRCT   SKNT   THTA   THTE   THTV",
    "    hPa     m      C      C      %    g/kg    deg   knot     K      K      K ",
    "-----------------------------------------------------------------------------",
    " 1014.0     20   22.0   18.2     79  13.14    115      7  294.0  331.7  296.3",
    " 1000.0    136   20.6   18.1     86  13.24    100     10  293.8  331.7  296.1",
    "  949.0    587   17.4   17.2     99  13.18     70     16  294.9  332.9  297.3",
    "  925.0    806   16.4   16.3     99  12.76     55     19  296.1  333.0  298.3",
    "  896.0   1077   15.0   15.0    100  12.11     53     20  297.3  332.6  299.5",
    "  884.0   1192   15.4   14.6     95  11.96     52     21  298.9  334.0  301.0",
    "",
  ].join("\n");

  // What every example shares unless it says otherwise: a release point 1 km upwind and some
  // uncertainty, so that all three buttons answer.
  const COMMON = {
    "rp-pos": "local", "tgt-east": 1000, "tgt-north": 500, "cur-east": 2000, "cur-north": 0,
    "ac-height-ref": "up_m", "ac-height": 150, "ac-vel": "heading", "ac-as": 30,
    "unc-wind": 1.5, "unc-dir": 10, "unc-timing": 0.2, "unc-horiz": 3, "unc-vert": 2, "unc-vel": 0.5,
    "unc-cd": 0.05, "unc-mass": 0.01, "model": "numerical", "disp-method": "linearized",
  };

  const EXAMPLES = [
    {
      id: "seed",
      label: "Seed reference drop: 10 kg from 200 m at 50 m/s",
      values: {
        "rel-pos": "local", "rel-east": 0, "rel-north": 0, "rel-height": 200,
        "rel-vel": "vector", "vel-east": 50, "vel-north": 0, "vel-up": 0,
        "cargo-mass": 10, "cargo-form": "drag", "cargo-cd": 1.05, "cargo-area": 0.09,
        "wind-form": "vector", "wind-east": -3, "wind-north": 5,
        "atm-form": "constant", "atm-density": 1.225, "cur-east": 200, "cur-north": 1850,
      },
    },
    {
      id: "bundle",
      label: "Parachute bundle: 100 kg, static line, 7 m/s canopy",
      values: {
        "rel-height": 150, "rel-vel": "track", "vel-gs": 60, "vel-track": 90,
        "cargo-mass": 100, "cargo-cd": 1.0, "cargo-area": 0.5,
        "wind-form": "from", "wind-speed": 5, "wind-from-deg": 270, "atm-form": "isa",
        "tgt-east": 0, "tgt-north": 0, "ac-as": 60, "unc-delay": 0.3, "unc-area": 0.05,
      },
      chutes: [{
        name: "cargo canopy", "drag-kind": "rate_of_descent_mps", drag: 7, "trigger-kind": "deploy_after_s",
        trigger: 1, stretch: 0.5, "fill-kind": "inflation_time_s", fill: 1.5, exponent: 2,
      }],
    },
    {
      id: "medical",
      label: "Medical delivery from a UAV: 2 kg, 1.2 m canopy",
      values: {
        "rel-height": 80, "rel-vel": "heading", "vel-as": 25, "vel-heading": 120,
        "cargo-mass": 2, "cargo-cd": 0.9, "cargo-area": 0.04,
        "wind-form": "from", "wind-speed": 4, "wind-from-deg": 300, "atm-form": "isa",
        "tgt-east": 0, "tgt-north": 0, "cur-east": 1700, "cur-north": -1000, "ac-height": 80, "ac-as": 25,
      },
      chutes: [{
        name: "medical canopy", "drag-kind": "drag_coefficient", drag: 0.8, d0: 1.2,
        "trigger-kind": "deploy_after_s", trigger: 0.5, "fill-kind": "fill_constant", fill: 5, exponent: 6,
      }],
    },
    {
      id: "zurich",
      label: "On the map: 5 kg over Zurich in layered winds (GeoJSON)",
      values: {
        "rel-pos": "geo", "rel-lat": 47.3769, "rel-lon": 8.5417, "rel-height-ref": "altitude_msl_m",
        "rel-height": 608, "rel-vel": "heading", "vel-as": 35, "vel-heading": 250,
        "cargo-mass": 5, "cargo-form": "ballistic", "cargo-bc": 60, "wind-form": "layers",
        "atm-form": "isa", "atm-dt": 5, "ground-elev": 408,
        "rp-pos": "geo", "tgt-lat": 47.3769, "tgt-lon": 8.5417, "cur-lat": 47.3775, "cur-lon": 8.57,
        "ac-height-ref": "altitude_msl_m", "ac-height": 558, "ac-vel": "track", "ac-gs": 25, "ac-track": 270,
      },
      layers: [{ up: 10, speed: 3, from: 240 }, { up: 200, speed: 7, from: 255 }],
    },
    {
      id: "perth",
      label: "Measured sounding: 10 kg from 800 m above Perth Airport",
      values: {
        "rel-height": 800, "rel-vel": "heading", "vel-as": 30, "vel-heading": 270,
        "cargo-mass": 10, "cargo-cd": 1.05, "cargo-area": 0.09,
        "wind-form": "sounding", "sounding-text": PERTH, "ground-elev": 20,
        "tgt-east": 0, "tgt-north": 0, "ac-height": 800,
      },
    },
    {
      id: "stick",
      label: "A stick of three bundles into a 200 m drop zone (release point)",
      action: "release-point",
      values: {
        "rel-height": 150, "rel-vel": "track", "vel-gs": 24, "vel-track": 300,
        "cargo-mass": 10, "cargo-cd": 1.05, "cargo-area": 0.09,
        "wind-form": "from", "wind-speed": 6, "wind-from-deg": 300, "atm-form": "isa",
        "zone-form": "points", "zone-pos": "local", "stick-count": 3, "stick-interval": 1,
      },
      points: [{ east: 900, north: 400 }, { east: 1100, north: 400 }, { east: 1100, north: 600 }, { east: 900, north: 600 }],
    },
  ];

  /** Fills the form with an example: everything else back to empty. */
  function applyExample(example) {
    const form = $("#planner");
    const chosen = $("#example").value;
    form.reset();
    $("#example").value = chosen;
    for (const spec of Object.values(ROWS)) $(spec.list).replaceChildren();
    state.sounding = null;
    $("#sounding-info").textContent = "";
    for (const [name, value] of Object.entries({ ...COMMON, ...example.values })) {
      const radio = $$(`input[type="radio"]`).find((r) => r.name === name && r.value === String(value));
      if (radio) radio.checked = true;
      else setValue(document.getElementById(name), value);
    }
    for (const values of example.chutes || []) addRow("chute", values);
    for (const values of example.layers || []) addRow("layer", values);
    for (const values of example.points || []) addRow("point", values);
    refresh();
  }

  function setValue(input, value) {
    if (input) input.value = String(value);
  }

  // -------------------------------------------------------------------------------------------
  // Page state
  // -------------------------------------------------------------------------------------------

  const state = {
    runId: 0, // the latest run; answers of older runs are dropped
    rowSerial: 0, // makes the ids of list rows unique
    pendingAction: null, // what to send again once an access key is given
    sounding: null, // {text, levels} of the sounding last read
    terrainModels: undefined, // the file names of the server's elevation models, once known
    plotUrls: [], // blob: URLs to revoke on the next run
    downloadUrls: [],
    errors: new Map(), // input -> its error message element
    errorSerial: 0,
    inputProblems: [], // inputs that could not be read (no number, a bad paste), found while building a body
  };

  const ACTIONS = {
    impact: { path: "/v1/impact", label: "Impact", build: () => scenario() },
    "release-point": { path: "/v1/release-point", label: "Release point", build: () => releasePointBody() },
    dispersion: { path: "/v1/dispersion", label: "Dispersion", build: () => dispersionBody() },
  };

  // -------------------------------------------------------------------------------------------
  // Form structure: choices (radio groups and selects) and list rows
  // -------------------------------------------------------------------------------------------

  /** The value chosen in a radio group or a <select> of that name. */
  function variantValue(group) {
    const checked = $$(`input[type="radio"]:checked`).find((r) => r.name === group);
    if (checked) return checked.value;
    const select = $$("select[name]").find((s) => s.name === group);
    return select ? select.value : "";
  }

  /** Shows the sections of the chosen forms, updates units and pointers: run after any change. */
  function refresh() {
    for (const section of $$("[data-variant-group]")) {
      section.hidden = variantValue(section.dataset.variantGroup) !== section.dataset.variant;
    }
    // The models give the ground elevation with terrain: the field would be refused beside it.
    $("#ground-elev").disabled = $("#ground").value === "terrain";
    const sounding = variantValue("wind-form") === "sounding";
    $("#fs-atmosphere").disabled = sounding;
    $("#atm-sounding-note").hidden = !sounding;
    for (const select of $$("select[data-key-for]")) {
      const input = document.getElementById(select.dataset.keyFor);
      const unit = input && input.labels.length ? $(".unit", input.labels[0]) : null;
      if (unit) {
        unit.textContent = `(${select.selectedOptions[0].dataset.unit})`;
        unit.dataset.si = unit.textContent;
      }
      if (input) input.disabled = select.value === "";
    }
    for (const input of $$("[data-key], [data-key-select]")) {
      const container = input.closest("[data-path]");
      const key = keyOf(input);
      if (container && key) input.dataset.pointer = `${container.dataset.path}/${key}`;
      else delete input.dataset.pointer;
      if (input.type === "number") unitChoice(input);
    }
  }

  // -------------------------------------------------------------------------------------------
  // Units a crew types besides SI: knots, feet and pounds, converted here (the API takes SI only)
  // -------------------------------------------------------------------------------------------

  /** The units of each quantity and their size in SI; the first is SI. */
  const UNITS = {
    speed: [["m/s", 1], ["kt", 1852 / 3600], ["ft/s", 0.3048]],
    length: [["m", 1], ["ft", 0.3048]],
    mass: [["kg", 1], ["lb", 0.45359237]],
  };

  /** The quantity of a JSON field, by the unit its name ends with (null: SI only). */
  function quantityOf(key) {
    if (key.endsWith("_mps")) return "speed";
    if (key.endsWith("_m")) return "length";
    if (key.endsWith("_kg")) return "mass";
    return null;
  }

  /** The unit <select> beside a number input, if it has one. */
  function unitSelectOf(input) {
    const next = input.nextElementSibling;
    return next && next.matches("select.unit-choice") ? next : null;
  }

  /** Gives a number input the unit <select> of its field's quantity and names the chosen unit in
   * its label; a field of another quantity (its key <select> changed) gets the other units. */
  function unitChoice(input) {
    const quantity = quantityOf(keyOf(input));
    let select = unitSelectOf(input);
    if (select && select.dataset.quantity !== quantity) {
      select.remove();
      select = null;
    }
    const label = input.labels.length ? input.labels[0] : null;
    if (quantity && !select) {
      const name = label ? label.firstChild.textContent.trim() : keyOf(input);
      const options = UNITS[quantity].map(([unit, factor]) => el("option", { value: String(factor) }, unit));
      select = el("select", { class: "unit-choice", "data-quantity": quantity, "aria-label": `unit of ${name}` }, ...options);
      input.after(select);
    }
    const unit = label ? $(".unit", label) : null;
    if (!unit) return;
    if (unit.dataset.si === undefined) unit.dataset.si = unit.textContent;
    const chosen = select && select.selectedIndex > 0 ? select.selectedOptions[0].textContent : null;
    unit.textContent = chosen ? unit.dataset.si.replace(/^\((m\/s|m|kg)(?=[ ,)])/, `(${chosen}`) : unit.dataset.si;
  }

  /** The JSON field an input fills: its own `data-key`, or the value of its key <select>. */
  function keyOf(input) {
    if (input.dataset.key) return input.dataset.key;
    const select = document.getElementById(input.dataset.keySelect || "");
    return select ? select.value : "";
  }

  const ROWS = {
    chute: { template: "#chute-template", list: "#chute-rows", add: "#add-chute", path: "/cargo/parachutes", max: 4 },
    layer: { template: "#layer-template", list: "#layer-rows", add: "#add-layer", path: "/wind/layers", max: 100 },
    point: { template: "#zone-point-template", list: "#zone-rows", add: "#add-zone-point", path: "/drop_zone/points", max: 200 },
  };

  /** Adds a parachute stage, a wind layer or a zone vertex from its template, with unique ids. */
  function addRow(kind, values = {}) {
    const spec = ROWS[kind];
    const list = $(spec.list);
    if (list.children.length >= spec.max) return null;
    const row = $(spec.template).content.firstElementChild.cloneNode(true);
    const prefix = `${kind}${++state.rowSerial}`;
    for (const input of $$("[data-lid]", row)) input.id = `${prefix}-${input.dataset.lid}`;
    for (const label of $$("label[data-for]", row)) label.htmlFor = `${prefix}-${label.dataset.for}`;
    for (const select of $$("[data-key-for]", row)) select.dataset.keyFor = `${prefix}-${select.dataset.keyFor}`;
    for (const input of $$("[data-key-select]", row)) input.dataset.keySelect = `${prefix}-${input.dataset.keySelect}`;
    for (const [lid, value] of Object.entries(values)) setValue($(`[data-lid="${lid}"]`, row), value);
    $(".remove", row).addEventListener("click", () => removeRow(kind, row));
    list.append(row);
    renumber(kind);
    return row;
  }

  /** Removes a row and keeps the keyboard focus nearby. */
  function removeRow(kind, row) {
    const next = row.nextElementSibling || row.previousElementSibling;
    row.remove();
    renumber(kind);
    const focus = next ? $("input, select", next) : $(ROWS[kind].add);
    focus.focus();
  }

  /** Numbers the rows of a list: their legends, buttons and JSON paths (/wind/layers/2). */
  function renumber(kind) {
    const spec = ROWS[kind];
    const rows = Array.from($(spec.list).children);
    rows.forEach((row, index) => {
      row.dataset.path = `${spec.path}/${index}`;
      for (const number of $$(".row-number", row)) number.textContent = String(index + 1);
    });
    $(spec.add).disabled = rows.length >= spec.max;
    refresh();
  }

  // -------------------------------------------------------------------------------------------
  // Building the JSON bodies from the filled inputs
  // -------------------------------------------------------------------------------------------

  /** Whether an input takes part: not in a hidden section, not disabled. */
  function isActive(input) {
    return !input.closest("[hidden]") && !input.matches(":disabled");
  }

  /** One input's value: a number, a string, or undefined when empty. */
  function readValue(input) {
    if (input.type === "number") {
      const text = input.value.trim();
      if (input.validity.badInput || (text !== "" && !Number.isFinite(Number(text)))) {
        state.inputProblems.push({ input, detail: "not a number" });
        return undefined;
      }
      const select = unitSelectOf(input);
      return text === "" ? undefined : Number(text) * (select ? Number(select.value) : 1);
    }
    const text = input.value.trim();
    return text === "" ? undefined : text;
  }

  /** The object of one container: its own active, filled inputs (not those of nested containers). */
  function collect(container) {
    const object = {};
    for (const input of $$("[data-key], [data-key-select]", container)) {
      if (input.closest("[data-path]") !== container || !isActive(input)) continue;
      const key = keyOf(input);
      const value = key ? readValue(input) : undefined;
      if (value !== undefined) object[key] = value;
    }
    return object;
  }

  const rowsOf = (kind) => Array.from($(ROWS[kind].list).children);

  /** The cargo, with its parachute stages when there are any. */
  function cargo() {
    const body = collect($("#cargo"));
    const stages = rowsOf("chute").map(collect);
    if (stages.length) body.parachutes = stages;
    return body;
  }

  /** Wind and atmosphere, or the sounding that gives both. */
  function weather(body) {
    switch (variantValue("wind-form")) {
      case "from":
        body.wind = collect($("#wind-from"));
        break;
      case "vector":
        body.wind = collect($("#wind-vector"));
        break;
      case "layers":
        body.wind = { layers: rowsOf("layer").map(collect) };
        break;
      case "sounding":
        body.sounding = { levels: state.sounding ? state.sounding.levels : [] };
        return;
      default: // calm: no wind field
    }
    const atmosphere = collect($(`#atm-${variantValue("atm-form")}`));
    if (!isEmpty(atmosphere)) body.atmosphere = atmosphere;
  }

  /** The scenario body of /v1/impact and /v1/trajectory. */
  function scenario() {
    const body = {
      release: { position: collect($("#release-position")), velocity: collect($("#release-velocity")) },
      cargo: cargo(),
    };
    weather(body);
    Object.assign(body, collect($("#top-level")));
    const origin = collect($("#origin"));
    if (!isEmpty(origin)) body.origin = origin;
    return body;
  }

  function addUncertainty(body) {
    const uncertainty = collect($("#uncertainty"));
    if (!isEmpty(uncertainty)) body.uncertainty = uncertainty;
    return body;
  }

  /**
   * The drop zone, or undefined for none: the vertex rows, or the pasted GeoJSON Polygon. A paste
   * that is not one is an input problem of the textarea (nothing is sent).
   */
  function dropZone() {
    switch (variantValue("zone-form")) {
      case "points":
        return { points: rowsOf("point").map(collect) };
      case "geojson":
        return pastedPolygon($("#zone-geojson"));
      default:
        return undefined;
    }
  }

  /** The Polygon geometry pasted in a textarea (a Feature's, or a one-feature collection's). */
  function pastedPolygon(textarea) {
    const problem = (detail) => {
      state.inputProblems.push({ input: textarea, detail });
      return undefined;
    };
    const text = textarea.value.trim();
    if (!text) return problem("paste a GeoJSON Polygon geometry here, or choose no drop zone");
    let geometry;
    try {
      geometry = JSON.parse(text);
    } catch (error) {
      return problem(`this is not JSON (${error.message})`);
    }
    if (geometry && geometry.type === "FeatureCollection" && Array.isArray(geometry.features) && geometry.features.length === 1) {
      geometry = geometry.features[0];
    }
    if (geometry && geometry.type === "Feature") geometry = geometry.geometry;
    if (!geometry || typeof geometry !== "object" || Array.isArray(geometry)) {
      return problem("this is JSON but not a GeoJSON object: paste a Polygon geometry, {\"type\": \"Polygon\", \"coordinates\": [[[lon, lat], ...]]}");
    }
    if (geometry.type !== "Polygon") {
      const what = typeof geometry.type === "string" ? `a ${geometry.type}` : "an object without a GeoJSON type";
      return problem(`this is ${what}; the drop zone must be one Polygon geometry`);
    }
    return geometry;
  }

  /** The stick, when a count is given; `aim` only where it is taken (the release point). */
  function stick(withAim) {
    const body = collect($("#stick"));
    if (body.count === undefined) return undefined;
    if (!withAim) delete body.aim;
    return body;
  }

  /** Adds the drop zone and the stick, when given. */
  function addZoneAndStick(body, withAim) {
    const zone = dropZone();
    if (zone) body.drop_zone = zone;
    const bundles = stick(withAim);
    if (bundles) body.stick = bundles;
    return body;
  }

  /** The body of /v1/dispersion: the scenario, its uncertainty and the method, zone and stick. */
  function dispersionBody() {
    return addZoneAndStick(Object.assign(addUncertainty(scenario()), collect($("#dispersion-options"))), false);
  }

  /** The body of /v1/release-point: target, aircraft, current position and the scenario's rest. */
  function releasePointBody() {
    const rest = scenario();
    delete rest.release;
    const body = {
      target: collect($("#target")),
      aircraft: { ...collect($("#aircraft")), velocity: collect($("#aircraft-velocity")) },
    };
    const current = collect($("#current"));
    if (!isEmpty(current)) body.current_position = current;
    Object.assign(body, rest, collect($("#rp-options")));
    return addZoneAndStick(addUncertainty(body), true);
  }

  /** The trajectory of a scenario (the impact and dispersion bodies, less their extra fields). */
  function trajectoryOf(body) {
    const { uncertainty, method, samples, seed, keep_points, drop_zone, stick: bundles, ...scenarioOnly } = body;
    return scenarioOnly;
  }

  /** The trajectory of the drop a release plan describes: released at its point and velocity. */
  function plannedTrajectory(body, answer) {
    const {
      target, aircraft, current_position, optimize, target_radius_m, probability, region_spacing_m, uncertainty, drop_zone,
      stick: bundles, ...rest
    } = body;
    const point = answer.release_point;
    const velocity = answer.release_velocity;
    const position = point.lat_deg !== undefined
      ? { lat_deg: point.lat_deg, lon_deg: point.lon_deg, up_m: point.up_m }
      : { east_m: point.east_m, north_m: point.north_m, up_m: point.up_m };
    return {
      release: { position, velocity: { east_mps: velocity.east_mps, north_mps: velocity.north_mps, up_mps: velocity.up_mps } },
      ...rest,
    };
  }

  const onEarth = (body) => Boolean(body.origin) || (body.release && body.release.position.lat_deg !== undefined);
  const planOnEarth = (body) => Boolean(body.origin) || body.target.lat_deg !== undefined
    || (body.current_position && body.current_position.lat_deg !== undefined);

  // -------------------------------------------------------------------------------------------
  // Talking to the API
  // -------------------------------------------------------------------------------------------

  /**
   * POSTs JSON (or text/plain) with the access key when one is kept. Never throws: the answer is
   * {ok, status, response} or {ok: false, status, problem}.
   */
  async function post(path, payload, { text = false } = {}) {
    const headers = { "content-type": text ? "text/plain" : "application/json" };
    const key = storedKey();
    if (key) headers.authorization = `Bearer ${key}`;
    let response;
    try {
      response = await fetch(path, { method: "POST", headers, body: text ? payload : JSON.stringify(payload) });
    } catch (error) {
      return { ok: false, status: 0, problem: { title: "No answer", detail: `the server could not be reached (${error.message})` } };
    }
    const type = response.headers.get("content-type") || "";
    if (response.ok) return { ok: true, status: response.status, response };
    let problem = { status: response.status, title: response.statusText, detail: "" };
    try {
      problem = type.includes("json") ? await response.json() : { ...problem, detail: (await response.text()).slice(0, 300) };
    } catch {
      // An unreadable error body: the status line says enough.
    }
    if (response.status === 401) askForKey();
    return { ok: false, status: response.status, problem };
  }

  /** A problem in one line: "422 Unprocessable Entity: invalid field ...". */
  function problemText(reply) {
    const problem = reply.problem || {};
    const head = [reply.status || "", problem.title || ""].join(" ").trim();
    return problem.detail ? `${head}: ${problem.detail}` : head;
  }

  /** Reads the pasted sounding into levels (POST /v1/soundings), unless it was read already. */
  async function ensureSounding(force = false) {
    const textarea = $("#sounding-text");
    const info = $("#sounding-info");
    const text = textarea.value;
    if (!force && state.sounding && state.sounding.text === text) return true;
    state.sounding = null;
    if (!text.trim()) {
      showFieldError(textarea, "paste a University of Wyoming sounding first");
      return false;
    }
    info.textContent = "Reading the sounding…";
    const reply = await post("/v1/soundings", text, { text: true });
    if (!reply.ok) {
      info.textContent = "";
      const errors = (reply.problem && reply.problem.errors) || [];
      if (errors.length) for (const error of errors) showFieldError(textarea, error.detail);
      else showFieldError(textarea, problemText(reply));
      return false;
    }
    const table = await reply.response.json();
    state.sounding = { text, levels: table.levels };
    const skipped = table.skipped_rows ? `, ${table.skipped_rows} rows without a temperature skipped` : "";
    info.textContent = `${table.title || "Sounding"}: ${table.levels.length} levels read${skipped}.`;
    return true;
  }

  // -------------------------------------------------------------------------------------------
  // Errors by their fields
  // -------------------------------------------------------------------------------------------

  /** The active input a JSON pointer names, if the form has one. */
  function inputFor(pointer) {
    const exact = $$("[data-pointer]").find((input) => input.dataset.pointer === pointer && isActive(input));
    if (exact) return exact;
    // The levels of a sounding come from the pasted table: their errors belong to it.
    if (pointer.startsWith("/sounding") && variantValue("wind-form") === "sounding") return $("#sounding-text");
    // So do a pasted zone's.
    if (pointer.startsWith("/drop_zone") && variantValue("zone-form") === "geojson") return $("#zone-geojson");
    return null;
  }

  /** The visible group (fieldset) that holds the deepest container on a pointer's path. */
  function groupFor(pointer) {
    let best = null;
    for (const container of $$("[data-path]")) {
      const path = container.dataset.path;
      const onPath = path !== "" && (pointer === path || pointer.startsWith(`${path}/`));
      if (onPath && isActive(container) && (!best || path.length > best.dataset.path.length)) best = container;
    }
    return best ? best.closest("fieldset") : null;
  }

  /** Shows a message next to an input, marks it invalid and points aria-describedby at it. */
  function showFieldError(input, detail) {
    let message = state.errors.get(input);
    if (!message) {
      message = el("p", { class: "field-error", id: `field-error-${++state.errorSerial}` });
      input.insertAdjacentElement("afterend", message);
      input.dataset.describedBefore = input.getAttribute("aria-describedby") || "";
      input.setAttribute("aria-invalid", "true");
      input.setAttribute("aria-describedby", `${message.id} ${input.dataset.describedBefore}`.trim());
      state.errors.set(input, message);
    }
    message.textContent = message.textContent ? `${message.textContent} ${detail}` : detail;
  }

  /** Removes every error message of the last send. */
  function clearErrors() {
    for (const [input, message] of state.errors) {
      message.remove();
      input.removeAttribute("aria-invalid");
      if (input.dataset.describedBefore) input.setAttribute("aria-describedby", input.dataset.describedBefore);
      else input.removeAttribute("aria-describedby");
      delete input.dataset.describedBefore;
    }
    state.errors.clear();
    const summary = $("#error-summary");
    summary.hidden = true;
    summary.replaceChildren();
  }

  /** Shows a problem: each error by its input, the others in the summary at the top. */
  function showProblem(reply) {
    const problem = reply.problem || {};
    const errors = Array.isArray(problem.errors) ? problem.errors : [];
    const unmatched = [];
    for (const error of errors) {
      const input = inputFor(error.pointer || "");
      if (input) showFieldError(input, error.detail);
      else unmatched.push(error);
    }
    const shownByFields = errors.length - unmatched.length;
    if (!errors.length) unmatched.push({ pointer: "", detail: problem.detail || problem.title || "no detail" });
    if (unmatched.length) showSummary(reply, unmatched, shownByFields);
    const first = unmatched.length ? $("#error-summary") : state.errors.keys().next().value;
    if (first) first.focus();
  }

  /** The summary (role="alert") of the errors that no input shows, linked to their groups. */
  function showSummary(reply, unmatched, shownByFields) {
    const summary = $("#error-summary");
    const list = el("ul");
    for (const error of unmatched) {
      const item = el("li", {}, error.pointer ? el("code", {}, error.pointer) : null, error.pointer ? ": " : "", error.detail);
      const group = error.pointer ? groupFor(error.pointer) : null;
      if (group) {
        if (!group.id) group.id = `group-${++state.errorSerial}`;
        const legend = $("legend", group);
        item.append(" ", el("a", { href: `#${group.id}` }, `(go to ${legend ? legend.textContent.trim() : "the fields"})`));
      }
      list.append(item);
    }
    const more = shownByFields ? el("p", {}, `${shownByFields} more shown by their fields.`) : null;
    const title = [reply.status || "", (reply.problem && reply.problem.title) || "Error"].join(" ").trim();
    summary.replaceChildren(...[el("h3", {}, `The server refused the request (${title})`), list, more].filter(Boolean));
    summary.hidden = false;
  }

  /** Inputs that could not be read (no number, a bad paste): shown like the server's errors, nothing is sent. */
  function showInputProblems() {
    for (const { input, detail } of state.inputProblems) showFieldError(input, detail);
    state.inputProblems[0].input.focus();
  }

  // -------------------------------------------------------------------------------------------
  // The answer as a table
  // -------------------------------------------------------------------------------------------

  const E = "m east";
  const N = "m north";

  function position(p) {
    if (!p) return "–";
    let text = `${fmt(p.east_m)} ${E}, ${fmt(p.north_m)} ${N}`;
    if (p.up_m) text += `, ${fmt(p.up_m)} m up`;
    if (p.altitude_msl_m !== undefined && p.altitude_msl_m !== p.up_m) text += ` (${fmt(p.altitude_msl_m)} m MSL)`;
    if (p.lat_deg !== undefined) text += `; ${fmt(p.lat_deg, 6)}° N, ${fmt(p.lon_deg, 6)}° E`;
    return text;
  }

  const displacement = (d) => (d ? `${fmt(d.east_m)} ${E}, ${fmt(d.north_m)} ${N}` : "");
  const wind = (w) => (w ? `${fmt(w.speed_mps, 2)} m/s from ${fmt(w.from_deg, 0)}° (toward ${fmt(w.east_mps, 2)} E, ${fmt(w.north_mps, 2)} N m/s)` : "–");
  const speed = (v, angle) => `${fmt(v.speed_mps, 2)} m/s${angle !== undefined ? `, ${fmt(angle, 1)}° below the horizontal` : ""} (vertical ${fmt(v.up_mps, 2)} m/s)`;

  function air(at) {
    if (!at) return "–";
    const parts = [`${fmt(at.density_kg_m3, 4)} kg/m³`];
    if (at.temperature_c !== undefined) parts.push(`${fmt(at.temperature_c, 1)} °C`);
    if (at.pressure_hpa !== undefined) parts.push(`${fmt(at.pressure_hpa, 1)} hPa`);
    return `${parts.join(", ")} at ${fmt(at.up_m, 0)} m up`;
  }

  const list = (items) => el("ul", { class: "cell-list" }, ...items.map((item) => el("li", {}, item)));

  /** One row per parachute stage: its opening and what happens if it fails. */
  function stageRows(stages) {
    return (stages || []).map((stage) => {
      const lines = [];
      if (stage.deployed) {
        lines.push(`deploys at ${fmt(stage.deploy_time_s, 2)} s, ${fmt(stage.deploy_speed_mps, 1)} m/s through the air`);
        lines.push(`fully open at ${fmt(stage.full_open_time_s, 2)} s, ${fmt(stage.height_lost_m, 1)} m below the release`);
        lines.push(`peak drag ${fmt(stage.peak_drag_force_n, 0)} N (${fmt(stage.peak_deceleration_g, 2)} g); opening load estimate ${fmt(stage.opening_force_estimate_n, 0)} N`);
      } else {
        lines.push("does not deploy before the impact");
      }
      const fails = stage.if_fails;
      if (fails) lines.push(`if it fails: lands at ${position(fails.impact)} after ${fmt(fails.time_of_fall_s, 2)} s, ${fmt(fails.impact_energy_j, 0)} J`);
      return [`Stage “${stage.name}”`, list(lines), "stages"];
    });
  }

  /** The lines of the terrain a fall met (`"ground": "terrain"`). */
  function terrainLines(t) {
    const aspect = t.impact_aspect_deg !== undefined ? `, downhill toward ${fmt(t.impact_aspect_deg, 0)}°` : ", level";
    return [
      `release ${fmt(t.release_height_above_terrain_m)} m above the terrain under it`,
      `impact on terrain at ${fmt(t.impact_terrain_msl_m)} m MSL, slope ${fmt(t.impact_slope_deg, 1)}°${aspect}`,
      t.ridge_clearance_m !== undefined
        ? `ridge clearance ${fmt(t.ridge_clearance_m)} m (the closest pass above the terrain before the impact)`
        : "ridge clearance: none (the height above the terrain only decreases)",
      `model ${t.model} (cells ${fmt(t.cell_east_m, 0)} × ${fmt(t.cell_north_m, 0)} m)`,
    ];
  }

  const terrainRow = (t) => t && ["Terrain", list(terrainLines(t)), "terrain"];

  const notesRow = (notes) => ["Notes", notes && notes.length ? list(notes) : "none", "notes"];

  /** The rows every impact-type answer has. */
  function fallRows(a) {
    return [
      ["Time of fall", `${fmt(a.time_of_fall_s, 3)} s`, "time_of_fall_s"],
      ["Impact point", position(a.impact), "impact"],
      ["Impact speed", speed(a.impact_velocity, a.impact_angle_deg), "impact_velocity"],
      ["Impact energy", `${fmt(a.impact_energy_j, 0)} J`, "impact_energy_j"],
      ["Ground distance", `${fmt(a.ground_distance_m)} m (path through the air ${fmt(a.total_distance_m)} m)`, "ground_distance_m"],
      ["Drift (by the wind)", `${fmt(a.drift_m)} m: ${displacement(a.drift)}`, "drift_m"],
      ["Forward throw", `${fmt(a.forward_throw_m)} m: ${displacement(a.forward_throw)}`, "forward_throw_m"],
      ["Ballistic wind", wind(a.ballistic_wind), "ballistic_wind"],
      ["Air at release", air(a.air && a.air.release), "air.release"],
      ["Air at the ground", air(a.air && a.air.ground), "air.ground"],
      terrainRow(a.terrain),
      ...stageRows(a.stages),
      a.ensemble_impacts && ["Ensemble members", list(a.ensemble_impacts.map((m) => `member ${m.member} (weight ${fmt(m.weight, 2)}): ${fmt(m.offset_m)} m off, ${position(m.impact)}`)), "ensemble_impacts"],
      a.frame && ["Frame origin", `${fmt(a.frame.lat_deg, 6)}° N, ${fmt(a.frame.lon_deg, 6)}° E, ground at ${fmt(a.frame.ground_elevation_m)} m MSL`, "frame"],
      ["Model", `${a.model}${a.solver ? `, ${a.solver.steps} steps` : ""}`, "model"],
    ];
  }

  /** The rows of a landing dispersion. */
  function dispersionRows(d) {
    const ellipse = (e) => `${fmt(e.semi_major_m)} × ${fmt(e.semi_minor_m)} m (semi-axes), major axis toward ${fmt(e.orientation_deg, 0)}°, p = ${fmt(e.probability, 3)}`;
    const cep = (c) => `CEP50 ${fmt(c.cep50_m)} m, CEP90 ${fmt(c.cep90_m)} m`;
    return [
      { section: `Dispersion (${d.method.replace("_", " ")}${d.samples ? `, ${d.samples} samples` : ""})` },
      ["Mean impact", position(d.mean_impact), "dispersion.mean_impact"],
      ["Standard deviations", `${fmt(d.sigma_east_m)} m east, ${fmt(d.sigma_north_m)} m north`, "dispersion.sigma"],
      ["1σ ellipse", ellipse(d.ellipse_1sigma), "dispersion.ellipse_1sigma"],
      ["2σ ellipse", ellipse(d.ellipse_2sigma), "dispersion.ellipse_2sigma"],
      ["Around the mean", cep(d.cep_around_mean), "dispersion.cep_around_mean"],
      ["Around the target", cep(d.cep_around_target), "dispersion.cep_around_target"],
      d.error_budget && d.error_budget.length && ["Largest errors", list(d.error_budget.slice(0, 4).map((c) => `${c.input}: σ ${fmtSmall(c.sigma)} ${c.unit}, ${fmt(100 * c.fraction, 1)} % of the variance`)), "dispersion.error_budget"],
      d.notes && d.notes.length && ["Dispersion notes", list(d.notes), "dispersion.notes"],
    ];
  }

  /** A probability from draws with its standard error (two significant digits). */
  const probability = (p) => (p ? `${fmt(p.probability, 4)} ± ${p.standard_error.toPrecision(2)} (standard error)` : "–");

  /** The rows of a drop zone: its area, the probabilities of landing inside and the edge's distances. */
  function zoneRows(z) {
    const inside = z.probability_inside || [];
    const edges = z.edge_distances;
    return [
      { section: "Drop zone" },
      ["Zone area", `${fmt(z.area_m2, 0)} m² (${z.vertices.length} vertices)`, "drop_zone.area_m2"],
      ["Nominal impact inside", z.nominal_inside ? "yes (exact inputs)" : "no: with exact inputs a bundle lands outside", "drop_zone.nominal_inside"],
      inside.length === 0 && ["Probability inside", "needs an uncertainty", "drop_zone.probability_inside"],
      ...inside.map((p, i) => [inside.length === 1 ? "Probability inside" : `Bundle ${i + 1} inside`, probability(p), `drop_zone.probability_inside.${i}`]),
      inside.length > 1 && ["Every bundle inside", probability(z.probability_all_inside), "drop_zone.probability_all_inside"],
      z.draws !== undefined && ["Draws counted", String(z.draws), "drop_zone.draws"],
      ["Edge from the nominal impact", edges
        ? `${fmt(edges.ahead_m)} m ahead, ${fmt(edges.behind_m)} m behind, ${fmt(edges.left_m)} m left, ${fmt(edges.right_m)} m right`
        : "none: a nominal impact is outside the zone", "drop_zone.edge_distances"],
    ];
  }

  /** The rows of a stick: its pattern, the aimed impact (release point) and each bundle. */
  function stickRows(s) {
    const direction = s.pattern_direction_deg !== undefined ? `, toward ${fmt(s.pattern_direction_deg, 1)}°` : "";
    const aimed = s.aimed;
    const bundle = (b) => {
      const spread = b.dispersion ? `; spread σ ${fmt(b.dispersion.sigma_east_m)} m east, ${fmt(b.dispersion.sigma_north_m)} m north` : "";
      return `exits at ${fmt(b.exit_s, 2)} s, falls ${fmt(b.time_of_fall_s, 3)} s; released at ${position(b.release)}; lands at ${position(b.impact)}${spread}`;
    };
    return [
      { section: `Stick of ${s.bundles.length} bundles` },
      ["Pattern length", `${fmt(s.pattern_length_m)} m${direction}`, "stick.pattern_length_m"],
      aimed && ["Aimed", `the ${aimed.aim === "center" ? "middle of the pattern" : `${aimed.aim} bundle's impact`}: ${position(aimed.impact)} (misses the target by ${fmtSmall(aimed.miss_distance_m)} m)`, "stick.aimed"],
      ...s.bundles.map((b, i) => [`Bundle ${i + 1}`, bundle(b), `stick.bundles.${i}`]),
    ];
  }

  /** The rows of an acceptability region, or the word that it is empty. */
  function regionRows(r) {
    const w = r.window;
    const across = r.across_track;
    const grid = `${r.columns} × ${r.rows} candidates ${fmt(r.spacing_m, 1)} m apart, ${r.draws} draws`;
    return [
      { section: `Acceptability region: every bundle inside with probability ${fmt(r.probability, 2)} or more` },
      ["Region area", r.parts.length
        ? `${fmt(r.area_m2, 0)} m² in ${r.parts.length} part${r.parts.length === 1 ? "" : "s"} (${grid})`
        : `empty: no green light reaches the probability (${grid})`, "acceptability_region.area_m2"],
      ["Best probability", `${fmt(r.best_probability, 4)} at ${position(r.best_release_point)}`, "acceptability_region.best_probability"],
      ["Green-light window", w
        ? `${fmt(w.start_m)} to ${fmt(w.end_m)} m along the run-in (${fmt(w.start_s, 2)} to ${fmt(w.end_s, 2)} s from the release point; ${fmt(w.length_m)} m, ${fmt(w.duration_s, 2)} s)`
        : "none along the run-in", "acceptability_region.window"],
      across && ["Across the track", `${fmt(across.left_m)} m left, ${fmt(across.right_m)} m right of the run-in line`, "acceptability_region.across_track"],
    ];
  }

  /** The heading search: by CEP90 (`dispersion`) or by the chance of landing inside (`drop_zone`). */
  function optimizationRow(o) {
    const tried = `${o.headings_evaluated} headings tried`;
    if (o.probability_all_inside !== undefined) {
      const intoWind = o.into_wind_heading_deg !== undefined
        ? `into the wind ${fmt(o.into_wind_heading_deg, 1)}°: ${fmt(o.into_wind_probability_all_inside, 4)}, ${fmt(o.into_wind_release_window_m)} m; `
        : "";
      return ["Best heading", `${fmt(o.heading_deg, 1)}°: every bundle inside in ${fmt(o.probability_all_inside, 4)} of the draws, release window ${fmt(o.release_window_m)} m (${intoWind}${tried})`, "optimization"];
    }
    return ["Best heading", `${fmt(o.heading_deg, 1)}°, CEP90 ${fmt(o.cep90_m)} m (into the wind ${fmt(o.into_wind_heading_deg, 1)}°: ${fmt(o.into_wind_cep90_m)} m; ${tried})`, "optimization"];
  }

  function impactTable(a) {
    return [...fallRows(a), ...(a.dispersion ? dispersionRows(a.dispersion) : []), notesRow(a.notes)].filter(Boolean);
  }

  function releaseTable(a) {
    const rows = [
      ["Release point", position(a.release_point), "release_point"],
      ["Run-in", `track ${fmt(a.track_deg, 1)}° at ${fmt(a.ground_speed_mps, 1)} m/s ground speed; heading ${fmt(a.heading_deg, 1)}° at ${fmt(a.airspeed_mps, 1)} m/s airspeed`, "track_deg"],
      ["Wind at release", wind(a.wind_at_release), "wind_at_release"],
      ["Time of fall", `${fmt(a.time_of_fall_s, 3)} s`, "time_of_fall_s"],
      ["Predicted impact", `${position(a.predicted_impact)} (misses the target by ${fmtSmall(a.miss_distance_m)} m)`, "predicted_impact"],
      a.distance_to_release_m !== undefined && ["From the aircraft now", `${fmt(a.distance_to_release_m)} m along the track, ${fmt(a.time_to_release_s, 1)} s to release, ${fmt(a.time_to_impact_s, 1)} s to impact; ${fmt(a.cross_track_error_m)} m off the run-in line`, "distance_to_release_m"],
      ["Impact speed", speed(a.impact_velocity), "impact_velocity"],
      ["Impact energy", `${fmt(a.impact_energy_j, 0)} J`, "impact_energy_j"],
      ["Drift and forward throw", `drift ${fmt(a.drift_m)} m, forward throw ${fmt(a.forward_throw_m)} m`, "drift_m"],
      a.height_lost_m !== undefined && ["Canopy", `${fmt(a.height_lost_m, 1)} m lost until fully open, ${fmt(a.forward_travel_m, 1)} m forward travel, ${fmt(a.time_under_canopy_s, 1)} s under canopy`, "height_lost_m"],
      ["Ballistic wind", wind(a.ballistic_wind), "ballistic_wind"],
      ["Air at release", air(a.air.release), "air.release"],
      ["Air at the ground", air(a.air.ground), "air.ground"],
      terrainRow(a.terrain),
      a.optimization && optimizationRow(a.optimization),
      a.release_window && ["Release window", list(windowLines(a.release_window)), "release_window"],
      ...stageRows(a.stages),
      a.frame && ["Frame origin", `${fmt(a.frame.lat_deg, 6)}° N, ${fmt(a.frame.lon_deg, 6)}° E`, "frame"],
      ["Model", a.model, "model"],
      notesRow(a.notes),
      // The sections, after the notes of the whole answer.
      ...(a.dispersion ? dispersionRows(a.dispersion) : []),
      ...(a.stick ? stickRows(a.stick) : []),
      ...(a.drop_zone ? zoneRows(a.drop_zone) : []),
      ...(a.acceptability_region ? regionRows(a.acceptability_region) : []),
    ];
    return rows.filter(Boolean);
  }

  function windowLines(w) {
    const span = (s) => `${fmt(s.start_m)} to ${fmt(s.end_m)} m along the track (${fmt(s.duration_s, 2)} s)`;
    const lines = [`within ${fmt(w.target_radius_m)} m of the target`];
    if (w.exact) lines.push(`exact inputs: ${span(w.exact)}`);
    if (w.probable) lines.push(`with probability ${fmt(w.probability, 2)}: ${span(w.probable)}`);
    if (w.best_probability !== undefined) lines.push(`best probability ${fmt(w.best_probability, 3)}`);
    return lines;
  }

  function dispersionTable(a) {
    return [
      ...fallRows(a.nominal),
      notesRow(a.nominal.notes),
      ...dispersionRows(a.dispersion),
      ...(a.stick ? stickRows(a.stick) : []),
      ...(a.drop_zone ? zoneRows(a.drop_zone) : []),
    ].filter(Boolean);
  }

  /** Draws the answer's table: rows of [label, value, field] and {section} headings. */
  function renderAnswer(action, answer) {
    const rows = action === "impact" ? impactTable(answer) : action === "release-point" ? releaseTable(answer) : dispersionTable(answer);
    const body = el("tbody");
    for (const row of rows) {
      if (row.section) {
        body.append(el("tr", {}, el("th", { colspan: "2", scope: "colgroup", class: "section" }, row.section)));
        continue;
      }
      const [label, value, field] = row;
      body.append(el("tr", {}, el("th", { scope: "row" }, label), el("td", { "data-field": field }, value)));
    }
    const table = el("table", { class: "answer-table", id: "answer-table" }, el("caption", {}, `${ACTIONS[action].label}: ${ACTIONS[action].path}`), body);
    $("#answer").replaceChildren(table);
  }

  /** A one-line summary for the live region. */
  function summaryOf(action, a) {
    if (action === "impact") return `Lands ${position(a.impact)} after ${fmt(a.time_of_fall_s, 2)} s at ${fmt(a.impact_velocity.speed_mps, 1)} m/s.`;
    const all = a.drop_zone && a.drop_zone.probability_all_inside;
    const inside = all ? ` Inside the drop zone with probability ${fmt(all.probability, 4)}.` : "";
    if (action === "release-point") return `Release at ${position(a.release_point)}; ${fmt(a.time_of_fall_s, 2)} s fall.${inside}`;
    const d = a.dispersion;
    return `Mean impact ${position(d.mean_impact)}; CEP50 ${fmt(d.cep_around_mean.cep50_m)} m, CEP90 ${fmt(d.cep_around_mean.cep90_m)} m.${inside}`;
  }

  function announce(text) {
    $("#status").textContent = text;
  }

  // -------------------------------------------------------------------------------------------
  // Plots: the API's SVG as blob: images
  // -------------------------------------------------------------------------------------------

  function revokeAll(urls) {
    for (const url of urls.splice(0)) URL.revokeObjectURL(url);
  }

  /** The plots of an answer: [{path, body, caption, alt}]. */
  function plotsOf(action, body, trajectory, answer) {
    const fall = action === "dispersion" ? answer.nominal : answer;
    const impact = fall.impact || fall.predicted_impact;
    const trajectoryPlot = {
      path: "/v1/trajectory?format=svg",
      body: trajectory,
      caption: action === "release-point" ? "The planned drop: side view and plan view" : "Trajectory: side view and plan view",
      alt: `Trajectory, side and plan view: falls ${fmt(fall.time_of_fall_s, 2)} s and lands ${position(impact)}.`,
    };
    if (action === "impact") return [trajectoryPlot];
    // The plots of a body with a zone or a stick draw them too (the zone, the bundles, the region).
    const zone = answer.drop_zone;
    const extras = [answer.stick && `the ${answer.stick.bundles.length} bundles`, zone && "the drop zone", answer.acceptability_region && "the acceptability region"].filter(Boolean);
    const drawn = extras.length ? `, ${extras.join(", ")}` : "";
    const all = zone && zone.probability_all_inside;
    const inside = all ? ` Probability of landing inside the zone: ${fmt(all.probability, 4)}.` : "";
    if (action === "dispersion") {
      const d = answer.dispersion;
      return [{
        path: "/v1/dispersion?format=svg",
        body,
        caption: `Landing dispersion: the 1σ and 2σ ellipses${drawn}`,
        alt: `Landing ellipses around ${position(d.mean_impact)}: 2σ semi-axes ${fmt(d.ellipse_2sigma.semi_major_m)} by ${fmt(d.ellipse_2sigma.semi_minor_m)} m, CEP90 ${fmt(d.cep_around_mean.cep90_m)} m.${inside}`,
      }, trajectoryPlot];
    }
    return [{
      path: "/v1/release-point?format=svg",
      body,
      caption: `Release plan: target, release point and run-in${drawn}`,
      alt: `Release plan: release at ${position(answer.release_point)} on track ${fmt(answer.track_deg, 0)}°, impact ${position(answer.predicted_impact)}.${inside}`,
    }, trajectoryPlot];
  }

  /** Shows each plot in its own figure; a plot that fails leaves a short message instead. */
  async function showPlots(plots, runId) {
    revokeAll(state.plotUrls);
    const container = $("#plots");
    container.replaceChildren();
    await Promise.all(plots.map((plot) => drawPlot(container, plot, runId)));
  }

  async function drawPlot(container, plot, runId) {
    const slot = el("p", { class: "hint plot-slot" }, "Drawing…");
    const figure = el("figure", { class: "plot" }, slot, el("figcaption", {}, plot.caption));
    container.append(figure);
    const fail = (why) => {
      slot.className = "plot-missing";
      slot.textContent = `No plot: ${why}`;
    };
    const reply = await post(plot.path, plot.body);
    if (runId !== state.runId) return undefined;
    if (!reply.ok) return fail(problemText(reply));
    const url = URL.createObjectURL(await reply.response.blob());
    if (runId !== state.runId) return URL.revokeObjectURL(url);
    state.plotUrls.push(url);
    const image = el("img", { alt: plot.alt, class: "plot-image" });
    image.addEventListener("load", () => slot.replaceWith(image), { once: true });
    image.addEventListener("error", () => fail("the image could not be shown"), { once: true });
    image.src = url;
    return undefined;
  }

  // -------------------------------------------------------------------------------------------
  // Downloads: CSV and GeoJSON as blob: links
  // -------------------------------------------------------------------------------------------

  /** Points a download link at a blob, or disables it (no href, aria-disabled) with a reason. */
  function setLink(link, url, filename) {
    if (url) {
      link.href = url;
      link.download = filename;
      link.removeAttribute("aria-disabled");
      link.removeAttribute("role");
    } else {
      // A link without a target, announced as a disabled link (the WAI-ARIA pattern).
      link.removeAttribute("href");
      link.setAttribute("role", "link");
      link.setAttribute("aria-disabled", "true");
    }
  }

  async function download(link, path, body, filename, runId) {
    const reply = await post(path, body);
    if (runId !== state.runId) return "";
    if (!reply.ok) {
      setLink(link, null);
      return problemText(reply);
    }
    const url = URL.createObjectURL(await reply.response.blob());
    if (runId !== state.runId) {
      URL.revokeObjectURL(url);
      return "";
    }
    state.downloadUrls.push(url);
    setLink(link, url, filename);
    return "";
  }

  /** Fetches the trajectory (CSV, GeoJSON) and, for a release plan, the plan's GeoJSON. */
  async function prepareDownloads(action, body, trajectory, runId) {
    revokeAll(state.downloadUrls);
    const links = { csv: $("#dl-csv"), geojson: $("#dl-geojson"), plan: $("#dl-plan") };
    Object.values(links).forEach((link) => setLink(link, null));
    const note = $("#geojson-note");
    $("#dl-plan-item").hidden = action !== "release-point";
    const jobs = [download(links.csv, "/v1/trajectory?format=csv", trajectory, "trajectory.csv", runId)];
    if (onEarth(trajectory)) {
      note.textContent = "";
      jobs.push(download(links.geojson, "/v1/trajectory?format=geojson", trajectory, "trajectory.geojson", runId)
        .then((why) => { if (why) note.textContent = `(${why})`; }));
    } else {
      note.textContent = "(needs a latitude/longitude release or an origin: see “Ground, model and frame”)";
    }
    if (action === "release-point" && planOnEarth(body)) {
      jobs.push(download(links.plan, "/v1/release-point?format=geojson", body, "release-plan.geojson", runId));
    }
    await Promise.all(jobs);
  }

  // -------------------------------------------------------------------------------------------
  // Copy as curl, and the access key
  // -------------------------------------------------------------------------------------------

  const shellQuote = (text) => `'${text.replaceAll("'", "'\\''")}'`;

  /** The curl command of a request; the key, if any, as $AIRDROP_KEY (never the key itself). */
  function curlOf(path, body) {
    const parts = ["curl -s", shellQuote(`${window.location.origin}${path}`), "-H 'content-type: application/json'"];
    if (storedKey()) parts.push('-H "Authorization: Bearer $AIRDROP_KEY"');
    parts.push(`-d ${shellQuote(JSON.stringify(body))}`);
    return parts.join(" ");
  }

  function showCurl(path, body) {
    $("#curl").textContent = curlOf(path, body);
    $("#copy-curl").disabled = false;
    $("#copy-status").textContent = "";
  }

  async function copyCurl() {
    const pre = $("#curl");
    const status = $("#copy-status");
    try {
      await navigator.clipboard.writeText(pre.textContent);
      status.textContent = "Copied to the clipboard.";
    } catch {
      window.getSelection().selectAllChildren(pre);
      status.textContent = "The browser did not allow copying: the command is selected, press Ctrl+C.";
    }
  }

  /** A 401: show the key form (the run that got it focuses it); a kept key was refused. */
  function askForKey() {
    const refused = Boolean(storedKey());
    storeKey("");
    $("#key-hint-refused").hidden = !refused;
    $("#key-form").hidden = false;
  }

  function saveKey(event) {
    event.preventDefault();
    const input = $("#key-input");
    const key = input.value.trim();
    if (!key) return input.focus();
    storeKey(key);
    input.value = "";
    $("#key-form").hidden = true;
    return run(state.pendingAction || "impact");
  }

  function forgetKey() {
    storeKey("");
    $("#key-input").value = "";
    $("#key-form").hidden = true;
    announce("The access key is forgotten.");
  }

  // -------------------------------------------------------------------------------------------
  // Running an action
  // -------------------------------------------------------------------------------------------

  function clearAnswer(message) {
    $("#answer").replaceChildren(el("p", { class: "hint" }, message));
    revokeAll(state.plotUrls);
    $("#plots").replaceChildren();
  }

  /**
   * Learns which elevation models the server loaded (GET /v1/terrain, a GeoJSON
   * FeatureCollection) and says so under the ground option; without any, "terrain" is disabled.
   * Left for a later run when the server does not answer it.
   */
  async function checkTerrain() {
    const headers = {};
    const key = storedKey();
    if (key) headers.authorization = `Bearer ${key}`;
    let features;
    try {
      const response = await fetch("/v1/terrain", { headers });
      if (!response.ok) return;
      features = (await response.json()).features;
    } catch {
      return;
    }
    if (!Array.isArray(features)) return;
    state.terrainModels = features.map((feature) => (feature.properties && feature.properties.file) || "a model");
    const option = $('#ground option[value="terrain"]');
    const note = $("#terrain-note");
    if (!state.terrainModels.length) {
      option.disabled = true;
      note.textContent = "No elevation model is loaded on this server (its --terrain option loads them): the ground is the plane.";
      note.dataset.terrain = "none";
    } else {
      option.disabled = false;
      const count = state.terrainModels.length;
      note.textContent = `Terrain: ${count} elevation model${count === 1 ? "" : "s"} loaded (${state.terrainModels.join(", ")}). `
        + "It needs a latitude/longitude release or an origin, and takes the ground elevation from the models.";
      note.dataset.terrain = "loaded";
    }
  }

  /** Builds the body, sends it, and shows the answer, its plots and downloads. */
  async function run(action) {
    const spec = ACTIONS[action];
    const runId = ++state.runId;
    state.pendingAction = action;
    clearErrors();
    $("#results").setAttribute("aria-busy", "true");
    announce(`${spec.label}: computing…`);
    try {
      if (variantValue("wind-form") === "sounding" && !(await ensureSounding())) {
        announce(`${spec.label}: the sounding could not be read; see the message by it.`);
        return;
      }
      if (runId !== state.runId) return;
      state.inputProblems = [];
      const body = spec.build();
      if (state.inputProblems.length) {
        showInputProblems();
        announce(`${spec.label}: not sent, ${state.inputProblems.length} field(s) could not be read; see the message by each.`);
        return;
      }
      showCurl(spec.path, body);
      const reply = await post(spec.path, body);
      if (runId !== state.runId) return;
      if (reply.status === 401) {
        clearAnswer("No answer: this server asks for an access key.");
        announce(`${spec.label}: this server asks for an access key; enter it in the form above the answer.`);
        $("#key-input").focus();
        return;
      }
      // The server took the request (and its key, if it asks for one): learn its terrain once.
      if (state.terrainModels === undefined) await checkTerrain();
      if (runId !== state.runId) return;
      if (!reply.ok) {
        showProblem(reply);
        clearAnswer("No answer: the request was refused.");
        const count = (reply.problem && reply.problem.errors && reply.problem.errors.length) || 1;
        announce(`${spec.label}: the server refused the request (${problemText(reply)}); ${count} problem(s) shown.`);
        return;
      }
      const answer = await reply.response.json();
      renderAnswer(action, answer);
      announce(`${spec.label}: ${summaryOf(action, answer)}`);
      const trajectory = action === "release-point" ? plannedTrajectory(body, answer) : trajectoryOf(body);
      await Promise.all([
        showPlots(plotsOf(action, body, trajectory, answer), runId),
        prepareDownloads(action, body, trajectory, runId),
      ]);
    } catch (error) {
      announce(`${spec.label}: the page failed (${error.message}).`);
    } finally {
      if (runId === state.runId) {
        const results = $("#results");
        results.removeAttribute("aria-busy");
        // How many runs have finished, answer, plots and downloads: what a test can wait for.
        results.dataset.completedRuns = String(Number(results.dataset.completedRuns || 0) + 1);
      }
    }
  }

  // -------------------------------------------------------------------------------------------
  // Wiring
  // -------------------------------------------------------------------------------------------

  function init() {
    const select = $("#example");
    for (const example of EXAMPLES) select.append(el("option", { value: example.id }, example.label));
    const form = $("#planner");
    form.addEventListener("change", refresh);
    form.addEventListener("submit", (event) => {
      event.preventDefault();
      const action = event.submitter && ACTIONS[event.submitter.value] ? event.submitter.value : "impact";
      run(action);
    });
    $("#load-example").addEventListener("click", () => {
      const example = EXAMPLES.find((candidate) => candidate.id === select.value) || EXAMPLES[0];
      applyExample(example);
      run(example.action || "impact");
    });
    $("#add-chute").addEventListener("click", () => {
      const row = addRow("chute", { name: `stage ${rowsOf("chute").length + 1}` });
      if (row) $("input", row).focus();
    });
    $("#add-layer").addEventListener("click", () => {
      const row = addRow("layer");
      if (row) $("input", row).focus();
    });
    $("#add-zone-point").addEventListener("click", () => {
      const row = addRow("point");
      if (row) $$("input", row).find(isActive).focus();
    });
    $("#read-sounding").addEventListener("click", async () => {
      clearErrors();
      await ensureSounding(true);
    });
    $("#copy-curl").addEventListener("click", copyCurl);
    $("#key-form").addEventListener("submit", saveKey);
    $("#key-forget").addEventListener("click", forgetKey);
    applyExample(EXAMPLES[0]);
    run("impact");
  }

  init();
})();
