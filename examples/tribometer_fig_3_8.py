"""Fig.3.8: the tribometer's expected performance from the lumped model.

APA60S, oscillating mass 12 g (20.3 g with the preload spring and the APA's output end that ride on
it, fitted with the stroke to Table 3.1), moving mass 36 g, 5 N preload, an x² pattern of 1.25 ms followed by
3.75 ms of dead time (Table 3.2). The thesis' lumped model predicted 20 mm/s; the tribometer
measured 18-21 mm/s. This script prints the step, the speed and the stuck modes, and writes the
displacement curves, then turns on contact separation (Fig.4.5: impacts after each stick-to-slip
transition).

    python examples/tribometer_fig_3_8.py
"""

import stickslip
from stickslip.experiments.impact import with_separation

motor = stickslip.load_preset("SPA-tribometer")
result = stickslip.simulate(motor, periods=12)
metrics = result.metrics()
print(f"step {metrics['step_size'] * 1e6:.1f} µm, mean speed {metrics['mean_speed'] * 1e3:.1f} mm/s"
      f" (thesis: 20 mm/s predicted, 18-21 mm/s measured)")
result.plot("tribometer.png", periods=3)

impacts = stickslip.simulate(with_separation(motor, True), periods=12).metrics()
print(f"with contact separation: {impacts['separations_per_period']:.1f} separation per period, "
      f"{impacts['delay_after_slip'] * 1e6:.0f} µs after the stick-to-slip transition")
