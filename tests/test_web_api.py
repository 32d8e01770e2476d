"""The workbench's JSON API (no browser): a thin layer that gives what the library gives."""

import dataclasses
import re
import time
import tomllib

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

pytest.importorskip("fastapi")
pytest.importorskip("httpx")

from fastapi.testclient import TestClient  # noqa: E402

from stickslip.cf import open_dataset  # noqa: E402
from stickslip.cli import main  # noqa: E402
from stickslip.config import load_motor, load_preset, preset_names, preset_text  # noqa: E402
from stickslip.signals import make_signal  # noqa: E402
from stickslip.simulate import simulate  # noqa: E402
from stickslip.web import create_app, forms  # noqa: E402
from stickslip.web.app import MAX_UPLOAD_BYTES  # noqa: E402
from stickslip.web.compute import MAX_MAP_POINTS, MAX_PERIODS  # noqa: E402

pytestmark = pytest.mark.filterwarnings("ignore::DeprecationWarning")
JOB_TIMEOUT = 120.0  # [s] a job of these tests takes well under a second once compiled


@pytest.fixture(scope="module")
def client():
    with TestClient(create_app(workers=2)) as test_client:
        yield test_client


def new_session(client) -> dict:
    response = client.post("/api/session", json={})
    assert response.status_code == 200
    return response.json()


def wait(client, session: str, job: dict) -> dict:
    deadline = time.monotonic() + JOB_TIMEOUT
    while job["status"] in ("queued", "running"):
        assert time.monotonic() < deadline, f"job {job['kind']} did not finish"
        time.sleep(0.05)
        job = client.get("/api/job", params={"session": session, "job": job["id"]}).json()
    return job


def run(client, start: dict, fields=None, drive=None, periods=10) -> dict:
    response = client.post("/api/run", json={"session": start["session"], "fields": fields or {},
                                             "drive": drive or start["drive"],
                                             "periods": periods})
    assert response.status_code == 200, response.json()
    job = wait(client, start["session"], response.json())
    assert job["status"] == "done", job["message"]
    return job["result"]


# -- the form is the motor file ----------------------------------------------------------------
@pytest.mark.parametrize("name", preset_names())
def test_every_field_read_back_from_its_text_gives_the_preset_motor(name):
    data = tomllib.loads(preset_text(name))
    rebuilt = dict(data)
    for field in forms.fields_of(data):  # every value through its text, as the page sends it
        value = forms.parse_value(field["value"], field["kind"], field["path"])
        node = rebuilt
        for part in field["section"].split(".") if field["section"] else ():
            node[part] = dict(node[part])
            node = node[part]
        node[field["key"]] = value
    assert forms.motor_of(rebuilt, origin=f"preset {name}") == load_preset(name)


@pytest.mark.parametrize("fields, drive, field, words", [
    ({"contact.normal_force": "-5 N"}, {}, "contact.normal_force", "must be > 0"),
    ({"contact.normal_force": "5 kg"}, {}, "contact.normal_force", "wrong dimension"),
    ({"contact.normal_force": "1e9 N"}, {}, "contact.normal_force", "outside the accepted range"),
    ({"contact.friction.sigma0": "-1 N/m"}, {}, "contact.friction.sigma0", ">= 0"),
    ({"structure.oscillating_mass": "nan g"}, {}, "structure.oscillating_mass", "finite"),
    ({"slider.mass": ""}, {}, "slider.mass", "empty"),
    ({}, {"amplitude": "300 V"}, "drive.amplitude", "voltage range"),
    ({}, {"dead_time": "-1 ms"}, "drive.dead_time", ">= 0"),
    ({}, {"signal": "x3"}, "drive.signal", "unknown signal"),
    ({}, {"frequency": "2 kV"}, "drive.frequency", "wrong dimension"),
])
def test_a_bad_value_is_one_line_that_names_its_field(client, fields, drive, field, words):
    start = new_session(client)
    response = client.post("/api/check", json={"session": start["session"], "fields": fields,
                                               "drive": {**start["drive"], **drive}})
    assert response.status_code == 400
    answer = response.json()
    assert answer["field"] == field and words in answer["error"]
    assert "\n" not in answer["error"] and "Traceback" not in answer["error"]


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(text=st.text(max_size=60), field=st.sampled_from(["contact.normal_force", "slider.mass",
                                                         "contact.friction.sigma0",
                                                         "actuator.name", "drive.amplitude"]))
