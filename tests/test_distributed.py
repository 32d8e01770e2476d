"""Sweeps on a Dask cluster: a real LocalCluster of 2 worker processes, a worker killed mid-sweep,
a client killed mid-sweep, and the bad inputs of --scheduler."""

import json
import os
from importlib import resources
import signal
import socket
import subprocess
import sys
import time

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from stickslip.config import load_preset
from stickslip.errors import ConfigError, SchedulerError
from stickslip.experiments import sweep
from stickslip.experiments.speedmap import speed_map

distributed = pytest.importorskip("distributed")
from stickslip.experiments import distributed as dask_backend  # noqa: E402

FREQUENCIES = [200.0, 500.0, 900.0, 1400.0]
VOLTAGES = [40.0, 70.0, 100.0, 130.0, 150.0]


@pytest.fixture(scope="module")
def cluster():
    import logging

    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None,
                                  silence_logs=logging.CRITICAL) as local:
        yield local


@pytest.fixture(scope="module")
def serial_map():
    """The reference: the same map on this process, no cluster."""
    return speed_map(load_preset("SPA35XS"), FREQUENCIES, VOLTAGES, workers=1, progress=False)


def _records(store):
    return [json.loads(line) for line in store.read_text().splitlines()[1:]]


class Spy:
    """A backend wrapper counting the cases it is given, optionally acting after a chunk."""

    def __init__(self, backend, after_first=None):
        self.backend, self.after_first, self.cases = backend, after_first, 0

    def chunking(self, cases, requested):
        return self.backend.chunking(cases, requested)

    def map(self, function, chunks):
        self.cases += sum(len(chunk) for chunk in chunks)
        for n, item in enumerate(self.backend.map(function, chunks)):
            if n == 0 and self.after_first is not None:
                self.after_first()
            yield item


def test_workers_are_warm_and_single_threaded(cluster):
    with distributed.Client(cluster, set_as_default=False) as client:
        backend = dask_backend.Dask(client=client)
        assert backend.workers == 2

        def state():
            import numba
            from threadpoolctl import threadpool_info

            from stickslip.experiments.batch import _run_periods

            return (len(_run_periods.signatures),
                    sorted({pool["num_threads"] for pool in threadpool_info()}))

        backend.client  # registers the warm-kernel plugin on every worker
        for compiled, blas_threads in client.run(state).values():
            assert compiled >= 1  # the batch kernel is compiled before the first task
            assert blas_threads in ([], [1])
        chunks = [[{"n": 1}], [{"n": 2}]]
        threads = dict(backend.map(_numba_threads, chunks))
        assert threads == {0: [1], 1: [1]}  # one numba thread inside every task


def _numba_threads(chunk):
    import numba

    return [numba.get_num_threads()] * len(chunk)


