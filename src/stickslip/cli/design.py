"""``stickslip design``: candidate motors from a specification (§7.2, Fig.7.1)."""

from __future__ import annotations

from pathlib import Path

from ..errors import ConfigError, SpecificationError
from .common import print_json
from .options import (add_output_options, add_progress_option, add_workers_option,
                      report_written, show_progress, workers)

STORE = "search.jsonl"


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "design", help="design a motor from its specification (milestones, search, report)",
        description="Check a specification (TOML, see docs/design.md) against the sizing "
                    "milestones of the thesis (§7.2) for every catalogue actuator, refuse it "
                    "naming the limiting milestone when none can meet it, otherwise search "
                    "(NSGA-II over actuator, masses, preload, signal, frequency, dead time; "
                    "each candidate simulated both ways, its blocked force by load curves "
                    "once it meets the speed) and write to DIR: pareto.csv, "
                    "pareto.json, design-01.toml (the best by the spec's priority), "
                    "design-02.toml, ... (motor files for --config) and an HTML report per "
                    f"design. Resumable: evaluated candidates are kept in DIR/{STORE}.")
    parser.add_argument("spec", metavar="SPEC.toml", help="the specification file")
    parser.add_argument("--explain", action="store_true",
                        help="print every milestone of every catalogue actuator")
    parser.add_argument("--check", action="store_true",
                        help="only the consistency check (no simulation)")
    parser.add_argument("--catalogue", metavar="FILE",
                        help="actuator catalogue (TOML; default the built-in one)")
    parser.add_argument("--budget", type=int, default=96, help="evaluations (default 96)")
    parser.add_argument("--population", type=int, help="per generation (default min(16, budget))")
    parser.add_argument("--seed", type=int, default=1, help="random seed (default 1)")
    parser.add_argument("--designs", type=int, default=3,
                        help="best designs written (default 3)")
    parser.add_argument("--no-load-curves", action="store_true",
                        help="skip the load curves of the best designs")
    parser.add_argument("--modes", metavar="MODES.json",
                        help="check the best designs on the hybrid model of this modes file")
    parser.add_argument("--datasheet", action="store_true",
                        help="a full datasheet folder per design (slow)")
    add_output_options(parser, out="DIR", plot=None,
                       out_help="folder of the front, the design-NN.toml motor files and the "
                                "reports (required unless --check)")
    add_workers_option(parser, default=1, why=": a candidate costs tens of ms, less than "
                                              "starting a process; more pay off on long searches")
    add_progress_option(parser)
    parser.set_defaults(handler=run)


def run(args) -> int:
    from ..design import catalogue as cat
    from ..design.milestones import consistency, refusal
    from ..design.spec import load_spec

    spec = load_spec(args.spec)
    if args.out is None and not args.check:
        raise ConfigError("--out DIR is required (or --check for the consistency check only)")
    for name in ("budget", "designs"):
        if getattr(args, name) < 1:
            raise ConfigError(f"--{name} must be >= 1, got {getattr(args, name)}")
    source = args.catalogue or spec.catalogue
    actuators = cat.select(cat.load_catalogue(source), spec.actuators, spec.ceramic)
    diagnosis = consistency(spec.at_contact(), actuators)  # milestones: at the contact
    if args.explain:
        print(diagnosis.explain())
    if not diagnosis.consistent:
        raise refusal(diagnosis)
    if args.check:
        if args.json:
            print_json({"specification": spec.name, "consistent": True,
                        "viable": diagnosis.viable,
                        "milestones": {n: [m.to_dict() for m in rows]
                                       for n, rows in diagnosis.table.items()}})
        elif not args.explain:
            print(f"{spec.name}: consistent; viable actuators {', '.join(diagnosis.viable)}")
        return 0
    return _search(args, spec, {n: actuators[n] for n in diagnosis.viable})


def _search(args, spec, actuators) -> int:
    from ..design.report import write_outputs
    from ..design.search import search

    folder = Path(args.out)
    if folder.exists() and not folder.is_dir():
        raise ConfigError(f"--out {folder}: exists and is not a folder")
    folder.mkdir(parents=True, exist_ok=True)
    housing = None
    if spec.housing is not None:
        from ..noise import load_housing

        housing = load_housing(spec.housing)
    store = folder / STORE
    result = search(spec, actuators, budget=args.budget, population=args.population,
                    seed=args.seed, store=store, workers=workers(args),
                    progress=show_progress(args), housing=housing,
                    restart_other=args.overwrite)
    if not result.front:
        raise SpecificationError(f"specification {spec.name}: no feasible design among the "
                                 f"{len(result.candidates)} evaluated: "
                                 f"{result.infeasibility()}; raise --budget or widen the "
                                 f"[search] ranges")
    written = write_outputs(result, folder, count=args.designs, overwrite=args.overwrite,
                            load_curves=not args.no_load_curves, datasheets=args.datasheet,
                            modes=args.modes)
    best = result.best(args.designs)
    if args.json:
        from ..design.report import _row

        print_json({"specification": spec.name, "evaluated": len(result.candidates),
                    "designs": [_row(result, i, c) for i, c in enumerate(best, start=1)],
                    "written": [str(p) for p in written]})
        report_written(args, *written)
        return 0
    print(f"{spec.name}: {len(result.candidates)} candidates evaluated, front of "
          f"{len(result.front)}")
    for index, candidate in enumerate(best, start=1):
        case, r = candidate.case, candidate.result
        c = spec.coordinate(case.get("gear_ratio"))  # the mechanism's (mm/s without one)
        driven = (f"MM {case['moving_mass'] * 1e3:.3g} g" if spec.mechanism is None else
                  f"gear ratio {case['gear_ratio']:.4g}" if "gear_ratio" in case else
                  f"{spec.mechanism.get('kind', 'slider')} mechanism")
        print(f"  design-{index:02d}: {case['actuator']}, OM {case['oscillating_mass'] * 1e3:.3g} g"
              f", {driven}, F_N {case['normal_force']:.3g} N, "
              f"{case['signal']} {case['frequency']:.4g} Hz; "
              f"{c.speed_label().rsplit(' [', 1)[0]} {r['forward_speed'] * c.speed_factor:+.3g}/"
              f"{r['backward_speed'] * c.speed_factor:+.3g} {c.speed_unit}")
    report_written(args, *written)
    return 0
