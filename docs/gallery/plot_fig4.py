"""
Fig. 4: heading, speed and offset of the cart
=============================================

Heading (rad), speed of the centre of mass (L/T) and mass offset ``c`` (L) against time for
the gains ``k_p = 0.25`` and 1, the paper's step from ``pi/2`` to 1.4 rad from rest. The printed
summary gives the final speeds and their ratio, which the time-rescaling symmetry of the law makes
exactly the square root of the gain ratio (:doc:`/cart`).
"""

# %%
# ``headway reproduce fig4`` calls this function, with a progress bar, and moves the files
# into its output folder:

import tempfile
from pathlib import Path

import matplotlib.pyplot as plt

from headway.plotting.figures import FIGURES

with tempfile.TemporaryDirectory() as folder:
    made = FIGURES["fig4"](folder)
    print(made.summary)
    images = [plt.imread(f) for f in made.files if Path(f).suffix == ".png"]

# %%
# The figure as written (PNG, 150 dpi):

for image in images:
    fig = plt.figure(figsize=(image.shape[1] / 150, image.shape[0] / 150), dpi=150)
    fig.figimage(image)
