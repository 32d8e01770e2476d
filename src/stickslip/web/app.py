"""The workbench's web application (FastAPI): the page, its static files and a small JSON API.

Every request that changes or computes something names its session (one per browser tab, from
``POST /api/session``); computations are jobs (:mod:`.jobs`) the page polls. The event loop
only reads requests: the motor checks, signal previews and downloads run in the framework's
thread pool, so a tab drawing a figure does not hold up another's keystrokes. A user mistake is
answered ``400 {"error": one line, "field": the form field it names or null}``, an unknown
session/job/run ``404``, a bug ``500 {"error": one line}`` with the trace on the server's
stderr only: never a trace on the page.
"""

import copy
import json
import tempfile
import tomllib
import traceback
from importlib import resources
from pathlib import Path

from ..errors import ConfigError, FileFormatError, ResourceLimitError, StickslipError
from ..outputs import to_jsonable
from . import compute, forms
from .jobs import Run, UnknownItemError, Workbench

MAX_UPLOAD_BYTES = 256_000  # a motor file is a few kB; the presets are under 5 kB
MAX_BODY_BYTES = 1_000_000  # a JSON request: the fields of one motor file
STATIC = resources.files(__package__) / "static"
STATIC_FILES = {"app.js": "text/javascript", "style.css": "text/css"}


def plotly_js() -> bytes:
    """plotly.js as the ``plotly`` package ships it (no CDN: the page works offline)."""
    try:
        return (resources.files("plotly") / "package_data" / "plotly.min.js").read_bytes()
    except (ModuleNotFoundError, FileNotFoundError):
        raise FileFormatError("plotly.min.js not found: install the web extra "
                              "(pip install 'stickslip[web]')") from None


def preset_data(name: str) -> dict:
    """The parsed motor file of preset ``name`` (what a session edits)."""
    from ..config import preset_text

    return tomllib.loads(preset_text(name))


