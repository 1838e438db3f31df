"""
Fig. 2: the swimming foil
=========================

The foil with its wake at the end, and its heading and speed against time for two gains
(``k_p = 12`` and 4), under the camber law ``s' = k_p (theta - 0.3)`` from rest, to ``t = 20`` T
with a step and shedding interval of 0.005 T (the bundled scenario ``foil-fig2``). Tutorials
6 and 7 run the start of it with coarser numerics. This figure takes a minute or more to
compute, so a quick build of this site (``HEADWAY_DOCS_FAST=1``) shows its script without
running it.
"""

# %%
# ``headway reproduce fig2`` calls this function, with a progress bar, and moves the files
# into its output folder:

import tempfile
from pathlib import Path

import matplotlib.pyplot as plt

from headway.plotting.figures import FIGURES

with tempfile.TemporaryDirectory() as folder:
    made = FIGURES["fig2"](folder)
    print(made.summary)
    images = [plt.imread(f) for f in made.files if Path(f).suffix == ".png"]

# %%
# The figure as written (PNG, 150 dpi):

for image in images:
    fig = plt.figure(figsize=(image.shape[1] / 150, image.shape[0] / 150), dpi=150)
    fig.figimage(image)
