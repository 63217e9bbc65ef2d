"""The planner page (GET /) in headless Chromium, through selenium and Debian's chromedriver.

Run by .ci/browser.sh, which starts the release binary twice and sets AIRDROP_URL (the server's base
URL, with the SRTM elevation model of tests/data/terrain loaded), AIRDROP_KEYED_URL and AIRDROP_KEY
(a second server, without elevation models, that requires that access key), AIRDROP_SCREENSHOT
(where to save the first view) and AXE_JS (axe-core's axe.min.js, injected to check the page). Every number the page shows is checked
against what the API answers for the very body the page sent, read back from its "copy as curl"
command; requests of the test itself go through urllib.
"""

import json
import os
import re
import shutil
import subprocess
import urllib.error
import urllib.request

import pytest
from selenium import webdriver
from selenium.webdriver.chrome.service import Service
from selenium.webdriver.common.by import By
from selenium.webdriver.common.keys import Keys
from selenium.webdriver.support.ui import Select, WebDriverWait

BASE = os.environ.get("AIRDROP_URL", "http://127.0.0.1:8080").rstrip("/")
KEYED = os.environ.get("AIRDROP_KEYED_URL", "").rstrip("/")
KEY = os.environ.get("AIRDROP_KEY", "")
SCREENSHOT = os.environ.get("AIRDROP_SCREENSHOT")
CHROMIUM = os.environ.get("CHROMIUM", "/usr/bin/chromium")
CHROMEDRIVER = os.environ.get("CHROMEDRIVER", "/usr/bin/chromedriver")
AXE_JS = os.environ.get("AXE_JS")
TIMEOUT_S = 30


# ---------------------------------------------------------------------------------------------
# Helpers
# ---------------------------------------------------------------------------------------------


def api(path, body):
    """POSTs JSON to the server; returns (status, content type, body bytes)."""
    request = urllib.request.Request(
        BASE + path, data=json.dumps(body).encode(), headers={"content-type": "application/json"}, method="POST"
    )
    try:
        with urllib.request.urlopen(request, timeout=TIMEOUT_S) as response:
            return response.status, response.headers.get("content-type", ""), response.read()
    except urllib.error.HTTPError as error:
        return error.code, error.headers.get("content-type", ""), error.read()


def sent_request(driver):
    """The (path, body) of the request the page sent last, parsed from its curl command."""
    command = driver.find_element(By.ID, "curl").text
    match = re.fullmatch(r"curl -s '([^']*)' -H 'content-type: application/json'(?: -H \"[^\"]*\")? -d '(.*)'", command, re.S)
    assert match, f"not the curl command of a JSON request: {command!r}"
    url, body = match.groups()
    assert url.startswith(BASE + "/v1/"), url
    return url[len(BASE):], json.loads(body.replace("'\\''", "'"))


def completed_runs(driver):
    return int(driver.find_element(By.ID, "results").get_attribute("data-completed-runs") or 0)


def wait_for_run(driver, before):
    """Waits until the page has finished one more run (answer, plots and downloads)."""
    WebDriverWait(driver, TIMEOUT_S).until(lambda d: completed_runs(d) > before)


def shown_number(driver, field):
    """The first number in the answer table's cell of `field` (data-field)."""
    text = driver.find_element(By.CSS_SELECTOR, f'#answer-table td[data-field="{field}"]').text
    return float(re.search(r"-?\d+(?:\.\d+)?", text).group())


NUMBER = r"-?\d+(?:\.\d+)?(?:e-?\d+)?"


def shown_numbers(driver, field):
    """Every number in the answer table's cell of `field`, in order."""
    text = driver.find_element(By.CSS_SELECTOR, f'#answer-table td[data-field="{field}"]').text
    return [float(number) for number in re.findall(NUMBER, text)]


def cell_text(driver, field):
    return driver.find_element(By.CSS_SELECTOR, f'#answer-table td[data-field="{field}"]').text


def assert_shown(shown, exact, digits):
    """A number shown with `digits` decimals is the exact one rounded."""
    assert abs(shown - exact) <= 0.5 * 10**-digits + 1e-9, (shown, exact, digits)


def assert_probability_shown(shown, exact):
    """A probability shown as `p ± e`: p with 4 decimals, its standard error with 2 significant digits."""
    assert len(shown) == 2, shown
    assert_shown(shown[0], exact["probability"], 4)
    error = exact["standard_error"]
    assert abs(shown[1] - error) <= (0.051 * error if error else 0), (shown[1], error)


def click(driver, element_id):
    """Clicks a control after scrolling it to the middle of the view: at the bottom edge the sticky
    buttons would take the click."""
    element = driver.find_element(By.ID, element_id)
    driver.execute_script("arguments[0].scrollIntoView({block: 'center'})", element)
    element.click()