def test_any_text_in_a_field_is_accepted_or_one_line_never_a_server_error(client, text, field):
    start = new_session(client)
    fields, drive = ({}, {**start["drive"], field[6:]: text}) if field.startswith("drive.") \
        else ({field: text}, start["drive"])
    response = client.post("/api/check", json={"session": start["session"], "fields": fields,
                                               "drive": drive})
    assert response.status_code in (200, 400), response.text
    if response.status_code == 400:
        assert response.json()["error"] and "\n" not in response.json()["error"]
    assert client.post("/api/session", json={}).status_code == 200  # the server goes on


# -- runs are the library's ---------------------------------------------------------------------
def test_a_run_gives_what_simulate_gives_and_more_preload_is_slower(client):
    start = new_session(client)
    motor = load_preset("SPA35XS")
    direct = simulate(motor, periods=10).metrics()
    result = run(client, start)
    for key in ("mean_speed", "step_size", "free_oscillation_frequency", "peak_current"):
        assert result["metrics"][key] == pytest.approx(direct[key], rel=1e-12)
    assert len(result["time"]) == len(result["moving_displacement"]) > 100
    # Near the ~30 V threshold (43.3 V, Fig.2.10) a larger preload holds the slider more in the
    # slip phase: the step shrinks (5 N -> 7 N).
    heavier = run(client, start, {"contact.normal_force": "7 N"})
    assert heavier["normal_force"] == 7.0
    assert 0 < heavier["metrics"]["mean_speed"] < 0.5 * result["metrics"]["mean_speed"]
    reference = simulate(motor.replace(contact=dataclasses.replace(motor.contact,
                                                                   normal_force=7.0)), 10)
    assert heavier["metrics"]["mean_speed"] == pytest.approx(reference.metrics()["mean_speed"],
                                                             rel=1e-12)


def test_the_signal_preview_is_the_signals_own_spectrum(client):
    start = new_session(client)
    drive = {"signal": "harmonic", "frequency": "1 kHz", "amplitude": "100 V",
             "dead_time": "1 ms", "direction": "1", "coefficients": "1, 0.3", "phases": "0, 3.1"}
    response = client.post("/api/signal", json={"session": start["session"], "drive": drive})
    assert response.status_code == 200, response.json()
    preview = response.json()
    signal = make_signal("harmonic", frequency=1e3, amplitude=100.0, dead_time=1e-3,
                         coefficients=(1.0, 0.3), phases=(0.0, 3.1))
    _, a_n, b_n = signal.fourier(forms.SPECTRUM_HARMONICS)
    np.testing.assert_allclose(preview["harmonic_amplitude"], np.hypot(a_n, b_n), rtol=1e-12)
    # the dead time doubles the period: the lines are at multiples of 1/(a + b) = 500 Hz
    assert preview["harmonic_frequency"][0] == pytest.approx(500.0)
    assert min(preview["voltage"]) >= -1e-9 and max(preview["voltage"]) <= 100.0 + 1e-9
    bad = client.post("/api/signal", json={"session": start["session"],
                                           "drive": {**drive, "phases": "0"}})
    assert bad.status_code == 400 and bad.json()["field"] == "drive.phases"


def test_downloads_are_the_run_motor_file_dataset_and_figure(client, tmp_path):
    start = new_session(client)
    result = run(client, start, {"contact.normal_force": "6 N"})
    params = {"session": start["session"], "run": result["run"]}
    text = client.get("/api/download/motor.toml", params=params)
    assert text.status_code == 200 and "attachment" in text.headers["content-disposition"]
    (tmp_path / "motor.toml").write_bytes(text.content)
    written = tomllib.loads(text.text)
    assert written["contact"]["normal_force"] == {"value": "6 N", "source": forms.EDITED_SOURCE}
    assert written["drive"]["frequency"]["source"] == "Fig.5.6"  # unchanged: its source kept
    motor = load_motor(config=tmp_path / "motor.toml")
    assert motor.contact.normal_force == 6.0
    assert motor == load_preset("SPA35XS").replace(
        contact=dataclasses.replace(load_preset("SPA35XS").contact, normal_force=6.0))
    netcdf = client.get("/api/download/result.nc", params=params)
    (tmp_path / "result.nc").write_bytes(netcdf.content)
    dataset = open_dataset(tmp_path / "result.nc")
    np.testing.assert_allclose(dataset["moving_displacement"].values[::10][-1],
                               simulate(motor, 10).dataset["moving_displacement"].values[::10][-1],
                               rtol=1e-12)
    assert dataset.attrs["Conventions"].startswith("CF-")
    figure = client.get("/api/download/displacements.png", params=params)
    assert figure.content[:8] == b"\x89PNG\r\n\x1a\n"


