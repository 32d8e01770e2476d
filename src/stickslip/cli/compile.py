"""``stickslip compile``: compile the numba kernels once and keep them in numba's on-disk cache."""

from __future__ import annotations

import sys

from .common import print_json
from .options import add_output_options, add_progress_option, show_progress


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "compile", help="compile the simulation kernels once, into numba's on-disk cache",
        description="Compile every kernel signature the simulations use (or load it from the "
                    "cache where it is there already) and report where numba keeps the cache. "
                    "Run it once after installing or upgrading stickslip: later commands, and "
                    "the workers of a sweep, load the kernels instead of compiling them "
                    "(the first run otherwise waits for the compiler). --json prints one object "
                    "with seconds, cache_paths and kernels (name, signatures, loaded, "
                    "compiled, cache_path).")
    add_output_options(parser, plot=None)
    add_progress_option(parser)
    parser.set_defaults(handler=run)


def run(args) -> int:
    from ..kernel.cache import warm_up

    def report(label: str) -> None:
        if show_progress(args):
            print(f"compiling: {label}", file=sys.stderr)

    kernels, seconds = warm_up(report)
    paths = sorted({kernel.cache_path for kernel in kernels})
    compiled = sum(kernel.compiled for kernel in kernels)
    loaded = sum(kernel.loaded for kernel in kernels)
    if args.json:
        print_json({"seconds": seconds, "cache_paths": paths,
                    "kernels": [kernel.to_dict() for kernel in kernels]})
        return 0
    print(f"{len(kernels)} kernels: {compiled} signatures compiled, {loaded} loaded from the "
          f"cache, in {seconds:.1f} s")
    for path in paths:
        print(f"  cache: {path}")
    return 0
