"""
Fig. 1: the cart's path
=======================

The path of the cart's centre of mass (lab frame, L) as the paper's Fig. 4 cart (``a = 3, b =
2, M = 1, J = 4, m = 1/2``) accelerates from rest under ``c'' = k_p (theta - theta_d)`` with
``k_p = 0.25``, its heading stepped from ``pi/2`` to 1.4 rad, from the judicious initial offset;
the cart is drawn at a few instants (the mass as a red dot), and the start is enlarged on the
right. Tutorial 3 explains the judicious offset.
"""

# %%
# ``headway reproduce fig1`` calls this function, with a progress bar, and moves the files
# into its output folder:

import tempfile
from pathlib import Path

import matplotlib.pyplot as plt

from headway.plotting.figures import FIGURES

with tempfile.TemporaryDirectory() as folder:
    made = FIGURES["fig1"](folder)
    print(made.summary)
    images = [plt.imread(f) for f in made.files if Path(f).suffix == ".png"]

# %%
# The figure as written (PNG, 150 dpi):

for image in images:
    fig = plt.figure(figsize=(image.shape[1] / 150, image.shape[0] / 150), dpi=150)
    fig.figimage(image)
