"""The workbench in a real Chromium (Playwright with Debian's ``chromium``; no browser download).

One server (``stickslip serve --port 0``, as a user starts it) and one browser for the module;
skipped with the reason when the browser or Playwright is missing. With the environment variable
``STICKSLIP_SCREENSHOTS=DIR`` the screenshots of docs/workbench.md are written to DIR.
"""

import os
import re
import select
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest

from stickslip.config import preset_text

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
if CHROMIUM is None:
    pytest.skip("Debian's chromium is not installed (`apt-get install chromium`, as .ci/run "
                "does): the browser tests need it", allow_module_level=True)
sync_api = pytest.importorskip("playwright.sync_api",
                               reason="the playwright package (extra web) is not installed")
pytest.importorskip("fastapi", reason="the web extra is not installed")

START_TIMEOUT = 120.0  # [s] the server prints its URL once the app is built
UI_TIMEOUT = 120_000  # [ms] a run (the first compiles or loads numba's cache)
REPOSITORY = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def server():
    environment = {**os.environ, "PYTHONPATH": os.pathsep.join(
        [str(REPOSITORY / "src"), *filter(None, [os.environ.get("PYTHONPATH")])])}
    process = subprocess.Popen([sys.executable, "-m", "stickslip", "serve", "--port", "0",
                                "--workers", "2"], stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, text=True, env=environment)
    try:
        ready, _, _ = select.select([process.stdout], [], [], START_TIMEOUT)
        line = process.stdout.readline() if ready else ""
        match = re.search(r"http://127\.0\.0\.1:\d+/", line)
        assert match, f"no URL printed: {line!r} {process.poll()}"
        yield match.group(0)
    finally:
        process.terminate()
        try:
            process.wait(timeout=20)
        except subprocess.TimeoutExpired:
            process.kill()
            process.wait()
    assert "Traceback" not in process.stderr.read()


@pytest.fixture(scope="module")
def browser():
    with sync_api.sync_playwright() as playwright:
        chromium = playwright.chromium.launch(executable_path=CHROMIUM,
                                              args=["--no-sandbox", "--disable-gpu"])
        try:
            yield chromium
        finally:
            chromium.close()


def open_page(browser, server):
    page = browser.new_page(viewport={"width": 1400, "height": 1000})
    page.set_default_timeout(UI_TIMEOUT)
    page.goto(server)
    page.wait_for_function("document.getElementById('status').textContent.startsWith('ready')")
    return page


def screenshot(page, name: str, tmp_path: Path, selector: str | None = None) -> Path:
    folder = Path(os.environ.get("STICKSLIP_SCREENSHOTS") or tmp_path)
    target = folder / name
    (page.locator(selector) if selector else page).screenshot(path=str(target))
    assert target.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    return target


def run_and_read(page) -> float:
    """Click Run, wait for this run's curve; the mean speed [m/s] the page shows."""
    count = page.evaluate("window.workbench.runs.length")
    page.click("#run")
    page.wait_for_function(f"window.workbench.runs.length > {count}")
    return float(page.get_attribute("#m-mean_speed", "data-value"))


def test_load_edit_run_and_the_speed_falls_with_the_preload(browser, server, tmp_path):
    page = open_page(browser, server)
    assert page.input_value("#f-contact_normal_force") == "5 N"  # SPA35XS, Table 5.1
    assert page.locator("#signal-plot .trace").count() >= 1  # the live signal
    assert page.locator("#spectrum-plot .trace").count() >= 1  # and its spectrum
    light = run_and_read(page)
    traces = page.evaluate("document.getElementById('displacement-plot').data.length")
    assert traces == 2  # oscillating and moving mass
    assert 1.0e-3 < light < 1.8e-3  # Fig.5.6's 1.4 mm/s (identified drive)
    assert page.text_content("#m-free_oscillation_frequency").strip() != "—"
    screenshot(page, "workbench.png", tmp_path)
    page.click("#loadcurve")  # SPA35XS stalls in ~2000 periods against the soft spring
    page.wait_for_function("document.getElementById('more-summary').textContent"
                           ".includes('blocked force')")
    blocked = float(re.search(r"blocked force ([\d.]+) N", page.text_content("#more-summary"))[1])
    assert 0.3 < blocked < 2.0  # below the thrust bound μs·F_N = 2 N
    screenshot(page, "workbench-loadcurve.png", tmp_path, "#more-panel")
    page.fill("#f-contact_normal_force", "7 N")
    heavy = run_and_read(page)
    assert 0 < heavy < 0.5 * light  # more preload, lower speed near the ~30 V threshold
    page.click("#compare")
    assert page.evaluate("document.getElementById('compare-plot').data.length") == 4
    screenshot(page, "workbench-compare.png", tmp_path, "#compare-panel")
    page.click("#frf")  # the stuck modes of Fig.5.7 (2302, 6005 Hz on this model)
    page.wait_for_function("document.getElementById('more-summary').textContent"
                           ".includes('resonances')")
    resonances = [float(f) for f in re.findall(r"\d+", page.text_content("#more-summary"))]
    assert any(abs(f - 2302) < 60 for f in resonances), resonances
    screenshot(page, "workbench-frf.png", tmp_path, "#more-panel")
    page.fill("#map-frequencies", "1kHz:2kHz:2")
    page.fill("#map-voltages", "40V:150V:3")
    page.click("#map")
    page.wait_for_function("document.getElementById('map-plot').data !== undefined")
    assert page.evaluate("document.getElementById('map-progress').value") == 1
    speeds = page.evaluate("document.getElementById('map-plot').data.map((t) => t.y)")
    assert all(row[0] < row[1] < row[2] for row in speeds)  # faster with the voltage
    screenshot(page, "workbench-map.png", tmp_path, "#more-panel")
    with page.expect_download() as download:
        page.click("#download-motor-toml")
    assert "normal_force" in Path(download.value.path()).read_text(encoding="utf-8")
    page.close()