def enter_zone_points(driver, points):
    """Enters a drop zone as local vertices, one row per (east, north)."""
    click(driver, "zone-form-points")
    for index, (east, north) in enumerate(points):
        click(driver, "add-zone-point")
        for key, value in (("east_m", east), ("north_m", north)):
            field = driver.find_element(By.CSS_SELECTOR, f'[data-pointer="/drop_zone/points/{index}/{key}"]')
            field.send_keys(Keys.CONTROL, "a")
            field.send_keys(str(value))


def paste_zone(driver, text):
    """Pastes text into the GeoJSON textarea of the drop zone."""
    click(driver, "zone-form-geojson")
    area = driver.find_element(By.ID, "zone-geojson")
    area.send_keys(Keys.CONTROL, "a")
    area.send_keys(Keys.DELETE)
    area.send_keys(text)


def enter_stick(driver, count, interval_s, exit_jitter_s=None, aim=None):
    set_number(driver, "stick-count", count)
    set_number(driver, "stick-interval", interval_s)
    if exit_jitter_s is not None:
        set_number(driver, "stick-jitter", exit_jitter_s)
    if aim is not None:
        Select(driver.find_element(By.ID, "stick-aim")).select_by_value(aim)


def field_message(driver, element_id):
    """The text of the messages an input is described by."""
    described = driver.find_element(By.ID, element_id).get_attribute("aria-describedby") or ""
    return " ".join(driver.find_element(By.ID, i).text for i in described.split())


def requested(driver, path):
    """Whether the page has fetched `path` (the browser's resource timing entries)."""
    names = driver.execute_script("return performance.getEntriesByType('resource').map((e) => e.name)")
    return BASE + path in names


def assert_zone_shown(driver, zone):
    """Every figure of the answer's drop_zone as the table shows it."""
    assert_shown(shown_numbers(driver, "drop_zone.area_m2")[0], zone["area_m2"], 0)
    assert shown_numbers(driver, "drop_zone.area_m2")[1] == len(zone["vertices"])
    assert cell_text(driver, "drop_zone.nominal_inside").startswith("yes" if zone["nominal_inside"] else "no")
    inside = zone["probability_inside"]
    for index, probability in enumerate(inside):
        assert_probability_shown(shown_numbers(driver, f"drop_zone.probability_inside.{index}"), probability)
    if len(inside) > 1:
        assert_probability_shown(shown_numbers(driver, "drop_zone.probability_all_inside"), zone["probability_all_inside"])
    assert shown_numbers(driver, "drop_zone.draws") == [zone["draws"]]
    edges = zone.get("edge_distances")
    if edges is None:
        assert cell_text(driver, "drop_zone.edge_distances") == "none: a nominal impact is outside the zone"
        return
    for shown, key in zip(shown_numbers(driver, "drop_zone.edge_distances"), ("ahead_m", "behind_m", "left_m", "right_m"), strict=True):
        assert_shown(shown, edges[key], 1)


def severe_entries(driver, allowed=()):
    """The browser's SEVERE console entries, less those matching an `allowed` pattern."""
    entries = [entry for entry in driver.get_log("browser") if entry["level"] == "SEVERE"]
    return [entry for entry in entries if not any(re.search(pattern, entry["message"]) for pattern in allowed)]


def set_number(driver, element_id, value):
    """Types a value into an input, as a person would (select all, type)."""
    field = driver.find_element(By.ID, element_id)
    field.send_keys(Keys.CONTROL, "a")
    field.send_keys(str(value))


def press(driver, element_id):
    before = completed_runs(driver)
    driver.find_element(By.ID, element_id).click()
    wait_for_run(driver, before)


def plot_images(driver):
    return driver.find_elements(By.CSS_SELECTOR, "#plots figure img")


def loaded(driver, image):
    return driver.execute_script("return arguments[0].complete && arguments[0].naturalWidth", image) > 0


def axe_violations(driver):
    """axe-core's violations on the page as it is now (every rule axe runs by default)."""
    with open(AXE_JS, encoding="utf-8") as script:
        driver.execute_script(script.read())
    driver.set_script_timeout(60)
    result = driver.execute_async_script(
        "const done = arguments[arguments.length - 1];"
        "axe.run(document).then((r) => done({violations: r.violations}), (e) => done({error: String(e)}));"
    )
    assert "error" not in result, result
    return [
        f"{v['impact']} {v['id']}: {v['help']} at {[n['target'] for n in v['nodes']]}: "
        f"{[n.get('failureSummary') for n in v['nodes']]}"
        for v in result["violations"]
    ]


