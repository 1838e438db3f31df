"""Motion-capture replay and fitting: tracked robots against headway's runs (docs/experiment.md).

* :mod:`.track`: the planar pose record :class:`Track` (scenario units), :class:`TrackError` (a bad
  file: its line, column and what was expected), the plain ``t,x,y,theta`` CSV; :mod:`.read`:
  :func:`read_track`, either kind of file;
* :mod:`.motive`: the rigid-body CSV that OptiTrack Motive exports (its header rows, quaternion or
  Euler rotation, position), projected on the ground plane (+Y up by default), and its writer;
* :mod:`.smoothing`: heading, speed and yaw rate by a Savitzky-Golay smoother, and the noise level;
* :mod:`.replay`: a scenario run at a track's times; :mod:`.synthetic`: noisy tracks of known runs;
* :mod:`.fitting`: :func:`fit`, least squares of simulated against tracked pose, with intervals from
  the Jacobian, the fitted scenario and its TOML text (:mod:`.scenario_text`);
* :mod:`.figure`: the comparison figure.
"""
from .fitting import Estimate, FitResult, fit
from .motive import read_motive, write_motive
from .read import read_track
from .smoothing import Kinematics, estimate_kinematics, noise_level
from .synthetic import synthetic_track
from .track import Track, TrackError, read_plain, write_plain

__all__ = ["Track", "TrackError", "read_track", "read_plain", "write_plain", "read_motive", "write_motive",
           "Kinematics", "estimate_kinematics", "noise_level", "synthetic_track", "Estimate", "FitResult", "fit"]