def test_a_bad_value_shows_its_error_next_to_the_field(browser, server, tmp_path):
    page = open_page(browser, server)
    page.fill("#f-contact_normal_force", "-5 N")
    error = page.locator("#e-contact_normal_force")
    error.wait_for(state="visible")
    page.wait_for_function("document.getElementById('e-contact_normal_force').textContent"
                           ".includes('must be > 0')")
    assert "invalid" in page.get_attribute("#f-contact_normal_force", "class")
    page.click("#run")  # refused, beside the field again, and no run
    page.wait_for_function("document.getElementById('e-contact_normal_force').textContent"
                           ".includes('must be > 0')")
    screenshot(page, "workbench-error.png", tmp_path, "#motor-panel")
    page.fill("#f-contact_normal_force", "5 kg")
    page.wait_for_function("document.getElementById('e-contact_normal_force').textContent"
                           ".includes('wrong dimension')")
    page.fill("#f-contact_normal_force", "5 N")
    page.fill("#f-drive_amplitude", "400 V")
    page.wait_for_function("document.getElementById('e-drive_amplitude').textContent"
                           ".includes('voltage range')")
    assert page.text_content("#e-contact_normal_force") == ""
    page.fill("#f-drive_amplitude", "100 V")
    page.select_option("#f-drive_signal", "harmonic")  # its coefficients are to be given
    page.wait_for_function("document.getElementById('e-drive_coefficients').textContent"
                           ".includes('coefficients')")
    page.fill("#f-drive_coefficients", "1, 0.3")
    page.fill("#f-drive_phases", "0, 3.1")
    page.fill("#f-drive_dead_time", "0 ms")  # the lines at multiples of 2 kHz, the pattern's
    page.wait_for_function("document.getElementById('spectrum-plot').data[0].x[0] === 2000")
    lines = page.evaluate("document.getElementById('spectrum-plot').data[0].y")
    assert lines[1] / lines[0] == pytest.approx(0.3, rel=1e-6) and max(lines[2:]) < 1e-9
    page.set_input_files("#upload", files=[{"name": "junk.toml", "mimeType": "text/plain",
                                            "buffer": b"\x00\x01"}])
    page.wait_for_function("document.getElementById('form-error').textContent"
                           ".includes('junk.toml: binary content')")
    page.set_input_files("#upload", files=[{"name": "noise.toml", "mimeType": "text/plain",
                                            "buffer": preset_text("SPA-noise").encode()}])
    page.wait_for_function("document.getElementById('f-name').value === 'SPA-noise'")
    assert page.evaluate("window.workbench.runs.length") == 0
    assert "Traceback" not in page.content()
    page.close()


def test_twenty_concurrent_runs_in_two_tabs_complete_apart(browser, server):
    tabs = [open_page(browser, server) for _ in range(2)]
    tabs[1].select_option("#preset", "SPA-noise")
    tabs[1].wait_for_function("document.getElementById('f-name').value === 'SPA-noise'")
    post = """async (count) => {
        const state = window.workbench;
        const post = (body) => fetch('/api/run', {method: 'POST',
            headers: {'Content-Type': 'application/json'}, body: JSON.stringify(body)})
            .then((r) => r.json());
        window.pending = await Promise.all([...Array(count).keys()].map((i) => post({
            session: state.session, periods: 5 + i, fields: {}, drive: null})));
        return window.pending.map((job) => job.status);
    }"""
    poll = """async () => {
        const finished = [];
        for (let job of window.pending) {
            for (let poll = 0; poll < 4000 && !['done', 'error'].includes(job.status); poll++) {
                await new Promise((resolve) => setTimeout(resolve, 50));
                job = await fetch('/api/job?session=' + window.workbench.session + '&job=' +
                                  job.id).then((r) => r.json());
            }
            finished.push(job);
        }
        return finished.map((job) => [job.status, job.result && job.result.motor,
                                      job.result && job.result.periods, job.id, job.message]);
    }"""
    started = time.monotonic()
    for tab in tabs:  # both tabs' 20 runs are queued before any finishes
        assert set(tab.evaluate(post, 10)) <= {"queued", "running", "done"}
    results = [tab.evaluate(poll) for tab in tabs]
    assert time.monotonic() - started < 240
    for tab, rows, motor in zip(tabs, results, ("SPA35XS", "SPA-noise")):
        assert [row[0] for row in rows] == ["done"] * 10
        assert {row[1] for row in rows} == {motor}  # each tab ran its own motor
        assert [row[2] for row in rows] == list(range(5, 15))
    other = tabs[0].evaluate("(id) => fetch('/api/job?session=' + window.workbench.session + "
                             "'&job=' + id).then((r) => r.status)", results[1][0][3])
    assert other == 404
    for tab in tabs:
        tab.close()
