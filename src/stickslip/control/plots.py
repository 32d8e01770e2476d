"""Figures of the closed loops: a positioning run and the tribotronic strategies."""

from __future__ import annotations

import numpy as np

from ..plotting import _pyplot, finish


def plot_positioning(result, path=None):
    """Moving-mass position and applied voltage of a positioning run (recorded series), the
    target and the sensor readings after each action."""
    plt = _pyplot()
    series, history, summary = result.series, result.history, result.summary
    figure, (top, bottom) = plt.subplots(2, 1, figsize=(8, 6), sharex=True,
                                         gridspec_kw={"height_ratios": [3, 1]})
    if series is not None:
        time = series["time"].values * 1e3
        top.plot(time, series["moving_displacement"].values * 1e6, color="tab:red",
                 label="moving mass")
        bottom.plot(time, series["voltage"].values, color="0.3")
    top.plot(history["time"].values * 1e3, history["measured_position"].values * 1e6, "o",
             color="tab:blue", markersize=3, label="sensor readings")
    top.axhline(summary["target"] * 1e6, color="k", linestyle="--", linewidth=0.8,
                label="target")
    top.set_ylabel("position [µm]")
    top.legend(loc="best")
    top.grid(alpha=0.3)
    state = "settled" if summary["converged"] else "not settled"
    top.set_title(f"{history.attrs['motor']}: target {summary['target'] * 1e6:.6g} µm, {state}, "
                  f"error {summary['final_error'] * 1e9:.3g} nm")
    bottom.set_ylabel("voltage [V]")
    bottom.set_xlabel("time [ms]")
    bottom.grid(alpha=0.3)
    return finish(figure, path)


def plot_tribotronic(studies, path=None):
    """Speed, layer coverage and cumulative wear over the cycles of each strategy."""
    plt = _pyplot()
    figure, axes = plt.subplots(3, 1, figsize=(8, 8), sharex=True)
    for study in studies:
        axes[0].plot(study.cycles, study.speed * 1e3, label=study.strategy, linewidth=1)
        axes[1].plot(study.cycles, study.coverage, linewidth=1)
        axes[2].plot(study.cycles, np.asarray(study.wear_volume) * 1e9, linewidth=1)
    budget = studies[0].summary["material_budget"] * 1e9
    axes[2].axhline(budget, color="k", linestyle="--", linewidth=0.8, label="coating on the track")
    axes[0].set_ylabel("mean speed [mm/s]")
    axes[0].legend(loc="best")
    axes[1].set_ylabel("3rd-body coverage")
    axes[2].set_ylabel("wear volume [mm³]")
    axes[2].legend(loc="best")
    axes[2].set_xlabel("operating cycles")
    for axis in axes:
        axis.grid(alpha=0.3)
    axes[0].set_title("tribotronic loop vs open-loop signals (3rd-body layer surrogate)")
    return finish(figure, path)


def plot_tracking(study, path=None):
    """Speed per block of the undrifted, fixed and tracked drives, and the drift."""
    plt = _pyplot()
    figure, (top, bottom) = plt.subplots(2, 1, figsize=(8, 6), sharex=True,
                                         gridspec_kw={"height_ratios": [3, 1]})
    block = study["block"].values
    for name in ("undrifted", "fixed", "tracked"):
        top.plot(block, study[f"speed_{name}"].values * 1e3, marker="o", label=name)
    top.set_ylabel("mean speed [mm/s]")
    top.legend(loc="best")
    top.grid(alpha=0.3)
    top.set_title(f"{study.attrs['motor']}: resonance tracking under a "
                  f"{study.attrs['drift'] * 100:.3g} % drift")
    bottom.plot(block, study["drift"].values * 100, color="0.3")
    bottom.set_ylabel("drift [%]")
    bottom.set_xlabel(f"block of {study.attrs['cycles_per_block']} cycles")
    bottom.grid(alpha=0.3)
    return finish(figure, path)