# ---------------------------------------------------------------------------------------------
# Fixtures
# ---------------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def browser():
    options = webdriver.ChromeOptions()
    options.binary_location = CHROMIUM
    for argument in ("--headless=new", "--no-sandbox", "--disable-dev-shm-usage", "--disable-gpu", "--window-size=1280,1250"):
        options.add_argument(argument)
    options.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    driver = webdriver.Chrome(service=Service(CHROMEDRIVER), options=options)
    yield driver
    driver.quit()


@pytest.fixture
def page(browser):
    """The page freshly loaded, its first answer (the seed reference drop) shown."""
    browser.get_log("browser")  # drain what earlier tests left
    browser.get(BASE + "/")
    wait_for_run(browser, 0)
    return browser


# ---------------------------------------------------------------------------------------------
# Tests
# ---------------------------------------------------------------------------------------------


def test_first_view_shows_the_answer_of_the_example(page):
    path, body = sent_request(page)
    assert path == "/v1/impact"
    status, _, answer = api(path, body)
    assert status == 200
    answer = json.loads(answer)
    assert abs(shown_number(page, "time_of_fall_s") - answer["time_of_fall_s"]) < 6e-4
    assert abs(shown_number(page, "impact_energy_j") - answer["impact_energy_j"]) < 0.6
    for label in ("Time of fall", "Impact point", "Impact speed", "Impact energy", "Drift", "Ballistic wind", "Air at release", "Notes"):
        assert label in page.find_element(By.ID, "answer-table").text
    assert "Lands" in page.find_element(By.ID, "status").text
    # The plot is there; the CSV download is ready.
    assert plot_images(page)
    assert page.find_element(By.ID, "dl-csv").get_attribute("href").startswith("blob:")
    assert page.find_element(By.ID, "dl-geojson").get_attribute("aria-disabled") == "true"
    assert "latitude/longitude" in page.find_element(By.ID, "geojson-note").text
    if SCREENSHOT:
        os.makedirs(os.path.dirname(SCREENSHOT) or ".", exist_ok=True)
        page.save_screenshot(SCREENSHOT)
    assert severe_entries(page) == []


def test_first_view_draws_the_trajectory_plot(page):
    images = plot_images(page)
    assert images, "no <img> in the plots area"
    WebDriverWait(page, TIMEOUT_S).until(lambda d: loaded(d, images[0]))
    assert images[0].get_attribute("src").startswith("blob:")
    assert "Trajectory" in images[0].get_attribute("alt")
    assert severe_entries(page) == []


def test_a_new_mass_gives_the_time_of_fall_the_api_answers(page):
    before = shown_number(page, "time_of_fall_s")
    set_number(page, "cargo-mass", 3.5)
    press(page, "btn-impact")
    path, body = sent_request(page)
    assert path == "/v1/impact" and body["cargo"]["mass_kg"] == 3.5
    status, _, answer = api(path, body)
    assert status == 200
    expected = json.loads(answer)["time_of_fall_s"]
    shown = shown_number(page, "time_of_fall_s")
    assert abs(shown - expected) < 6e-4, (shown, expected)
    assert abs(shown - before) > 0.01, "the time of fall did not change with the mass"
    assert severe_entries(page) == []


def test_knots_feet_and_pounds_are_sent_in_si(page):
    def unit(element_id, name):
        Select(page.find_element(By.CSS_SELECTOR, f"#{element_id} + select.unit-choice")).select_by_visible_text(name)

    unit("cargo-mass", "lb")
    set_number(page, "cargo-mass", 22)
    unit("rel-height", "ft")
    set_number(page, "rel-height", 500)
    unit("vel-east", "kt")
    set_number(page, "vel-east", 60)
    press(page, "btn-impact")
    path, body = sent_request(page)
    assert abs(body["cargo"]["mass_kg"] - 22 * 0.45359237) < 1e-9, body["cargo"]
    assert abs(body["release"]["position"]["up_m"] - 500 * 0.3048) < 1e-9, body["release"]
    assert abs(body["release"]["velocity"]["east_mps"] - 60 * 1852 / 3600) < 1e-9, body["release"]
    label = page.find_element(By.CSS_SELECTOR, 'label[for="cargo-mass"]').text
    assert "(lb)" in label, label
    status, _, answer = api(path, body)
    assert status == 200
    assert abs(shown_number(page, "time_of_fall_s") - json.loads(answer)["time_of_fall_s"]) < 6e-4
    assert severe_entries(page) == []