def test_on_demand_experiments_and_a_small_speed_map(client):
    from stickslip.experiments.frf import frf
    from stickslip.experiments.speedmap import speed_map

    start = new_session(client)
    request = {"session": start["session"], "fields": {}, "drive": start["drive"]}
    job = wait(client, start["session"],
               client.post("/api/experiment", json={**request, "kind": "frf"}).json())
    assert job["status"] == "done"
    direct = frf(load_preset("SPA35XS"), job["result"]["frequency"])
    np.testing.assert_allclose(job["result"]["resonances"], direct.attrs["resonances"])
    job = client.post("/api/map", json={**request, "frequencies": "2kHz:2kHz:1",
                                        "voltages": "40V:150V:2"}).json()
    job = wait(client, start["session"], job)
    assert job["status"] == "done" and job["progress"] == 1.0
    expected = speed_map(load_preset("SPA35XS"), [2e3], [40.0, 150.0], directions=(1,),
                         workers=1, progress=False)["mean_speed"].sel(direction=1).values
    np.testing.assert_allclose(job["result"]["mean_speed"], expected, rtol=1e-12)
    from stickslip.noise import estimate_noise

    job = wait(client, start["session"],
               client.post("/api/experiment", json={**request, "kind": "noise"}).json())
    assert job["result"]["dba"] == pytest.approx(estimate_noise(load_preset("SPA35XS")).dba,
                                                 rel=1e-12)
    unknown = client.post("/api/experiment", json={**request, "kind": "wear"})
    assert unknown.status_code == 400 and "known: loadcurve, frf, noise" in unknown.json()["error"]


# -- bounded, isolated --------------------------------------------------------------------------
@pytest.mark.parametrize("extra, path, words", [
    ({"periods": MAX_PERIODS + 1}, "/api/run", "outside 1..400"),
    ({"periods": "2.5"}, "/api/run", "whole number"),
    ({"frequencies": f"1kHz:2kHz:{MAX_MAP_POINTS + 1}", "voltages": "40V:150V:2"}, "/api/map",
     "more than the 10"),
    ({"frequencies": "1kHz:2kHz:2", "voltages": "40:150:2"}, "/api/map", None),
])
def test_inputs_are_bounded_with_a_message(client, extra, path, words):
    start = new_session(client)
    response = client.post(path, json={"session": start["session"], "drive": start["drive"],
                                       **extra})
    if words is None:  # bare voltages are plausible in SI: accepted
        assert response.status_code == 200
        wait(client, start["session"], response.json())
        return
    assert response.status_code == 400 and words in response.json()["error"]


@pytest.mark.parametrize("body, words", [
    (b"{", "not JSON"), (b"[1]", "a JSON object"), (b"[" * 100_000, "nested too deeply"),
    (b'{"session": "' + b"x" * 1_000_001 + b'"}', "over the limit of 1000000 bytes"),
])
def test_hostile_requests_are_one_line_and_the_server_goes_on(client, body, words):
    response = client.post("/api/check", content=body,
                           headers={"Content-Type": "application/json"})
    assert response.status_code == 400 and words in response.json()["error"]
    assert client.post("/api/session", json={}).status_code == 200


def test_uploads_are_bounded_and_read_as_motor_files(client):
    session = new_session(client)["session"]
    too_big = client.post("/api/upload", params={"session": session, "name": "big.toml"},
                          content=b"#" * (MAX_UPLOAD_BYTES + 1))
    assert too_big.status_code == 400 and "over the limit" in too_big.json()["error"]
    binary = client.post("/api/upload", params={"session": session, "name": "m.toml"},
                         content=b"\x00\xff")
    assert binary.status_code == 400 and binary.json()["error"].startswith("m.toml: ")
    text = preset_text("SPA-noise").replace('normal_force = { value = "', 'normal_force = '
                                            '{ value = "-')
    bad = client.post("/api/upload", params={"session": session, "name": "m.toml"},
                      content=text.encode())
    assert bad.status_code == 200 and bad.json()["error"]["field"] == "contact.normal_force"
    good = client.post("/api/upload", params={"session": session, "name": "m.toml"},
                       content=preset_text("SPA-noise").encode())
    assert good.status_code == 200 and good.json()["error"] is None
    assert {f["path"]: f["value"] for f in good.json()["fields"]}["name"] == "SPA-noise"


