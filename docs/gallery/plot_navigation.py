"""
Navigation: waypoint missions
=============================

The bundled waypoint missions flown by line-of-sight guidance (:doc:`/navigation`): the cart's
gentle S at a requested speed (``navigation-cart``, its lateral axis stretched), and the foil's
square and its 180-degree turn and back (``navigation-foil``): paths with the waypoints and
their acceptance circles, speed against the request, heading against the guidance heading and
the cross-track error. The summary lists the waypoints reached, the settled speed and the RMS
cross-track error of each mission. It takes a minute or more (a quick build,
``HEADWAY_DOCS_FAST=1``, shows the script without running it).
"""

# %%
# ``headway reproduce navigation`` calls this function, with a progress bar, and moves the files
# into its output folder:

import tempfile
from pathlib import Path

import matplotlib.pyplot as plt

from headway.plotting.figures import FIGURES

with tempfile.TemporaryDirectory() as folder:
    made = FIGURES["navigation"](folder)
    print(made.summary)
    images = [plt.imread(f) for f in made.files if Path(f).suffix == ".png"]

# %%
# The figure as written (PNG, 150 dpi):

for image in images:
    fig = plt.figure(figsize=(image.shape[1] / 150, image.shape[0] / 150), dpi=150)
    fig.figimage(image)