def test_a_negative_mass_is_shown_by_the_mass_input(page):
    set_number(page, "cargo-mass", -1)
    press(page, "btn-impact")
    path, body = sent_request(page)
    status, content_type, problem = api(path, body)
    assert status == 422 and content_type == "application/problem+json"
    detail = next(e["detail"] for e in json.loads(problem)["errors"] if e["pointer"] == "/cargo/mass_kg")
    mass = page.find_element(By.ID, "cargo-mass")
    assert mass.get_attribute("aria-invalid") == "true"
    described = " ".join(page.find_element(By.ID, i).text for i in mass.get_attribute("aria-describedby").split())
    assert detail in described
    assert not page.find_element(By.ID, "error-summary").is_displayed(), "the error has its input: no summary"
    # Chromium logs the 422 itself as a network entry; nothing else may be logged.
    assert severe_entries(page, (r"/v1/impact - Failed to load resource: the server responded with a status of 422",)) == []
    # Fixed and sent again: the message is gone.
    set_number(page, "cargo-mass", 10)
    press(page, "btn-impact")
    assert mass.get_attribute("aria-invalid") is None
    assert not page.find_elements(By.CSS_SELECTOR, ".field-error")


def test_an_error_in_a_parachute_row_is_shown_by_that_row(page):
    Select(page.find_element(By.ID, "example")).select_by_value("bundle")
    press(page, "load-example")
    assert "cargo canopy" in page.find_element(By.ID, "answer-table").text
    # A name with a quote: the curl command escapes it for the shell, and runs as shown.
    name = page.find_element(By.CSS_SELECTOR, '[data-pointer="/cargo/parachutes/0/name"]')
    name.send_keys(Keys.CONTROL, "a")
    name.send_keys("pilot's canopy")
    press(page, "btn-impact")
    assert sent_request(page)[1]["cargo"]["parachutes"][0]["name"] == "pilot's canopy"
    assert "Stage “pilot's canopy”" in page.find_element(By.ID, "answer-table").text
    if shutil.which("curl"):
        command = page.find_element(By.ID, "curl").text
        answer = json.loads(subprocess.run(["bash", "-c", command], capture_output=True, check=True, timeout=TIMEOUT_S).stdout)
        assert answer["stages"][0]["name"] == "pilot's canopy"
        assert abs(shown_number(page, "time_of_fall_s") - answer["time_of_fall_s"]) < 6e-4
    drag = page.find_element(By.CSS_SELECTOR, '[data-pointer="/cargo/parachutes/0/rate_of_descent_mps"]')
    drag.send_keys(Keys.CONTROL, "a")
    drag.send_keys("-7")
    press(page, "btn-impact")
    assert drag.get_attribute("aria-invalid") == "true"
    message = page.find_element(By.ID, drag.get_attribute("aria-describedby").split()[0]).text
    assert "got -7" in message


def test_a_release_point_flown_at_an_indicated_airspeed_sends_it_as_such(page):
    Select(page.find_element(By.ID, "ac-as-kind")).select_by_value("indicated_airspeed_mps")
    press(page, "btn-release")
    path, body = sent_request(page)
    velocity = body["aircraft"]["velocity"]
    assert "indicated_airspeed_mps" in velocity and "airspeed_mps" not in velocity, velocity
    status, _, answer = api(path, body)
    assert status == 200, answer
    assert abs(shown_number(page, "time_of_fall_s") - json.loads(answer)["time_of_fall_s"]) < 6e-4
    assert severe_entries(page) == []


def test_release_point_and_dispersion_answer_as_the_api_does(page):
    for button, path in (("btn-release", "/v1/release-point"), ("btn-dispersion", "/v1/dispersion")):
        press(page, button)
        sent_path, body = sent_request(page)
        assert sent_path == path
        status, _, answer = api(path, body)
        assert status == 200
        answer = json.loads(answer)
        fall = answer.get("nominal", answer)
        assert abs(shown_number(page, "time_of_fall_s") - fall["time_of_fall_s"]) < 6e-4
        status, content_type, _ = api(path + "?format=svg", body)
        assert status == 200 and content_type.startswith("image/svg+xml")
        assert plot_images(page)
        WebDriverWait(page, TIMEOUT_S).until(lambda d: all(loaded(d, image) for image in plot_images(d)))
    assert "CEP90" in page.find_element(By.ID, "answer-table").text
    assert severe_entries(page) == []


ZONE = [(960, 460), (1040, 460), (1040, 540), (960, 540)]


