"""Speed by gain: the asymptotic speed as a function of the feedback gain, and its inverse.

The paper's navigation idea: the heading is set by proportional control, the speed by the gain.
Both vehicles have an exact time-rescaling symmetry that makes the gain-to-speed map a power law
once one point of it is known:

* **Cart.** With c'(0) = 0 and a start from rest (or any initial velocities scaled with
  sqrt(kp)), replacing kp by s kp traverses the same path sqrt(s) times faster, so the asymptotic
  speed is ``v(kp) = v(kp_ref) sqrt(kp / kp_ref)`` *exactly* (tested to 1e-10).
* **Foil.** The camber law has the single time scale 1/kp: with the time step and the shedding
  interval scaled by 1/s, kp -> s kp traverses the same path s times faster,
  ``v(kp) = v(kp_ref) kp / kp_ref``. At fixed numerics it holds to the discretisation error of
  the shedding (see docs/foil-convergence.md).
* **Waypoint missions.** Line-of-sight guidance is a function of position only, so a whole
  mission is one trajectory of the same symmetry (the cart's default controller tick scales
  with it; the foil's heading-error limit keeps the single time scale): its mean speed from the
  first waypoint on (:func:`~headway.analysis.metrics.mission_speed`) follows the same law.

:func:`calibrate` runs the reference point once and caches the result on disk (keyed by a hash of
the scenario, so a changed scenario is recalibrated); :func:`gain_for_speed` inverts the map;
:func:`simulate_at_speed` runs a scenario with ``control.speed``. All work on validated
:class:`~headway.io.common.Scenario` objects; what each vehicle's symmetry needs comes from the
vehicle registry (:mod:`headway.registry`).
"""
from __future__ import annotations

import dataclasses
import hashlib
import json
import os
from dataclasses import asdict, dataclass
from pathlib import Path

from ..analysis.metrics import mission_speed, tail_mean
from ..registry import get as get_vehicle

__all__ = ["SpeedMap", "calibrate", "gain_for_speed", "cache_dir", "SpeedRequestError", "measured_speed",
           "reference_run", "simulate_at_speed"]


class SpeedRequestError(ValueError):
    """A requested speed the vehicle cannot be given by the gain alone."""


@dataclass(frozen=True)
class SpeedMap:
    """``speed = coefficient * kp ** exponent`` for one scenario (speed in L/T, kp as in the law).

    Parameters
    ----------
    vehicle : str
        The vehicle's kind.
    exponent : float
        Of its gain-to-speed symmetry (cart 1/2, foil 1).
    kp_ref : float
        The calibration run's gain.
    speed_ref : float
        Its measured speed (L/T; :func:`measured_speed`).
    tail : float
        Fraction of the run the speed was averaged over.
    key : str
        Hash of the calibrated scenario (the cache key).

    Attributes
    ----------
    coefficient : float
        ``speed_ref / kp_ref ** exponent``.
    """

    vehicle: str
    exponent: float
    kp_ref: float
    speed_ref: float
    tail: float
    key: str

    @property
    def coefficient(self) -> float:
        return self.speed_ref / self.kp_ref**self.exponent

    def speed(self, kp: float) -> float:
        """Asymptotic speed at gain ``kp``.

        Parameters
        ----------
        kp : float
            The gain, as in the law.

        Returns
        -------
        float
            Speed (L/T).
        """
        return self.coefficient * kp**self.exponent

    def gain(self, speed: float) -> float:
        """The gain that gives the asymptotic ``speed``.

        Parameters
        ----------
        speed : float
            Requested speed (L/T), > 0 (:class:`SpeedRequestError` otherwise).

        Returns
        -------
        float
            The gain.
        """
        if not speed > 0:
            raise SpeedRequestError(f"control.speed = {speed!r}: must be > 0")
        return (speed / self.coefficient) ** (1.0 / self.exponent)


def cache_dir() -> Path:
    """Where calibrations are kept: ``$HEADWAY_CACHE_DIR``, else ``$XDG_CACHE_HOME/headway``."""
    env = os.environ.get("HEADWAY_CACHE_DIR")
    if env:
        return Path(env)
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "headway" / "speed-maps"


