"""Global sensitivity of the targets to the free parameters: Morris elementary effects (SALib).

Over the whole box of the free parameters (in the scaled coordinates u of the fit, so a log
parameter moves by decades), each target's residual — for a curve or a map the root mean square
of its residuals — gets Morris' μ* (mean |elementary effect|) and σ per parameter (Morris 1991,
Campolongo et al. 2007). The ranking orders the parameters by μ* averaged over the targets:
what the targets are most sensitive to comes first.
"""

from __future__ import annotations

import numpy as np

from .fit import Evaluator, Problem

TRAJECTORIES = 6
LEVELS = 4


def target_outputs(problem: Problem, residual: np.ndarray) -> np.ndarray:
    """One number per target: its residual, or the RMS of an array target's residuals."""
    out, position = [], 0
    for target in problem.targets:
        size = target.measured.size
        part = residual[position:position + size]
        out.append(float(part[0]) if size == 1 else float(np.sqrt(np.mean(part**2))))
        position += size
    return np.array(out)


def morris(evaluate: Evaluator, trajectories: int = TRAJECTORIES, seed: int = 0) -> dict:
    """μ*, σ per (target, parameter) and the ranking; evaluations through ``evaluate``."""
    from SALib.analyze import morris as analyze
    from SALib.sample import morris as sample

    problem = evaluate.problem
    names = [f.path for f in problem.free]
    salib = {"num_vars": len(names), "names": names, "bounds": [[0.0, 1.0]] * len(names)}
    points = sample.sample(salib, trajectories, num_levels=LEVELS, seed=seed)
    outputs = np.array([target_outputs(problem, r)
                        for r in evaluate.residuals(list(points), "sensitivity")])
    mu_star = np.zeros((len(problem.targets), len(names)))
    sigma = np.zeros_like(mu_star)
    for k in range(len(problem.targets)):
        result = analyze.analyze(salib, points, outputs[:, k], num_levels=LEVELS, seed=seed,
                                 print_to_console=False)
        mu_star[k] = result["mu_star"]
        sigma[k] = result["sigma"]
    score = mu_star.mean(axis=0)
    order = np.argsort(-score)
    return {"method": f"Morris, {trajectories} trajectories, {LEVELS} levels",
            "parameters": names, "targets": [t.label for t in problem.targets],
            "mu_star": mu_star, "sigma": sigma, "score": score,
            "ranking": [names[i] for i in order], "evaluations": int(points.shape[0])}