def create_app(data: dict | None = None, workers: int = 2):
    """The ASGI application; new sessions start from the parsed motor file ``data`` (default
    preset SPA35XS), ``workers`` threads compute."""
    from fastapi import FastAPI, Request
    from fastapi.concurrency import run_in_threadpool
    from fastapi.exceptions import RequestValidationError
    from fastapi.responses import HTMLResponse, JSONResponse, Response

    from ..cli.options import DEFAULT_PRESET

    data = preset_data(DEFAULT_PRESET) if data is None else data
    forms.motor_of(data)  # a bad starting motor is refused before the server starts
    bench = Workbench(data, workers)

    from contextlib import asynccontextmanager

    @asynccontextmanager
    async def lifespan(_app):
        yield
        bench.close()

    app = FastAPI(title="stickslip workbench", docs_url=None, redoc_url=None,
                  openapi_url=None, lifespan=lifespan)
    app.state.bench = bench

    def reply(payload, status: int = 200):
        return JSONResponse(to_jsonable(payload), status_code=status)

    @app.exception_handler(StickslipError)
    async def user_mistake(_request, error: StickslipError):
        status = 404 if isinstance(error, UnknownItemError) else 400
        return reply({"error": str(error), "field": getattr(error, "field", None)}, status)

    @app.exception_handler(RequestValidationError)
    async def bad_request(_request, error: RequestValidationError):
        first = (error.errors() or [{}])[0]
        where = ".".join(str(part) for part in first.get("loc", ()))
        return reply({"error": f"request: {where}: {first.get('msg', 'invalid')}",
                      "field": None}, 400)

    @app.exception_handler(Exception)
    async def bug(_request, error: Exception):
        traceback.print_exception(error)
        return reply({"error": f"internal error ({type(error).__name__}); the server goes on"},
                     500)

    async def body_of(request: Request, limit: int = MAX_BODY_BYTES) -> bytes:
        declared = request.headers.get("content-length")
        if declared is not None and declared.isdigit() and int(declared) > limit:
            raise ResourceLimitError(f"request of {int(declared)} bytes, over the limit of "
                                     f"{limit} bytes")
        chunks, size = [], 0
        async for chunk in request.stream():
            size += len(chunk)
            if size > limit:
                raise ResourceLimitError(f"request over the limit of {limit} bytes")
            chunks.append(chunk)
        return b"".join(chunks)

    async def json_of(request: Request) -> dict:
        try:
            content = json.loads(await body_of(request))
        except (json.JSONDecodeError, UnicodeDecodeError):
            raise ConfigError("request: not JSON") from None
        except RecursionError:
            raise ConfigError("request: nested too deeply") from None
        if not isinstance(content, dict):
            raise ConfigError("request: expected a JSON object")
        return content

    def motor_request(content: dict):
        """(session, data, motor) of a request carrying the form: ``fields`` and ``drive``;
        a bad value raises its error with the field it names."""
        session = bench.session(content.get("session"))
        drive = content.get("drive")
        paths = [f["path"] for f in forms.fields_of(session.data)] + (
            [f"drive.{key}" for key in drive] if isinstance(drive, dict) else [])
        try:
            edited = forms.apply_fields(session.data, content.get("fields") or {})
            if drive is not None:
                edited = forms.with_drive(edited, drive)
        except StickslipError as error:  # a value that is not even text, or empty
            raise _field_error({"message": str(error),
                                "field": forms.field_of(str(error), paths)}) from None
        motor, error = forms.checked(edited, paths)
        if error is not None:
            raise _field_error(error)
        return session, edited, motor

    def form_of(data: dict, error=None) -> dict:
        fields = forms.fields_of(data)
        return {"fields": [f for f in fields if f["section"] != "drive"],
                "drive": {f["key"]: f["value"] for f in fields if f["section"] == "drive"},
                "error": error}

    # -- the page ------------------------------------------------------------------------------
    @app.get("/", response_class=HTMLResponse)
    async def page():
        return HTMLResponse((STATIC / "index.html").read_text(encoding="utf-8"))

    @app.get("/static/{name}")
    async def static(name: str):
        if name == "plotly.min.js":
            return Response(plotly_js(), media_type="text/javascript",
                            headers={"Cache-Control": "max-age=86400"})
        if name not in STATIC_FILES:
            raise UnknownItemError(f"{name}: no such file")
        return Response((STATIC / name).read_bytes(), media_type=STATIC_FILES[name])

    # -- sessions and motors --------------------------------------------------------------------
    @app.post("/api/session")
    async def new_session():
        from ..config import preset_names

        session = bench.new_session()
        return reply({"session": session.id, "presets": preset_names(),
                      "signals": forms.signal_parameters(),
                      "limits": {"periods": compute.MAX_PERIODS,
                                 "map_points": compute.MAX_MAP_POINTS,
                                 "upload_bytes": MAX_UPLOAD_BYTES},
                      **form_of(session.data)})

    @app.post("/api/preset")
    async def choose_preset(request: Request):
        content = await json_of(request)
        session = bench.session(content.get("session"))
        session.data = preset_data(str(content.get("preset", "")))
        return reply(form_of(session.data))

    @app.post("/api/upload")
    async def upload(request: Request, session: str = "", name: str = "motor.toml"):
        from ..config import read_toml

        target = bench.session(session)
        content = await body_of(request, MAX_UPLOAD_BYTES)
        shown = Path(name).name or "motor.toml"
        with tempfile.TemporaryDirectory(prefix="stickslip-web-") as folder:
            path = Path(folder) / "upload.toml"
            path.write_bytes(content)
            try:
                data = read_toml(path)  # the project's checks: UTF-8, no NUL, valid TOML
            except FileFormatError as error:
                raise FileFormatError(str(error).replace(str(path), shown)) from None
        motor, error = forms.checked(data)
        if motor is None and error["field"] is None:  # not a motor file at all
            raise ConfigError(f"{shown}: {error['message']}")
        target.data = data
        return reply(form_of(data, error))

    @app.post("/api/check")
    async def check(request: Request):
        _, data, motor = await run_in_threadpool(motor_request, await json_of(request))
        return reply({"ok": True, "signal": await run_in_threadpool(forms.signal_preview,
                                                                    motor.drive)})

    @app.post("/api/signal")
    async def signal(request: Request):
        from ..config import drive_from_dict

        content = await json_of(request)
        bench.session(content.get("session"))
        edited = forms.with_drive({}, content.get("drive") or {})
        try:
            drive = drive_from_dict(edited["drive"])
        except StickslipError as error:
            raise _field_error({"message": str(error), "field": forms.field_of(
                str(error), [f"drive.{key}" for key in edited["drive"]] + ["drive.signal"])})
        return reply(await run_in_threadpool(forms.signal_preview, drive))

    # -- jobs -----------------------------------------------------------------------------------
    @app.post("/api/run")
    async def run(request: Request):
        content = await json_of(request)
        session, data, motor = await run_in_threadpool(motor_request, content)
        periods = compute.checked_periods(content.get("periods", compute.DEFAULT_PERIODS))
        label = str(content.get("label") or motor.name)[:80]

        def work(job):
            result = compute.simulate_motor(motor, periods, job.report)
            summary = compute.run_summary(motor, result, periods)
            session.add_run(Run(job.id, label, copy.deepcopy(data), result, summary))
            return {"run": job.id, "label": label, **summary}

        return reply(bench.submit(session, "run", work).to_dict())

    EXPERIMENTS = {"loadcurve": compute.load_curve_summary, "frf": compute.frf_summary,
                   "noise": compute.noise_summary}

    @app.post("/api/experiment")
    async def experiment(request: Request):
        content = await json_of(request)
        kind = content.get("kind")
        if kind not in EXPERIMENTS:
            raise ConfigError(f"experiment {kind!r:.40}: known: {', '.join(EXPERIMENTS)}")
        session, _, motor = await run_in_threadpool(motor_request, content)
        return reply(bench.submit(session, kind, lambda job: EXPERIMENTS[kind](motor)).to_dict())

    @app.post("/api/map")
    async def speed_map(request: Request):
        content = await json_of(request)
        session, _, motor = await run_in_threadpool(motor_request, content)
        frequencies, voltages = compute.map_grids(content.get("frequencies"),
                                                  content.get("voltages"))
        return reply(bench.submit(session, "map", lambda job: compute.speed_map_summary(
            motor, frequencies, voltages, job)).to_dict())

    @app.get("/api/job")
    async def job(session: str = "", job: str = ""):
        return reply(bench.job(bench.session(session), job).to_dict())

    # -- downloads ------------------------------------------------------------------------------
    @app.get("/api/download/{what}")
    def download(what: str, session: str = "", run: str = ""):
        from ..identify.report import dump_motor_file

        kept = bench.session(session).run(run)
        stem = "".join(c if c.isalnum() or c in "-_" else "-" for c in kept.result.motor.name)
        if what == "motor.toml":
            body, media = dump_motor_file(kept.data).encode("utf-8"), "application/toml"
        elif what == "result.nc":
            body, media = compute.netcdf_bytes(kept), "application/x-netcdf"
        elif what == "displacements.png":
            body, media = compute.figure_bytes(kept), "image/png"
        else:
            raise UnknownItemError(f"download {what!r:.40}: known: motor.toml, result.nc, "
                                   "displacements.png")
        filename = f"{stem}-{run[:6]}-{what}"
        return Response(body, media_type=media,
                        headers={"Content-Disposition": f'attachment; filename="{filename}"'})

    return app


def _field_error(error: dict) -> ConfigError:
    exception = ConfigError(error["message"])
    exception.field = error["field"]
    return exception