def test_a_zone_of_vertices_and_a_stick_on_the_release_point_answer_as_the_api_does(page):
    """The first view's release point (target 1000 m east, 500 m north) into an 80 m square."""
    enter_zone_points(page, ZONE)
    enter_stick(page, 3, 1, exit_jitter_s=0.1)
    press(page, "btn-release")
    path, body = sent_request(page)
    assert path == "/v1/release-point"
    assert body["drop_zone"] == {"points": [{"east_m": east, "north_m": north} for east, north in ZONE]}, body
    assert body["stick"] == {"count": 3, "interval_s": 1, "exit_jitter_s": 0.1, "aim": "center"}, body
    status, _, answer = api(path, body)
    assert status == 200, answer
    answer = json.loads(answer)
    zone = answer["drop_zone"]
    assert len(zone["probability_inside"]) == 3 and zone["probability_all_inside"]["probability"] < 1, zone
    assert_zone_shown(page, zone)

    stick = answer["stick"]
    length, direction = shown_numbers(page, "stick.pattern_length_m")
    assert_shown(length, stick["pattern_length_m"], 1)
    assert_shown(direction, stick["pattern_direction_deg"], 1)
    aimed = shown_numbers(page, "stick.aimed")
    assert_shown(aimed[0], stick["aimed"]["impact"]["east_m"], 1)
    assert_shown(aimed[1], stick["aimed"]["impact"]["north_m"], 1)
    assert abs(aimed[2] - stick["aimed"]["miss_distance_m"]) <= 0.051 * stick["aimed"]["miss_distance_m"] + 1e-12
    for index, bundle in enumerate(stick["bundles"]):
        exact = [
            (bundle["exit_s"], 2), (bundle["time_of_fall_s"], 3),
            (bundle["release"]["east_m"], 1), (bundle["release"]["north_m"], 1), (bundle["release"]["up_m"], 1),
            (bundle["impact"]["east_m"], 1), (bundle["impact"]["north_m"], 1),
        ]
        # With an uncertainty each bundle has its own dispersion, whose spread the page shows.
        if "dispersion" in bundle:
            exact += [(bundle["dispersion"]["sigma_east_m"], 1), (bundle["dispersion"]["sigma_north_m"], 1)]
        shown = shown_numbers(page, f"stick.bundles.{index}")
        assert len(shown) == len(exact), (shown, bundle)
        for number, (value, digits) in zip(shown, exact):
            assert_shown(number, value, digits)

    region = answer["acceptability_region"]
    assert region["parts"], region
    area, parts, columns, rows, spacing, draws = shown_numbers(page, "acceptability_region.area_m2")
    assert_shown(area, region["area_m2"], 0)
    assert (parts, columns, rows, draws) == (len(region["parts"]), region["columns"], region["rows"], region["draws"])
    assert_shown(spacing, region["spacing_m"], 1)
    best, east, north = shown_numbers(page, "acceptability_region.best_probability")
    assert_shown(best, region["best_probability"], 4)
    assert_shown(east, region["best_release_point"]["east_m"], 1)
    assert_shown(north, region["best_release_point"]["north_m"], 1)
    window = region["window"]
    keys = (("start_m", 1), ("end_m", 1), ("start_s", 2), ("end_s", 2), ("length_m", 1), ("duration_s", 2))
    for number, (key, digits) in zip(shown_numbers(page, "acceptability_region.window"), keys, strict=True):
        assert_shown(number, window[key], digits)
    for number, key in zip(shown_numbers(page, "acceptability_region.across_track"), ("left_m", "right_m"), strict=True):
        assert_shown(number, region["across_track"][key], 1)

    # The plan's plot is the SVG of that body, which draws the zone, the region and the bundles.
    status, content_type, svg = api(path + "?format=svg", body)
    assert status == 200 and content_type.startswith("image/svg+xml")
    for legend in ("drop zone:", "green lights with", "nominal impacts"):
        assert legend in svg.decode(), legend
    assert requested(page, "/v1/release-point?format=svg")
    WebDriverWait(page, TIMEOUT_S).until(lambda d: all(loaded(d, image) for image in plot_images(d)))
    assert f"{zone['probability_all_inside']['probability']:.4f}" in plot_images(page)[0].get_attribute("alt")

    # Aimed at the first bundle's impact; then a probability no green light reaches: the region is empty.
    Select(page.find_element(By.ID, "stick-aim")).select_by_value("first")
    set_number(page, "rp-probability", 0.9999)
    press(page, "btn-release")
    path, body = sent_request(page)
    assert body["stick"]["aim"] == "first" and body["probability"] == 0.9999, body
    answer = json.loads(api(path, body)[2])
    assert answer["stick"]["aimed"]["aim"] == "first"
    assert "first bundle's impact" in cell_text(page, "stick.aimed")
    region = answer["acceptability_region"]
    assert region["parts"] == [] and region["best_probability"] < 0.9999, region
    assert cell_text(page, "acceptability_region.area_m2").startswith("empty: no green light reaches the probability")
    assert_shown(shown_numbers(page, "acceptability_region.best_probability")[0], region["best_probability"], 4)
    assert cell_text(page, "acceptability_region.window") == "none along the run-in"
    assert any("no green light" in note for note in answer["notes"]) and "no green light" in cell_text(page, "notes")
    assert_zone_shown(page, answer["drop_zone"])
    assert severe_entries(page) == []


