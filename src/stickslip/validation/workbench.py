"""Checks of the browser workbench: what the page shows is the model's number.

The workbench holds no physics; what can go wrong is the way a motor travels through it (every
field of the motor file as text and back, the drive panel, the run's summary). The check runs
SPA35XS that way and compares the page's speed with the thesis' number.
"""

from __future__ import annotations

import tomllib

from ..config import preset_text
from . import check


def page_run(name: str, edits: dict | None = None, periods: int = 20) -> dict:
    """The summary the workbench shows for preset ``name`` after a run, every field of the
    motor file sent back as its text (``edits``: path -> text replacing some of them)."""
    from ..web import compute, forms

    data = tomllib.loads(preset_text(name))
    fields = forms.fields_of(data)
    values = {f["path"]: f["value"] for f in fields if f["section"] != "drive"}
    drive = {f["key"]: f["value"] for f in fields if f["section"] == "drive"}
    for path, text in (edits or {}).items():
        if path.startswith("drive."):
            drive[path[len("drive."):]] = text
        else:
            values[path] = text
    # every value through its text, as the page sends it (apply_fields skips unchanged ones)
    edited = forms.apply_fields(data, {path: f" {text} " for path, text in values.items()})
    motor = forms.motor_of(forms.with_drive(edited, drive))
    return compute.run_summary(motor, compute.simulate_motor(motor, periods), periods)


@check("workbench-fig5.6-spa35xs-speed", quantity="SPA35XS speed as the workbench shows it",
       source="thesis Fig.5.6 (§5.1.1)", reference=1.4e-3, unit="mm/s", rel_tol=0.10)
def _():
    return page_run("SPA35XS")["metrics"]["mean_speed"]
