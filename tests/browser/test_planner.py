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
