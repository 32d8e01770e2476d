"""The ultrasonic SPA of §6.2.4: Table 6.3, Fig.6.18 and Fig.6.21 as far as their numbers go.

1. Table 6.3: the first two actuation modes of the us-spa shell (embedded FEM, default mesh),
   against 21.9 and 42.2 kHz, and the ratio error against the ideal 2·f1 (thesis: 3.7 %).
2. Eq.6.11 tuning: C = 1, D = 0.34 from the single tones 2.78/2.76 µm, as the thesis did by hand,
   then C, D, Φ computed from the model at 22.0 and 44.0 kHz (automatic, with the phases).
3. Fig.6.18: the tuned drive's displacements (shaft and moving mass), the start-up until the QST
   pattern settles, and the no-load speed (thesis: ≈ 25 mm/s).
4. Fig.6.21: the thesis' C = 1, D = 0.34 drive, both ways (measured 30/10 mm/s), with the
   preset's thrust-axis offset and without it (the mirror-image co-located model).

    python examples/ultrasonic_spa.py
"""

import math

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import stickslip  # noqa: E402
from stickslip import ultrasonic as us  # noqa: E402
from stickslip.fem.geometries import load_geometry  # noqa: E402
from stickslip.fem.sizing import actuation_frequencies, ratio_error  # noqa: E402

f1, f2 = actuation_frequencies(load_geometry("us-spa"))
print(f"Table 6.3: f1 {f1 / 1e3:.2f} kHz (21.9), f2 {f2 / 1e3:.2f} kHz (42.2), "
      f"below 2·f1 by {ratio_error(f1, f2):.1%} (3.7 %)")

by_hand = us.tune_qst(us.ToneResponse(22.0e3, 2.78e-6), us.ToneResponse(45.1e3, 2.76e-6))
print(f"Eq.6.11 from 2.78/2.76 µm: C = {by_hand.first_mode_weight:g}, "
      f"D = {by_hand.second_mode_weight:.3f} (0.34); literal 'D × 1/3' reading: "
      f"D = {by_hand.literal_second_weight:.3f}")

preset = stickslip.load_preset("US-SPA")
motor = us.co_located(preset)  # the thesis' hybrid model: no thrust-axis offset
tuning = us.tune_from_model(motor)
print(f"automatic tuning at 22.0/44.0 kHz: C = {tuning.first_mode_weight:.3f}, "
      f"D = {tuning.second_mode_weight:.3f}, Φ = {math.degrees(tuning.harmonic_phase):.1f}°")
tuned = stickslip.simulate(us.tuned_motor(motor, tuning), periods=300)
summary = us.summary(tuned)
print(f"Fig.6.18: {summary['mean_speed'] * 1e3:.1f} mm/s (≈ 25), {summary['regime']}, "
      f"harmonic ratio {summary['ratio']:.3f}, QST pattern settled after "
      f"{summary['pattern_settled_cycle']} cycles "
      f"({summary['pattern_settled_time'] * 1e3:.2f} ms)")

thesis = us.directions(preset, "harmonic")  # C = 1, D = 0.34, Φ = π and Φ + π
mirror = us.directions(motor, "harmonic")
print(f"Fig.6.21 (C = 1, D = 0.34): {thesis['forward_speed'] * 1e3:+.1f} / "
      f"{thesis['backward_speed'] * 1e3:+.1f} mm/s, asymmetry {thesis['asymmetry']:+.2f} "
      f"(measured +30 / -10 mm/s, +1.0) with the friction line "
      f"{abs(preset.contact.thrust_offset.offset) * 1e3:.2f} mm off the thrust axis; "
      f"co-located {mirror['forward_speed'] * 1e3:+.1f} / {mirror['backward_speed'] * 1e3:+.1f}")

data = tuned.dataset
figure, axes = plt.subplots(2, 1, figsize=(7, 6))
time_ms = data["time"].values * 1e3
axes[0].plot(time_ms, data["oscillating_displacement"].values * 1e6, label="shaft (contact)")
axes[0].plot(time_ms, data["moving_displacement"].values * 1e6, label="moving mass")
axes[0].set_ylabel("displacement [µm]")
axes[0].set_title("US-SPA start-up, tuned Eq.6.11 drive (Fig.6.18)")
axes[0].legend()
last = time_ms >= time_ms[-1] - 5 / 22.0
axes[1].plot(time_ms[last], data["oscillating_displacement"].values[last] * 1e6)
axes[1].set_xlabel("time [ms]")
axes[1].set_ylabel("shaft [µm]")
axes[1].set_title("steady QST displacement, five cycles")
figure.tight_layout()
figure.savefig("us_spa_fig_6_18.png")
print("wrote us_spa_fig_6_18.png")