def test_chunks_amortise_scheduling_within_bounds(cluster):
    with distributed.Client(cluster, set_as_default=False) as client:
        backend = dask_backend.Dask(client=client)
        assert backend.chunking(10, 8) == 8  # never below what the experiment asks
        assert backend.chunking(1000, 8) == 1000 // (dask_backend.TASKS_PER_WORKER * 2)
        assert backend.chunking(10**6, 8) == dask_backend.MAX_CHUNK
        for cases in (1, 7, 80, 1000, 99_999):
            size = backend.chunking(cases, 1)
            tasks = -(-cases // size)
            assert tasks >= min(cases, dask_backend.TASKS_PER_WORKER * 2) or \
                size == dask_backend.MAX_CHUNK


def test_killed_worker_loses_and_duplicates_no_point(cluster, serial_map, tmp_path):
    motor = load_preset("SPA35XS")
    store = tmp_path / "map.jsonl"
    with distributed.Client(cluster, set_as_default=False) as client:
        backend = dask_backend.Dask(client=client)
        killed = []

        def kill_a_busy_worker():
            busy = [address for address, keys in client.processing().items() if keys]
            victim = busy[0]
            pid = client.run(os.getpid, workers=[victim])[victim]
            os.kill(pid, signal.SIGKILL)
            killed.append(victim)

        spy = Spy(backend, after_first=kill_a_busy_worker)
        with sweep.use_backend(spy):
            dask_map = speed_map(motor, FREQUENCIES, VOLTAGES, store=store, progress=False)
        assert killed  # a worker died while it held a task of the sweep
        client.wait_for_workers(2, timeout=120)  # the nanny restarts it for the next tests
    np.testing.assert_array_equal(dask_map["mean_speed"].values,
                                  serial_map["mean_speed"].values)
    keys = [record["key"] for record in _records(store)]
    assert len(keys) == len(set(keys)) == 2 * len(FREQUENCIES) * len(VOLTAGES)


def test_rerun_after_a_killed_client_resumes(cluster, serial_map, tmp_path):
    """The CLI's map on the cluster, killed once part of it is stored, then run again: only the
    missing points are computed and the map equals the serial one."""
    out = tmp_path / "map.nc"
    partial = tmp_path / "map.nc.partial.jsonl"
    argv = [sys.executable, "-m", "stickslip", "map", "--preset", "SPA35XS",
            "--frequencies", "200Hz:1400Hz:4", "--voltages", "40V:150V:5",
            "--scheduler", cluster.scheduler_address, "--out", str(out), "--quiet"]
    process = subprocess.Popen(argv, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    deadline = time.time() + 120
    while time.time() < deadline and process.poll() is None:
        if partial.exists() and len(partial.read_text().splitlines()) >= 2:
            break
        time.sleep(0.02)
    process.send_signal(signal.SIGKILL)
    process.wait()
    kept = len(_records(partial))
    assert 0 < kept < 40 and not out.exists(), process.stderr.read()
    motor = load_preset("SPA35XS")
    frequencies, voltages = np.linspace(200, 1400, 4), np.linspace(40, 150, 5)
    with distributed.Client(cluster.scheduler_address, set_as_default=False) as client:
        spy = Spy(dask_backend.Dask(client=client))
        with sweep.use_backend(spy):
            from stickslip.cli.map import partial_store  # the store the killed command used

            resumed = speed_map(motor, frequencies, voltages, store=partial_store(out),
                                progress=False)
    assert spy.cases == 40 - kept  # only the missing points ran
    keys = [record["key"] for record in _records(partial)]
    assert len(keys) == len(set(keys)) == 40
    serial = speed_map(motor, frequencies, voltages, workers=1, progress=False)
    np.testing.assert_array_equal(resumed["mean_speed"].values, serial["mean_speed"].values)


SPEC = str(resources.files("stickslip") / "data" / "specs" / "tribometer.toml")
SWEEP_COMMANDS = {  # cheap settings; the file each writes that the serial run must equal
    "map": (["map", "--preset", "SPA35XS", "--frequencies", "300Hz:600Hz:2", "--voltages",
             "100V:150V:2", "--out", "{out}.nc"], None),
    "signals optimise": (["signals", "optimise", "--budget", "4", "--population", "4",
                          "--periods", "2", "--out", "{out}"], "pareto.json"),
    "identify": (["identify", "{tmp}/targets.toml", "--method", "multistart", "--out", "{out}"],
                 "parameters.csv"),
    "design": (["design", SPEC, "--budget", "4", "--population", "4", "--out", "{out}"],
               "pareto.csv"),
}


@pytest.mark.parametrize("name", SWEEP_COMMANDS)
def test_every_sweep_command_runs_on_the_cluster_of_the_environment(cluster, tmp_path, capsys,
                                                                     monkeypatch, name):
    """$STICKSLIP_SCHEDULER (as --scheduler) sends the command's sweeps to the cluster, and the
    results are the serial run's."""
    from stickslip.cli import main

    (tmp_path / "targets.toml").write_text(
        'source = "test"\nmotor = "SPA35XS"\n[[target]]\nkind = "antiresonance"\n'
        'value = "3 kHz"\nuncertainty = "10 Hz"\nsource = "Table 3.1"\n[[free]]\n'
        'path = "actuator.capacitance"\nlower = "0.01 uF"\nupper = "3 uF"\n')
    argv, compared = SWEEP_COMMANDS[name]
    seen = []
    original = dask_backend.Dask.map

    def counting(self, function, chunks):
        seen.append(sum(len(c) for c in chunks))
        yield from original(self, function, chunks)

    monkeypatch.setattr(dask_backend.Dask, "map", counting)

    def run(out, *extra):
        words = [a.replace("{tmp}", str(tmp_path)).replace("{out}", str(tmp_path / out))
                 for a in argv]
        code = main(words + ["--quiet", *extra])
        assert code == 0, capsys.readouterr().err
        return tmp_path / out

    serial = run("serial", "--workers", "1")
    assert not seen
    monkeypatch.setenv("STICKSLIP_SCHEDULER", cluster.scheduler_address)
    spread = run("dask")
    assert sum(seen) > 0  # the sweeps ran on the cluster
    if compared is not None:
        assert (spread / compared).read_text() == (serial / compared).read_text()


# -- bad input ---------------------------------------------------------------------------------
@given(text=st.one_of(st.text(max_size=40), st.builds(
    lambda scheme, host, port: f"{scheme}{host}{port}",
    st.sampled_from(["tcp://", "tls://", "http://", "", "tcp:/", "ucx://"]),
    st.sampled_from(["localhost", "10.0.0.1", "[::1]", "", "-bad", "a b", "host_1"]),
    st.sampled_from([":8786", ":0", ":65536", "", ":x", ":99999", ":1"]))))
@settings(max_examples=300, deadline=None)
def test_any_scheduler_text_is_an_address_or_one_line(text):
    try:
        address = dask_backend.check_address(text)
    except SchedulerError as error:
        assert "\n" not in str(error) and str(error).startswith("--scheduler")
        return
    assert address == "local" or address.split("://")[0] in ("tcp", "tls", "ws", "wss", "ucx")
    port = address.rsplit(":", 1)[-1]
    assert address == "local" or not port.isdigit() or "]" in port or 1 <= int(port) <= 65535


def _free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


def test_unreachable_scheduler_is_one_line_within_the_timeout(capsys, tmp_path, monkeypatch):
    from stickslip.cli import main

    monkeypatch.setattr(dask_backend, "CONNECT_TIMEOUT", 2.0)
    began = time.perf_counter()
    code = main(["map", "--frequencies", "300Hz:600Hz:2", "--voltages", "100V:150V:2",
                 "--out", str(tmp_path / "m.nc"), "--scheduler",
                 f"tcp://127.0.0.1:{_free_port()}"])
    elapsed = time.perf_counter() - began
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and "no Dask scheduler answered within 2 s" in err
    assert elapsed < 15  # bounded: the timeout, not a hang
    assert not any(tmp_path.iterdir())  # refused before anything is written


@pytest.mark.parametrize("command", [
    ["map", "--frequencies", "300Hz:600Hz:2", "--voltages", "100V:150V:2", "--out", "{tmp}/m.nc"],
    ["signals", "optimise", "--budget", "4", "--out", "{tmp}/front.json"],
])
def test_malformed_scheduler_is_refused_before_anything_runs(capsys, tmp_path, command):
    from stickslip.cli import main

    argv = [a.replace("{tmp}", str(tmp_path)) for a in command]
    code = main(argv + ["--scheduler", "scheduler:8786"])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1
    assert "--scheduler: expected 'local' or SCHEME://HOST:PORT" in err
    assert not any(tmp_path.iterdir())


def test_without_dask_the_option_names_the_extra(capsys, tmp_path, monkeypatch):
    from stickslip.cli import main

    monkeypatch.setitem(sys.modules, "distributed", None)  # import fails as if not installed
    with pytest.raises(ConfigError, match=r"stickslip\[dask\]"):
        dask_backend.require_dask()
    code = main(["map", "--frequencies", "300Hz:600Hz:2", "--voltages", "100V:150V:2",
                 "--out", str(tmp_path / "m.nc"), "--scheduler", "tcp://127.0.0.1:8786"])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and "pip install 'stickslip[dask]'" in err


def test_a_chunk_computed_twice_is_recorded_once(tmp_path):
    store = sweep.Store(tmp_path / "s.jsonl", {"n": 2})
    cases = [{"x": 1.0}, {"x": 2.0}]
    store.append(cases, [{"y": 1.0}, {"y": 4.0}])
    store.append(cases[1:], [{"y": 4.0}])  # a retried task of a lost worker returns again
    assert len(_records(tmp_path / "s.jsonl")) == 2
    assert len(sweep.Store(tmp_path / "s.jsonl", {"n": 2}).done) == 2


def test_pool_hands_out_the_active_backend():
    marker = sweep.Serial()
    with sweep.use_backend(marker), sweep.pool(4) as backend:
        assert backend is marker  # identify and design run on --scheduler's cluster too
    with sweep.pool(1) as backend:
        assert isinstance(backend, sweep.Serial)
    assert sweep.active_backend() is None


def test_workers_that_cannot_run_stickslip_are_one_line(cluster, monkeypatch):
    from distributed import WorkerPlugin

    class Missing(WorkerPlugin):
        name = "stickslip-test-missing-package"

        def setup(self, worker):
            raise ImportError("No module named 'stickslip'")

    monkeypatch.setattr(dask_backend, "_plugin_class", lambda: Missing)
    with distributed.Client(cluster, set_as_default=False) as client:
        try:
            with pytest.raises(SchedulerError, match="install this stickslip version on every "
                                                     "worker") as error:
                dask_backend.Dask(client=client).client
            assert "\n" not in str(error.value) and "No module named" in str(error.value)
        finally:
            client.unregister_worker_plugin(Missing.name)
