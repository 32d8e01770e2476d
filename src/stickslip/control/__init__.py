"""Closed loops on top of the simulator: a controller chooses each next drive from measured
outputs (`loop`), positioning by stepping then scanning (`positioning`)."""

from .loop import LoopResult, Plant, Reading, Scanning, Sensor, Stepping, Wait, run_loop
from .positioning import PositioningController, position

__all__ = ["LoopResult", "Plant", "PositioningController", "Reading", "Scanning", "Sensor",
           "Stepping", "Wait", "position", "run_loop"]
