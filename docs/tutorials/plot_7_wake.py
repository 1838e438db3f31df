"""
7. The wake
===========

The run of tutorial 6 again (the Fig. 2 law from rest to ``t = 2`` T, ``dt = shedding interval =
0.01`` T), now looking at what it leaves behind: 200 point vortices, one per release, each
moving with the flow. A run's result holds the final wake (``vortex_x``, ``vortex_y``,
``vortex_gamma``, lab frame, on the dimension ``vortex``) and its history (``wake_x``, ... on
``(t_wake, vortex_slot)``, one slot per vortex in order of birth, NaN where a vortex does not
exist yet), sampled every ``FoilNumerics.wake_output_dt``.
"""

# %%
import matplotlib.pyplot as plt
import numpy as np

import headway
from headway.plotting.foil import plot_snapshot

law = headway.Proportional(kp=12.0, heading=0.3)
swim = headway.simulate_foil(headway.FoilParameters(), headway.FoilInitial(), law,
                             headway.Shedding(interval=0.01),
                             headway.FoilNumerics(t_final=2.0, dt=0.01, output_dt=0.05, wake_output_dt=0.5))
ds = swim.to_xarray()

# %%
# The foil and its wake at the end, drawn by :func:`headway.plotting.foil.plot_snapshot`: red
# vortices turn counter-clockwise, blue clockwise, the area of a dot grows with its strength.

fig, ax = plt.subplots(figsize=(8, 4.5), constrained_layout=True)
plot_snapshot(ds, ax)
ax.set(xlabel="x (L)", ylabel="y (L)")

# %%
# The circulation it holds: the vortices of each sign, and the bound circulation of the foil,
# which balances them.

g = ds["vortex_gamma"].values
print(f"{g.size} vortices: {np.sum(g > 0)} counter-clockwise (sum {g[g > 0].sum():+.4f} L^2/T), "
      f"{np.sum(g < 0)} clockwise (sum {g[g < 0].sum():+.4f} L^2/T)")
print(f"sum of the wake {g.sum():+.6f}, bound circulation {float(ds['bound_circulation'][-1]):+.6f}")
first = int(np.argmax(np.abs(g)))
print(f"strongest vortex: id {int(ds['vortex_id'][first])}, Gamma = {g[first]:+.4f} L^2/T")

# %%
# The wake's history, sampled every 0.5 T, in one frame that holds every vortex of the run: the
# starting vortex (the strongest, red) drifts away up and to the left, and the foil lays a trail
# of mostly clockwise vortices behind it as it swims.

wx, wy = ds["wake_x"].values, ds["wake_y"].values
frame = dict(xlim=(np.nanmin(wx) - 0.5, max(np.nanmax(wx), float(ds["x"].max())) + 2.0),
             ylim=(min(np.nanmin(wy), float(ds["y"].min())) - 1.0, np.nanmax(wy) + 0.5))
times = ds["t_wake"].values[1:]
fig, axes = plt.subplots(2, 2, figsize=(10, 6.5), sharex=True, sharey=True, constrained_layout=True)
for ax, t in zip(axes.flat, times):
    plot_snapshot(ds, ax, time=float(t))
    for note in list(ax.texts):  # its count of vortices outside its own frame: none in this one
        note.remove()
    ax.set(**frame)
for ax in axes[:, 0]:
    ax.set_ylabel("y (L)")
for ax in axes[-1]:
    ax.set_xlabel("x (L)")

# %%
# A vortex's track is one slot of the history. The vortex released first, at ``t = 0``:

slot = 0
track_x = ds["wake_x"].isel(vortex_slot=slot).values
track_y = ds["wake_y"].isel(vortex_slot=slot).values
print(f"slot {slot}: vortex id {int(ds['wake_vortex_id'][slot])}, born at t = {float(ds['wake_birth_t'][slot]):g}")
for t, x, y in zip(ds["t_wake"].values, track_x, track_y):
    print(f"  t = {t:3g}: ({x:+.4f}, {y:+.4f})")

# %%
# The same wake over time as an animation, from a run's file, is one command:
# ``headway animate OUT.nc -o foil.gif``.