def test_the_heading_most_likely_to_land_inside_the_zone_is_the_one_the_api_finds(page):
    enter_zone_points(page, ZONE)
    enter_stick(page, 2, 1)
    Select(page.find_element(By.ID, "rp-optimize")).select_by_value("drop_zone")
    press(page, "btn-release")
    path, body = sent_request(page)
    assert body["optimize"] == "drop_zone", body
    status, _, answer = api(path, body)
    assert status == 200, answer
    search = json.loads(answer)["optimization"]
    exact = [
        (search["heading_deg"], 1), (search["probability_all_inside"], 4), (search["release_window_m"], 1),
        (search["into_wind_heading_deg"], 1), (search["into_wind_probability_all_inside"], 4),
        (search["into_wind_release_window_m"], 1), (search["headings_evaluated"], 0),
    ]
    shown = shown_numbers(page, "optimization")
    assert len(shown) == len(exact), (shown, search)
    for number, (value, digits) in zip(shown, exact):
        assert_shown(number, value, digits)
    # Without a search the select sends nothing.
    Select(page.find_element(By.ID, "rp-optimize")).select_by_value("")
    press(page, "btn-release")
    assert "optimize" not in sent_request(page)[1]
    assert severe_entries(page) == []


def geodetic_dispersion(page):
    """The first view's drop on the earth (an origin at Zurich): its dispersion's answer."""
    set_number(page, "origin-lat", 47.3769)
    set_number(page, "origin-lon", 8.5417)
    press(page, "btn-dispersion")
    path, body = sent_request(page)
    status, _, answer = api(path, body)
    assert status == 200, answer
    return json.loads(answer)


def square_around(lat, lon, half_deg=0.0008):
    """A closed GeoJSON ring of a square around a position."""
    corners = [(-1, -1), (1, -1), (1, 1), (-1, 1), (-1, -1)]
    return [[lon + dx * half_deg, lat + dy * half_deg] for dx, dy in corners]


def test_a_pasted_geojson_polygon_is_sent_as_such_and_answered(page):
    impact = geodetic_dispersion(page)["nominal"]["impact"]
    polygon = {"type": "Polygon", "coordinates": [square_around(impact["lat_deg"], impact["lon_deg"])]}
    paste_zone(page, json.dumps(polygon, indent=2))
    # The dispersion takes a stick but no aim: the page leaves it out.
    enter_stick(page, 2, 0.5, aim="last")
    press(page, "btn-dispersion")
    path, body = sent_request(page)
    assert path == "/v1/dispersion"
    assert body["drop_zone"] == polygon, body["drop_zone"]
    assert body["stick"] == {"count": 2, "interval_s": 0.5}, body["stick"]
    status, _, answer = api(path, body)
    assert status == 200, answer
    answer = json.loads(answer)
    zone = answer["drop_zone"]
    assert zone["nominal_inside"] and len(zone["probability_inside"]) == 2, zone
    assert_zone_shown(page, zone)
    for index, bundle in enumerate(answer["stick"]["bundles"]):
        exit_s, fall_s = shown_numbers(page, f"stick.bundles.{index}")[:2]
        assert_shown(exit_s, bundle["exit_s"], 2)
        assert_shown(fall_s, bundle["time_of_fall_s"], 3)
    assert "spread σ" in cell_text(page, "stick.bundles.1")
    status, _, svg = api(path + "?format=svg", body)
    assert status == 200 and "drop zone:" in svg.decode()
    assert requested(page, "/v1/dispersion?format=svg")
    WebDriverWait(page, TIMEOUT_S).until(lambda d: all(loaded(d, image) for image in plot_images(d)))
    # A Feature is taken for its geometry.
    paste_zone(page, json.dumps({"type": "Feature", "properties": {"name": "DZ"}, "geometry": polygon}))
    press(page, "btn-dispersion")
    assert sent_request(page)[1]["drop_zone"] == polygon
    assert severe_entries(page) == []


