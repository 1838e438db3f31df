"""
Fig. 5: the foil slowing down after a gain step
===============================================

The Fig. 2 start at ``k_p = 12`` up to ``t = 8`` T, then continued with the gain stepped to 1
and to 4 (and kept at 12) up to ``t = 20`` T: deceleration without turning, in the paper's ideal
model (left column) and, beside it, with body drag (right column; :doc:`/foil-dissipation`).
This is the slowest figure, several minutes; a quick build (``HEADWAY_DOCS_FAST=1``) shows its
script without running it.
"""

# %%
# ``headway reproduce fig5`` calls this function, with a progress bar, and moves the files
# into its output folder:

import tempfile
from pathlib import Path

import matplotlib.pyplot as plt

from headway.plotting.figures import FIGURES

with tempfile.TemporaryDirectory() as folder:
    made = FIGURES["fig5"](folder)
    print(made.summary)
    images = [plt.imread(f) for f in made.files if Path(f).suffix == ".png"]

# %%
# The figure as written (PNG, 150 dpi):

for image in images:
    fig = plt.figure(figsize=(image.shape[1] / 150, image.shape[0] / 150), dpi=150)
    fig.figimage(image)