def _key(scenario, tail: float) -> str:
    sc = scenario
    text = repr((sc.kind, sc.vehicle, sc.initial, sc.control, sc.simulation, sc.shedding, tail))
    return hashlib.sha256(text.encode()).hexdigest()[:20]


def _check_symmetry(scenario):
    law = scenario.control
    if law.name not in ("proportional", "waypoints"):
        raise SpeedRequestError("control.speed needs control.law = 'proportional' or 'waypoints'")
    if law.name == "waypoints":
        for k in ("ki", "kd"):
            if getattr(law, k) != 0.0:
                raise SpeedRequestError(f"control.speed needs control.{k} = 0: the integral and derivative terms "
                                        "have time scales of their own, so the gain-to-speed law does not hold")
    elif len(law.heading.times) > 1:
        raise SpeedRequestError(
            "control.speed with a heading schedule of several steps: the gain-to-speed law holds for one "
            "step from the initial state; give heading = [[0.0, value]] (multi-step missions are planned "
            "by the waypoint law)")
    v = get_vehicle(scenario.kind)
    if not v.speed_exponent:
        raise SpeedRequestError(f"control.speed: the {scenario.kind} has no gain-to-speed symmetry")
    if any(getattr(scenario.initial, k) != 0.0 for k in v.rest_velocities):
        raise SpeedRequestError("control.speed needs a start from rest (initial velocities 0)")
    if v.check_speed_request is not None:
        try:
            v.check_speed_request(scenario)
        except ValueError as exc:
            raise SpeedRequestError(str(exc)) from None


def measured_speed(res, tail: float = 0.05) -> float:
    """The speed a request is compared with (L/T): for a waypoint mission the mean from the first
    waypoint on (:func:`~headway.analysis.metrics.mission_speed`), otherwise the mean over the last
    ``tail`` of the run (the asymptotic speed).

    Parameters
    ----------
    res : Result
        A run with a ``speed`` series.
    tail : float
        Fraction of the run averaged over (not for a mission).

    Returns
    -------
    float
        Speed (L/T).
    """
    if "waypoint_index" in res.series:
        return mission_speed(res.t, res["speed"], res["waypoint_index"])[0]
    return tail_mean(res.t, res["speed"], tail)


def _with_gain(v, scenario, kp: float):
    """``v.with_gain(scenario, kp)``, or :class:`SpeedRequestError` for a vehicle without it."""
    if v.with_gain is None:
        raise SpeedRequestError(f"control.speed: the {v.kind} cannot have its gain replaced (no with_gain)")
    return v.with_gain(scenario, kp)


def _reference(scenario, kp_ref: float | None):
    """The scenario at its reference gain (``control.speed`` removed, the symmetry checked)."""
    _check_symmetry(scenario)
    v = get_vehicle(scenario.kind)
    if kp_ref is None:
        kp = scenario.control.kp
        # a requested speed leaves a placeholder gain; the foil at kp = 1 would take 12 times
        # longer than at the paper's gain
        kp_ref = kp.values[0] if scenario.speed is None and len(kp.times) == 1 else v.kp_ref
    ref = dataclasses.replace(_with_gain(v, scenario, float(kp_ref)), speed=None, speed_schedule=None)
    return ref, float(kp_ref)


def reference_run(scenario, *, kp_ref: float | None = None, tail: float = 0.05, progress=None):
    """Run a scenario (``control.speed`` ignored) at its reference gain and read its speed map.

    The reference gain is ``kp_ref``, else the scenario's own constant ``kp``, else the vehicle's
    default (1 for the cart, 12 for the foil). Returns the
    :class:`~headway.simulation.result.Result` of that run and the :class:`SpeedMap` it fixes (not
    cached). Raises :class:`SpeedRequestError` when the symmetry does not hold for the scenario,
    the run diverges, or a mission does not reach its first waypoint.

    Parameters
    ----------
    scenario : Scenario
        A validated scenario of the proportional or waypoint law, from rest.
    kp_ref : float, optional
        The reference gain.
    tail : float
        Fraction of the run the speed is averaged over.
    progress : callable, optional
        ``progress(t, t_final)`` of the run.

    Returns
    -------
    result : Result
        The reference run.
    speed_map : SpeedMap
    """
    ref, kp_ref = _reference(scenario, kp_ref)
    v = get_vehicle(ref.kind)
    res = v.run(ref, progress)
    if not res.completed:
        raise SpeedRequestError(f"the calibration run at kp = {kp_ref:g} diverged ({res.reason}); "
                                "this heading step cannot be flown with this law")
    v_ref = measured_speed(res, tail)
    if ref.control.name == "waypoints" and not v_ref > 0:
        raise SpeedRequestError(f"the calibration run at kp = {kp_ref:g} did not reach the first waypoint "
                                f"by simulation.t_final ({res.reason or 'time limit'}); the mission cannot "
                                "be calibrated")
    return res, SpeedMap(ref.kind, v.speed_exponent, kp_ref, v_ref, tail, _key(ref, tail))


