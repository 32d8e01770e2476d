"""``stickslip serve``: the browser workbench (docs/workbench.md) on this machine."""

from __future__ import annotations

import socket
import sys

from ..errors import ConfigError
from .common import print_warning
from .options import add_motor_options, add_workers_option, workers

LOCAL_HOST = "127.0.0.1"
DEFAULT_PORT = 8765
DEFAULT_WORKERS = 2  # threads computing runs (the numba stepper runs them in parallel)


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "serve", help="the browser workbench: edit a motor, run it, watch the curves",
        description="Serve the workbench page on http://127.0.0.1:PORT/ (this machine only): "
                    "pick a preset or upload a motor file, edit its values with units, choose "
                    "the drive signal and see its spectrum, run and watch the displacement "
                    "curves of both masses; load curve, FRF, noise and a small speed map on "
                    "demand; compare runs; download the motor file, the netCDF result and the "
                    "figures. Ctrl-C stops it.")
    add_motor_options(parser)
    parser.add_argument("--port", type=int, default=DEFAULT_PORT,
                        help=f"TCP port (default {DEFAULT_PORT}; 0: any free port)")
    parser.add_argument("--host", default=LOCAL_HOST,
                        help=f"address to listen on (default {LOCAL_HOST}; another one needs "
                             "--allow-remote)")
    parser.add_argument("--allow-remote", action="store_true",
                        help="listen on --host although other machines can then reach the "
                             "workbench (no authentication: trusted networks only)")
    add_workers_option(parser, DEFAULT_WORKERS, " threads")
    parser.set_defaults(handler=run)


def listening_socket(host: str, port: int) -> socket.socket:
    """A bound, listening socket on ``host:port``; a one-line ConfigError when it cannot be."""
    if not 0 <= port <= 65535:
        raise ConfigError(f"--port must be within 0..65535, got {port}")
    try:
        family = socket.getaddrinfo(host, port, type=socket.SOCK_STREAM)[0][0]
    except socket.gaierror as error:
        raise ConfigError(f"--host {host!r}: unknown address ({error.strerror})") from None
    server = socket.socket(family, socket.SOCK_STREAM)
    server.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    try:
        server.bind((host, port))
    except OSError as error:
        server.close()
        raise ConfigError(f"--port {port}: cannot listen on {host} ({error.strerror})") from None
    server.listen(128)
    return server


def url_of(server: socket.socket) -> str:
    host, port = server.getsockname()[:2]
    shown = f"[{host}]" if ":" in host else host
    return f"http://{shown}:{port}/"


def run(args) -> int:
    try:
        import uvicorn

        from ..web import create_app
    except ModuleNotFoundError as error:
        raise ConfigError(f"stickslip serve needs {error.name}: install the web extra "
                          "(pip install 'stickslip[web]')") from None
    from ..config import read_toml
    from .options import DEFAULT_PRESET

    if args.host not in (LOCAL_HOST, "localhost", "::1") and not args.allow_remote:
        raise ConfigError(f"--host {args.host}: the workbench has no authentication; give "
                          "--allow-remote to let other machines reach it")
    if args.config is not None:
        data = read_toml(args.config)
    else:
        from ..web.app import preset_data

        data = preset_data(args.preset or DEFAULT_PRESET)
    app = create_app(data, workers(args))
    server = listening_socket(args.host, args.port)
    if args.allow_remote and args.host not in (LOCAL_HOST, "localhost", "::1"):
        print_warning(f"listening on {args.host}: anyone who can reach this address can run "
                      "simulations on this machine (no authentication)")
    print(f"stickslip workbench at {url_of(server)} (Ctrl-C stops it)", flush=True)
    config = uvicorn.Config(app, log_level="warning", lifespan="on")
    try:
        uvicorn.Server(config).run(sockets=[server])
    finally:
        server.close()
    sys.stdout.flush()
    return 0
