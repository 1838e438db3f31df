"""
6. Swimming
===========

With a release at every step the foil of tutorials 4 and 5 swims: the paper's Fig. 2. The camber
rate follows the heading error, ``s' = k_p (theta - theta_d)`` with ``k_p = 12`` L/(T rad) and
``theta_d = 0.3`` rad, the camber limited to ``|s| <= 0.3`` L, from rest along the lab x axis;
every release satisfies the Kutta condition and keeps the total impulse (tutorial 5) at zero, so
what the foil and its surrounding flow gain is balanced by the impulse of the wake it leaves.

The paper's figure runs to ``t = 20`` T with a step and shedding interval of 0.005 T
(``headway reproduce fig2``, in the gallery). This tutorial runs the first 2 T with the coarser
``dt = shedding interval = 0.01`` T, a quick look; how the results depend on the interval is
the subject of :doc:`/foil-convergence`.
"""

# %%
import numpy as np

import headway

law = headway.Proportional(kp=12.0, heading=0.3)
swim = headway.simulate_foil(headway.FoilParameters(), headway.FoilInitial(), law,
                             headway.Shedding(interval=0.01),
                             headway.FoilNumerics(t_final=2.0, dt=0.01, output_dt=0.05))
print(swim)

# %%
# Heading, speed of the centroid and camber against time (``Result.plot``): the camber runs to
# its lower limit and stays there while the heading rises, then swings back as the heading passes
# the request; meanwhile the foil speeds up.

swim.plot()

for t in (0.5, 1.0, 1.5, 2.0):
    i = int(np.argmin(np.abs(swim.t - t)))
    print(f"t = {swim.t[i]:3g}: heading {swim['theta'][i]:.4f} rad, speed {swim['speed'][i]:.4f} L/T, "
          f"camber {swim['camber'][i]:+.4f}, {int(swim['n_vortices'][i])} vortices")

# %%
# What the model conserves, checked on the run's own outputs: the total circulation (Kelvin),
# the total impulse (recomputed from the flow, independently of the velocity solve) and the Kutta
# condition after every release:

print(f"largest |total circulation|: {np.abs(swim['circulation_total']).max():.1e}")
print(f"largest |linear impulse|: {np.hypot(swim['impulse_x'], swim['impulse_y']).max():.1e}, "
      f"largest |angular impulse|: {np.abs(swim['angular_impulse']).max():.1e}")
print(f"largest Kutta residual over {swim['shed_t'].size} releases: {np.abs(swim['shed_residual']).max():.1e}")
print(f"vortices removed on reaching the body: {int(swim.final('n_removed'))}")

# %%
# The run as an :class:`xarray.Dataset`: every time series on ``t`` with its units and long
# name, the final wake on ``vortex``, the wake history on ``(t_wake, vortex_slot)``, the release
# log on ``event``, and the parameters and numerics as attributes (the same content
# ``Result.to_netcdf`` writes to a file):

ds = swim.to_xarray()
print(ds[["x", "y", "theta", "speed", "camber"]])
print(ds["speed"].attrs)