def test_a_bad_geojson_paste_is_shown_at_the_textarea_and_sends_nothing(page):
    impact = geodetic_dispersion(page)["nominal"]["impact"]
    curl = page.find_element(By.ID, "curl").text
    for text, message in (
        ('{"type": "Polygon", "coordinates": [[[8.54, 47.37], [8.55', "this is not JSON"),
        ('{"type": "Point", "coordinates": [8.54, 47.37]}', "this is a Point; the drop zone must be one Polygon geometry"),
        ("[[8.54, 47.37], [8.55, 47.37], [8.55, 47.38]]", "not a GeoJSON object"),
        ("", "paste a GeoJSON Polygon geometry here"),
    ):
        paste_zone(page, text)
        press(page, "btn-release")
        area = page.find_element(By.ID, "zone-geojson")
        assert area.get_attribute("aria-invalid") == "true", text
        assert message in field_message(page, "zone-geojson"), (text, field_message(page, "zone-geojson"))
        assert page.switch_to.active_element == area
        assert "not sent" in page.find_element(By.ID, "status").text
        assert page.find_element(By.ID, "curl").text == curl, "a request was sent"
    # A polygon with a hole is JSON the server refuses: its message is shown at the textarea too.
    outer = square_around(impact["lat_deg"], impact["lon_deg"])
    paste_zone(page, json.dumps({"type": "Polygon", "coordinates": [outer, square_around(impact["lat_deg"], impact["lon_deg"], 0.0002)]}))
    press(page, "btn-dispersion")
    path, body = sent_request(page)
    status, _, problem = api(path, body)
    assert status == 422, problem
    errors = json.loads(problem)["errors"]
    assert [e["pointer"] for e in errors] == ["/drop_zone/coordinates/1"], errors
    assert page.find_element(By.ID, "zone-geojson").get_attribute("aria-invalid") == "true"
    assert errors[0]["detail"] in field_message(page, "zone-geojson")
    # No zone: sent without one, the message gone.
    click(page, "zone-form-none")
    press(page, "btn-dispersion")
    assert "drop_zone" not in sent_request(page)[1]
    assert page.find_element(By.ID, "zone-geojson").get_attribute("aria-invalid") is None
    assert severe_entries(page, (r"/v1/dispersion - Failed to load resource: the server responded with a status of 422",)) == []


@pytest.mark.skipif(not AXE_JS, reason="AXE_JS is not set (.ci/browser.sh sets it)")
def test_axe_finds_no_violation_with_the_zone_and_the_stick(page):
    # The example: the zone's vertex rows, the stick, and the release point's answer with the region.
    Select(page.find_element(By.ID, "example")).select_by_value("stick")
    press(page, "load-example")
    path, body = sent_request(page)
    assert path == "/v1/release-point" and len(body["drop_zone"]["points"]) == 4 and body["stick"]["count"] == 3, body
    assert page.find_element(By.ID, "zone-rows").is_displayed() and page.find_element(By.ID, "stick-count").is_displayed()
    assert page.find_element(By.CSS_SELECTOR, '#answer-table td[data-field="acceptability_region.area_m2"]')
    assert axe_violations(page) == []
    # The GeoJSON textarea with its message.
    paste_zone(page, "{")
    press(page, "btn-release")
    assert page.find_element(By.ID, "zone-geojson").get_attribute("aria-invalid") == "true"
    assert axe_violations(page) == []
    assert severe_entries(page) == []


def test_geodetic_example_offers_geojson(page):
    Select(page.find_element(By.ID, "example")).select_by_value("zurich")
    press(page, "load-example")
    link = page.find_element(By.ID, "dl-geojson")
    assert link.get_attribute("href").startswith("blob:") and link.get_attribute("download") == "trajectory.geojson"
    assert "° N" in page.find_element(By.CSS_SELECTOR, '#answer-table td[data-field="impact"]').text


def test_sounding_example_reads_the_pasted_table(page):
    Select(page.find_element(By.ID, "example")).select_by_value("perth")
    press(page, "load-example")
    assert "6 levels read" in page.find_element(By.ID, "sounding-info").text
    _, body = sent_request(page)
    assert len(body["sounding"]["levels"]) == 6 and "wind" not in body and "atmosphere" not in body


def test_the_keyboard_reaches_and_presses_impact(page):
    """Tab from the mass input reaches the Impact button; Enter, then Space, press it."""
    for key, mass in ((Keys.ENTER, 20), (Keys.SPACE, 30)):
        set_number(page, "cargo-mass", mass)
        for _ in range(150):
            if page.switch_to.active_element.get_attribute("id") == "btn-impact":
                break
            page.switch_to.active_element.send_keys(Keys.TAB)
        button = page.switch_to.active_element
        assert button.get_attribute("id") == "btn-impact", "Tab never reached the Impact button"
        assert page.execute_script("return getComputedStyle(arguments[0]).outlineStyle", button) != "none"
        before = completed_runs(page)
        button.send_keys(key)
        wait_for_run(page, before)
        assert sent_request(page)[1]["cargo"]["mass_kg"] == mass


