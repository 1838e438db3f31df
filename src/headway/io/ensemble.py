"""The ``[ensemble]`` table of a scenario: many runs that differ only by their initial heading.

A scenario with an ``[ensemble]`` table is run as ``size`` members (:mod:`headway.analysis.ensemble`,
``headway run``): member ``k`` (``k = 0 .. size - 1``) is the scenario with its initial heading
``initial.theta + k * perturbation``, so member 0 is the scenario as written. The perturbation is
one-sided (never ``theta0 - eps``) so that the unperturbed run is always one of the members. The
keys (the public contract)::

    [ensemble]
    size = 8                  # members, an integer >= 2 (required)
    perturbation = 1e-12      # rad, > 0 (required): the step of the initial heading
    variable = "speed"        # the output whose end-of-run value is summarised and clustered
    statistic = "mean"        # "mean": its time mean over the last `window`; "final": its last sample
    window = 2.0              # T, for "mean" only; default a tenth of simulation.t_final
    gap = 0.1                 # branches: sorted values split where neighbours differ by more than
                              # gap * the median |value| (relative, dimensionless)

Errors raise :class:`~headway.io.common.ScenarioError` naming the key (``ensemble.size``), the
value and what is allowed.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..registry import get as get_vehicle
from ..validation import ParameterError, check_choice, check_int, check_number
from .common import ScenarioError, table

__all__ = ["EnsembleSpec", "parse_ensemble", "ENSEMBLE_KEYS", "STATISTICS"]

ENSEMBLE_KEYS = {"size", "perturbation", "variable", "statistic", "window", "gap"}
STATISTICS = ("mean", "final")


@dataclass(frozen=True)
class EnsembleSpec:
    """A validated ``[ensemble]`` table.

    Parameters
    ----------
    size : int
        Number of members N (>= 2).
    perturbation : float
        Step of the initial heading between members (rad, > 0): member ``k`` starts at
        ``theta0 + k * perturbation``, ``k = 0 .. N - 1``.
    variable : str
        Output variable (a time series of the vehicle's runs) summarised per member.
    statistic : str
        ``"mean"``: the trapezoidal time mean of ``variable`` over the last ``window`` of a run;
        ``"final"``: its last finite sample.
    window : float
        Averaging window (T) of ``statistic = "mean"``; ``nan`` for ``"final"``.
    gap : float
        Relative gap of the branch clustering (dimensionless, > 0): the members' values, sorted,
        are split into branches wherever two neighbours differ by more than ``gap`` times the
        median absolute value (:func:`headway.analysis.ensemble.gap_clusters`).
    """

    size: int
    perturbation: float
    variable: str = "speed"
    statistic: str = "mean"
    window: float = math.nan
    gap: float = 0.1

    def __post_init__(self):
        check_int("size", self.size, minimum=2)
        check_number("perturbation", self.perturbation, minimum=0.0, strict=True)
        if not isinstance(self.variable, str) or not self.variable or self.variable == "t":
            raise ParameterError("variable", self.variable, "must be the name of an output time series")
        check_choice("statistic", self.statistic, STATISTICS)
        if self.statistic == "mean":
            check_number("window", self.window, minimum=0.0, strict=True)
        elif not math.isnan(self.window):
            raise ParameterError("window", self.window, "only with statistic = 'mean'")
        check_number("gap", self.gap, minimum=0.0, strict=True)

    def headings(self, theta0: float) -> np.ndarray:
        """The members' initial headings ``theta0 + k * perturbation`` (rad), ``k = 0 .. size - 1``.

        Parameters
        ----------
        theta0 : float
            Member 0's initial heading (rad).

        Returns
        -------
        numpy.ndarray, shape (size,)
        """
        return float(theta0) + np.arange(self.size) * self.perturbation

    def describe_statistic(self) -> str:
        """What a member's value is, in words: ``"time mean of speed over the last 2 T"``."""
        if self.statistic == "final":
            return f"final value of {self.variable}"
        return f"time mean of {self.variable} over the last {self.window:g} T"


def parse_ensemble(raw: dict, scenario) -> EnsembleSpec:
    """Validate the ``[ensemble]`` table of ``raw`` (a parsed scenario) for the validated ``scenario``.

    Parameters
    ----------
    raw : dict
        The parsed TOML of the scenario, holding the table ``ensemble``.
    scenario : Scenario
        The scenario of member 0 (the rest of ``raw``, validated): its vehicle says which output
        variables exist, its ``initial.theta`` is perturbed and its ``simulation.t_final`` bounds
        the window.

    Returns
    -------
    EnsembleSpec

    Raises
    ------
    ScenarioError
        Naming the key (``ensemble.size``, ``ensemble.perturbation``, ...).
    """
    sec = table(raw, "ensemble", ENSEMBLE_KEYS)
    for key in ("size", "perturbation"):
        if key not in sec:
            raise ScenarioError(f"ensemble.{key}", None, "required: [ensemble] needs size (an integer >= 2) and "
                                                         "perturbation (rad, > 0)")
    size = sec["size"]
    if isinstance(size, bool) or not isinstance(size, int) or size < 2:
        raise ScenarioError("ensemble.size", size, "must be an integer >= 2 (the number of members)")
    eps = sec["perturbation"]
    try:
        eps = check_number("ensemble.perturbation", eps, minimum=0.0, strict=True)
    except ParameterError as exc:
        raise ScenarioError(exc.key, exc.value, f"{exc.allowed} (rad: the step of the initial heading)") from None
    theta0 = getattr(scenario.initial, "theta", None)
    if theta0 is None:
        raise ScenarioError("ensemble", sec, f"the {scenario.kind} has no initial.theta to perturb")
    theta0 = float(theta0)
    headings = float(theta0) + np.arange(size) * eps
    if not np.all(np.diff(headings) > 0):
        smallest = np.spacing(abs(theta0) + size * eps)
        raise ScenarioError("ensemble.perturbation", eps,
                            f"too small for initial.theta = {theta0!r}: the headings theta0 + k * perturbation "
                            f"must differ in floating point (perturbation >= {smallest:.3g} rad)")

    variable = sec.get("variable", "speed")
    variables = get_vehicle(scenario.kind).variables
    if not isinstance(variable, str) or variable == "t" or (variables and variable not in variables):
        names = ", ".join(sorted(k for k in variables if k != "t")) if variables else "an output time series"
        raise ScenarioError("ensemble.variable", variable, f"must be an output variable of the {scenario.kind}: {names}")
    statistic = sec.get("statistic", "mean")
    if statistic not in STATISTICS:
        raise ScenarioError("ensemble.statistic", statistic, "must be 'mean' (time mean over the last window) or "
                                                             "'final' (the last sample)")
    t_final = float(scenario.simulation.t_final)
    if statistic == "final":
        if "window" in sec:
            raise ScenarioError("ensemble.window", sec["window"], "only with statistic = 'mean'")
        window = math.nan
    else:
        try:
            window = check_number("ensemble.window", sec.get("window", t_final / 10.0), minimum=0.0, strict=True,
                                  maximum=t_final)
        except ParameterError as exc:
            raise ScenarioError(exc.key, exc.value, f"{exc.allowed} (T; at most simulation.t_final = {t_final:g})") from None
    try:
        gap = check_number("ensemble.gap", sec.get("gap", 0.1), minimum=0.0, strict=True)
    except ParameterError as exc:
        raise ScenarioError(exc.key, exc.value, f"{exc.allowed} (relative to the median |value|)") from None
    return EnsembleSpec(size=size, perturbation=eps, variable=variable, statistic=statistic, window=window, gap=gap)
