"""
5. One Kutta release
====================

A camber change of the foil of tutorial 4 drives a flow around its sharp trailing edge, where
potential flow has an infinite velocity. A real fluid sheds vorticity there instead. The model
releases a point vortex next to the trailing point at each shedding instant, with the strength
that makes the flow at the edge finite (the **Kutta condition**), and with the jump of the body
velocity that keeps the total impulse of body, fluid and vortices unchanged; the two conditions
are linear in the strength and are solved together (:doc:`/foil`, "Shedding"). Circulation is
positive counter-clockwise; each vortex has its image inside the body, so the **bound
circulation** is minus the sum of the vortices' and the total stays zero (Kelvin).

Releases come at every multiple of ``Shedding.interval`` (T), starting at ``t = 0``. Below, the
paper's Fig. 2 law from rest with an interval as long as the run, 0.5 T: a single release, at
``t = 0``, against the same run without shedding.
"""

# %%
import matplotlib.pyplot as plt
import numpy as np

import headway
from headway.plotting.foil import plot_snapshot

foil = headway.FoilParameters()
law = headway.Proportional(kp=12.0, heading=0.3)
numerics = headway.FoilNumerics(t_final=0.5, dt=0.01, output_dt=0.01)
one = headway.simulate_foil(foil, headway.FoilInitial(), law, headway.Shedding(interval=0.5), numerics)
none = headway.simulate_foil(foil, headway.FoilInitial(), law, headway.Shedding(enabled=False), numerics)
print(one)

# %%
# The release log (``shed_*``) and what the flow holds after it. The samples of a run are taken
# just before any release at their time, so the first sample after the release is at
# ``t = 0.01``:

gamma = one["shed_gamma"][0]
print(f"released at t = {one['shed_t'][0]:g}: Gamma = {gamma:+.6f} (L^2/T, counter-clockwise positive), "
      f"Kutta residual after the jump {one['shed_residual'][0]:.1e}")
print(f"bound circulation after it: {one['bound_circulation'][1]:+.6f}, "
      f"total circulation {one['circulation_total'][1]:.1e}")
impulse = np.hypot(one["impulse_x"], one["impulse_y"])
print(f"largest |linear impulse| over the run: {impulse.max():.1e}, "
      f"largest |angular impulse|: {np.abs(one['angular_impulse']).max():.1e}")
print(f"body velocity u + i v at t = 0.01: {one['u'][1]:+.4f} {one['v'][1]:+.4f}i with the release, "
      f"{none['u'][1]:+.4f} {none['v'][1]:+.4f}i without")

# %%
# The one vortex changes the whole run. Without a wake the camber runs to its limit and the foil
# stops (tutorial 4); with it, the foil turns (here past the requested heading) and moves off:

for r, label in ((one, "one release"), (none, "no shedding")):
    print(f"{label:12s}: at t = {r.t[-1]:g}, heading {r.final('theta'):.4f} rad, "
          f"speed {r.final('speed'):.4f} L/T, camber {r.final('camber'):+.4f}")

fig, axes = plt.subplots(1, 2, figsize=(10, 3.5), constrained_layout=True)
for r, label in ((one, "one release at t = 0"), (none, "no shedding")):
    axes[0].plot(r.t, r["theta"], label=label)
    axes[1].plot(r.t, r["speed"], label=label)
axes[0].axhline(0.3, color="k", ls="--", lw=0.6)
axes[0].set_ylabel("heading (rad)")
axes[1].set_ylabel("speed of the centroid (L/T)")
for ax in axes:
    ax.set_xlabel("time (T)")
axes[0].legend()

# %%
# The foil and its single vortex at the end (red: counter-clockwise), in the lab frame:

ax = plot_snapshot(one.to_xarray())
ax.set_xlabel("x (L)")
ax.set_ylabel("y (L)")