def test_copy_as_curl_shows_the_command_and_says_what_happened(page):
    page.find_element(By.ID, "copy-curl").click()
    WebDriverWait(page, TIMEOUT_S).until(lambda d: d.find_element(By.ID, "copy-status").text)
    assert page.find_element(By.ID, "curl").text.startswith("curl -s '" + BASE + "/v1/impact'")
    assert severe_entries(page) == []


@pytest.mark.skipif(not AXE_JS, reason="AXE_JS is not set (.ci/browser.sh sets it)")
def test_axe_finds_no_violation_on_the_first_view(page):
    # The GeoJSON link is disabled here (the example's frame is local): the case axe once flagged.
    assert page.find_element(By.ID, "dl-geojson").get_attribute("aria-disabled") == "true"
    assert axe_violations(page) == []


def terrain_drop(page):
    """Asks for the example's drop released over the SRTM model (39.5 N, 40.4 E) onto the terrain."""
    WebDriverWait(page, TIMEOUT_S).until(lambda d: d.find_element(By.ID, "terrain-note").get_attribute("data-terrain"))
    assert page.find_element(By.ID, "terrain-note").get_attribute("data-terrain") == "loaded"
    assert "srtm_ref.tif" in page.find_element(By.ID, "terrain-note").text
    page.find_element(By.ID, "rel-pos-geo").click()
    set_number(page, "rel-lat", 39.5)
    set_number(page, "rel-lon", 40.4)
    Select(page.find_element(By.ID, "ground")).select_by_value("terrain")
    assert not page.find_element(By.ID, "ground-elev").is_enabled(), "the models give the ground elevation"
    press(page, "btn-impact")


def test_terrain_ground_shows_the_terrain_figures_the_api_answers(page):
    terrain_drop(page)
    path, body = sent_request(page)
    assert path == "/v1/impact" and body["ground"] == "terrain" and "ground_elevation_m" not in body, body
    status, _, answer = api(path, body)
    assert status == 200, answer
    terrain = json.loads(answer)["terrain"]
    assert abs(shown_number(page, "terrain") - terrain["release_height_above_terrain_m"]) < 0.06
    text = page.find_element(By.CSS_SELECTOR, '#answer-table td[data-field="terrain"]').text
    assert f"{terrain['impact_terrain_msl_m']:.1f} m MSL" in text, text
    assert f"slope {terrain['impact_slope_deg']:.1f}°" in text, text
    assert "ridge clearance" in text and "srtm_ref.tif" in text, text
    # The trajectory's plot (terrain profile and contours) loads; the downloads are ready.
    WebDriverWait(page, TIMEOUT_S).until(lambda d: plot_images(d) and all(loaded(d, image) for image in plot_images(d)))
    assert page.find_element(By.ID, "dl-geojson").get_attribute("href").startswith("blob:")
    assert severe_entries(page) == []
    if AXE_JS:
        assert axe_violations(page) == []


@pytest.mark.skipif(not KEYED, reason="AIRDROP_KEYED_URL is not set (.ci/browser.sh sets it)")
def test_a_401_asks_for_the_key_keeps_it_in_this_tab_and_never_writes_it_out(browser):
    browser.get_log("browser")
    browser.get(KEYED + "/")
    wait_for_run(browser, 0)
    assert browser.find_element(By.ID, "key-form").is_displayed()
    key_input = browser.switch_to.active_element
    assert key_input.get_attribute("id") == "key-input" and key_input.get_attribute("type") == "password"
    key_input.send_keys(KEY, Keys.ENTER)
    wait_for_run(browser, 1)
    assert "Lands" in browser.find_element(By.ID, "status").text
    assert not browser.find_element(By.ID, "key-form").is_displayed()
    assert browser.execute_script("return sessionStorage.getItem('airdrop-planner.access-key')") == KEY
    assert browser.execute_script("return localStorage.length") == 0
    curl = browser.find_element(By.ID, "curl").text
    assert '-H "Authorization: Bearer $AIRDROP_KEY"' in curl and KEY not in curl
    assert plot_images(browser)
    assert severe_entries(browser, (r"/v1/impact - Failed to load resource: the server responded with a status of 401",)) == []
    # This server has no elevation model: the page says so and offers the plane only.
    note = browser.find_element(By.ID, "terrain-note")
    assert note.get_attribute("data-terrain") == "none" and "No elevation model" in note.text, note.text
    assert not browser.find_element(By.CSS_SELECTOR, '#ground option[value="terrain"]').is_enabled()