def test_tabs_do_not_see_each_others_motors_or_jobs(client):
    first, second = new_session(client), new_session(client)
    assert client.post("/api/preset", json={"session": second["session"],
                                            "preset": "SPA-noise"}).status_code == 200
    mine = run(client, first)
    assert mine["motor"] == "SPA35XS"
    other = client.get("/api/job", params={"session": second["session"], "job": mine["run"]})
    assert other.status_code == 404 and "not a job of this tab" in other.json()["error"]
    download = client.get("/api/download/motor.toml", params={"session": second["session"],
                                                              "run": mine["run"]})
    assert download.status_code == 404
    assert client.post("/api/run", json={"session": "forged"}).status_code == 404


# -- the command -----------------------------------------------------------------------------
def test_serve_refuses_another_host_without_the_flag_and_a_busy_port(capsys):
    assert main(["serve", "--host", "0.0.0.0"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--allow-remote" in err
    from stickslip.cli.serve import listening_socket

    taken = listening_socket("127.0.0.1", 0)
    try:
        assert main(["serve", "--port", str(taken.getsockname()[1])]) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and "cannot listen on 127.0.0.1" in err
    finally:
        taken.close()
    assert main(["serve", "--preset", "SPA99"]) == 2
    assert "unknown preset 'SPA99'" in capsys.readouterr().err


def test_serve_on_another_address_with_the_flag_warns_and_prints_its_url():
    import os
    import select
    import subprocess
    import sys
    from pathlib import Path

    source = str(Path(__file__).resolve().parents[1] / "src")
    environment = {**os.environ, "PYTHONPATH": os.pathsep.join(
        [source, *filter(None, [os.environ.get("PYTHONPATH")])])}
    # 127.0.0.2 is this machine's loopback too: another address, still local to the test
    process = subprocess.Popen([sys.executable, "-m", "stickslip", "serve", "--host",
                                "127.0.0.2", "--allow-remote", "--port", "0"],
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                               env=environment)
    try:
        ready, _, _ = select.select([process.stdout], [], [], 120)
        line = process.stdout.readline() if ready else ""
    finally:
        process.terminate()
        _, err = process.communicate(timeout=30)
    assert re.match(r"stickslip workbench at http://127\.0\.0\.2:\d+/ ", line), line
    assert "stickslip: warning: listening on 127.0.0.2" in err and "no authentication" in err


def test_jobs_waiting_are_bounded_per_tab_and_a_failing_job_is_its_one_line():
    import threading

    from stickslip.errors import ResourceLimitError, SimulationError
    from stickslip.web.jobs import MAX_PENDING_PER_SESSION, Workbench

    bench = Workbench(tomllib.loads(preset_text("SPA35XS")), workers=1)
    try:
        session, other = bench.new_session(), bench.new_session()
        release = threading.Event()
        jobs = [bench.submit(session, "run", lambda job: {"ok": release.wait(60)})
                for _ in range(MAX_PENDING_PER_SESSION)]
        with pytest.raises(ResourceLimitError, match="jobs waiting"):
            bench.submit(session, "run", lambda job: {})
        def unstable(job):
            raise SimulationError("SPA35XS: the state became non-finite at t = 1 s")

        def bug(job):
            raise ZeroDivisionError("float division by zero")

        failing = [bench.submit(other, "run", work) for work in (unstable, bug)]  # its own bound
        release.set()
        deadline = time.monotonic() + JOB_TIMEOUT
        while any(j.status in ("queued", "running") for j in jobs + failing):
            assert time.monotonic() < deadline
            time.sleep(0.01)
        assert all(j.status == "done" and j.result == {"ok": True} for j in jobs)
        assert failing[0].status == "error" and failing[0].message.startswith("SPA35XS: the state")
        assert failing[1].message == ("internal error (ZeroDivisionError: float division by "
                                      "zero)")
    finally:
        bench.close()
