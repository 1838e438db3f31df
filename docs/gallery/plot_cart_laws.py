"""
The cart's two laws: where each does what is asked
==================================================

The paper's law ``c'' = k_p (theta - theta_d)`` (left) and the steering law of
:doc:`/cart-control` (right) on the Fig. 4 cart, mapped over heading step and initial offset
(top) and over requested speed and, for the paper's law, the gain or, for the steering law, its
gait frequency (bottom): green where the law did what was asked, amber
where the run stayed bounded without doing it, red where it diverged or the mass ran off its
rail. The top-left panel also shows the judicious offset. The maps take about a minute (a quick
build, ``HEADWAY_DOCS_FAST=1``, shows the script without running it).
"""

# %%
# ``headway reproduce cart-laws`` calls this function, with a progress bar, and moves the files
# into its output folder:

import tempfile
from pathlib import Path

import matplotlib.pyplot as plt

from headway.plotting.figures import FIGURES

with tempfile.TemporaryDirectory() as folder:
    made = FIGURES["cart-laws"](folder)
    print(made.summary)
    images = [plt.imread(f) for f in made.files if Path(f).suffix == ".png"]

# %%
# The figure as written (PNG, 150 dpi):

for image in images:
    fig = plt.figure(figsize=(image.shape[1] / 150, image.shape[0] / 150), dpi=150)
    fig.figimage(image)