def calibrate(scenario, *, kp_ref: float | None = None, tail: float = 0.05, use_cache: bool = True) -> SpeedMap:
    """The gain-to-speed map of a scenario (a validated ``Scenario``; ``control.speed`` ignored).

    Runs the scenario once at its reference gain (:func:`reference_run`) and measures the
    asymptotic speed (for a mission: its speed from the first waypoint on); the exact scaling law
    of the vehicle does the rest. The result is cached in :func:`cache_dir` under a hash of the
    scenario.

    Parameters
    ----------
    scenario : Scenario
    kp_ref : float, optional
        The reference gain (:func:`reference_run`).
    tail : float
        Fraction of the run the speed is averaged over.
    use_cache : bool
        Read and write the cache.

    Returns
    -------
    SpeedMap
    """
    ref, kp_ref = _reference(scenario, kp_ref)
    key = _key(ref, tail)
    path = cache_dir() / f"{ref.kind}-{key}.json"
    if use_cache and path.is_file():
        try:
            return SpeedMap(**json.loads(path.read_text()))
        except (ValueError, TypeError):
            pass
    _, sm = reference_run(ref, kp_ref=kp_ref, tail=tail)
    if use_cache:
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            tmp = path.with_suffix(".tmp")
            tmp.write_text(json.dumps(asdict(sm)))
            os.replace(tmp, path)
        except OSError:
            pass  # a read-only cache only costs a recalibration next time
    return sm


def gain_for_speed(scenario, speed: float, **kwargs) -> tuple[float, SpeedMap]:
    """The gain that gives ``speed`` for a scenario, and the map used.

    Parameters
    ----------
    scenario : Scenario
    speed : float
        Requested speed (L/T).
    **kwargs
        Passed to :func:`calibrate` (``kp_ref``, ``tail``, ``use_cache``).

    Returns
    -------
    kp : float
    speed_map : SpeedMap
    """
    sm = calibrate(scenario, **kwargs)
    return sm.gain(speed), sm


def simulate_at_speed(scenario, progress=None):
    """Run a scenario with ``control.speed``: the gain from its gain-to-speed map.

    A vehicle with an exact rescaling of its runs (the foil: :func:`~headway.simulation.foil.rescale_time`)
    gets the reference run mapped by the symmetry, so the request is met exactly: its fixed steps
    and releases are not scale-free, and a direct run at another gain differs from the mapped one
    by round-off that the chaotic wake amplifies (docs/navigation.md); the factor is in the
    attribute ``time_rescaled_by``. Otherwise the scenario is run at the gain found. A request that
    cannot be met raises :class:`SpeedRequestError`.

    Parameters
    ----------
    scenario : Scenario
        With ``speed`` set (``control.speed``, L/T).
    progress : callable, optional
        ``progress(t, t_final)``.

    Returns
    -------
    Result
        The run; the gain used is in its attributes.
    """
    v = get_vehicle(scenario.kind)
    if v.rescale is not None:
        ref, sm = reference_run(scenario, progress=progress)
        kp = sm.gain(scenario.speed)
        res = v.rescale(ref, sm.kp_ref / kp)
    else:
        kp, sm = gain_for_speed(scenario, scenario.speed)
        res = v.run(dataclasses.replace(_with_gain(v, scenario, kp), speed=None, speed_schedule=None), progress)
    res.attrs.update(requested_speed=scenario.speed, kp_from_speed=kp, speed_map_exponent=sm.exponent,
                     speed_map_coefficient=sm.coefficient, speed_map_kp_ref=sm.kp_ref)
    return res
