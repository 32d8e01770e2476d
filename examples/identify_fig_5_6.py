"""Fig.5.6-5.7: fit the SPA35XS preset's assumed values to what the thesis measured.

The preset's free stroke (40 µm) and ground stiffness (7.4e5 N/m) are assumptions (the thesis
gives neither); its x² + dead time drive at 2 kHz gives about 10 mm/s where Fig.5.6 reports
1.4 mm/s, and its stuck modes sit at 2300 and 6237 Hz against Fig.5.6's 2400 Hz free oscillation
and Fig.5.7's 5742 Hz second resonance. This script fits the two assumed values to those three
numbers, prints the fit with its standard errors and identifiability warnings, writes the
report folder (fitted motor file, tables, plots) and the fitted motor's displacement curves.

It is a diagnosis, not a preset: with the preset's masses and actuator stiffness one ground
stiffness cannot place both modes (2226 and 6072 Hz at best), and 1.4 mm/s asks for a free
stroke near 12 µm, a third of the catalogue order of magnitude the preset assumes — the dead
time, the contact and the amplifier, also assumptions, are the other candidates.

    python examples/identify_fig_5_6.py
"""

import stickslip
from stickslip.identify import FreeParameter, Target

motor = stickslip.load_preset("SPA35XS")
targets = [
    Target("speed", 1.4e-3, uncertainty=0.3e-3, source="Fig.5.6", label="speed (Fig.5.6)"),
    Target("free_oscillation", 2400.0, uncertainty=50.0, source="Fig.5.6",
           label="free oscillation (Fig.5.6)"),
    Target("resonance", 5742.0, uncertainty=100.0, mode=2, source="Fig.5.7",
           label="2nd resonance (Fig.5.7)"),
]
free = [FreeParameter("actuator.free_stroke", 5e-6, 100e-6),
        FreeParameter("structure.ground_stiffness", 1e5, 1e7)]
fit = stickslip.identify(motor, targets, free, method="multistart", starts=1,
                         sensitivity=False)
for target, model in zip(targets, fit.model_values):
    scale = 1e3 if target.kind == "speed" else 1.0
    unit = "mm/s" if target.kind == "speed" else "Hz"
    print(f"{target.label:<28} thesis {target.value * scale:8.4g} {unit:<5} "
          f"model {model[0] * scale:8.4g} {unit}")
for parameter in free:
    print(f"{parameter.path:<28} {fit.start_values[parameter.path]:.4g} -> "
          f"{fit.values[parameter.path]:.4g} ± {fit.standard_errors[parameter.path]:.2g}")
for warning in fit.warnings:
    print(f"warning: {warning}")
fit.write("identify-fig5_6", overwrite=True, motor_file="SPA35XS")
stickslip.simulate(fit.motor, periods=12).plot("identify_fig5_6.png", periods=3)
print("wrote identify-fig5_6/ (motor.toml, report.md, targets.png, ...) and identify_fig5_6.png")
