"""The vehicle registry: each vehicle declares, once, everything the rest of headway needs of it.

A vehicle is a :class:`Vehicle` record registered under its scenario name (``vehicle.kind``):
its scenario parser, its simulator, its gain-to-speed law, its reference scenario, its plot
panels and what its output variables are. No module outside a vehicle's own asks ``if kind ==
"foil"``: the scenario loader, the speed requests, the sweeps, the metrics, the plots and the
files look the vehicle up here. The built-in vehicles register in :mod:`headway.vehicles`,
imported the first time the registry is asked for a vehicle (:func:`set_builtin_loader`); a new
vehicle is one package plus one :func:`register` call (docs/architecture.md).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Callable

__all__ = ["Vehicle", "register", "get", "kinds", "unregister", "set_builtin_loader"]


@dataclass(frozen=True)
class Vehicle:
    """What headway knows of one kind of vehicle.

    Parameters
    ----------
    kind : str
        The scenario name (``vehicle.kind``) and ``Result.kind``.
    parse : callable
        ``parse(raw, source) -> Scenario``: a parsed TOML table validated into the vehicle's
        parameter objects; errors raise :class:`~headway.io.common.ScenarioError` by dotted key.
    run : callable
        ``run(scenario, progress) -> Result``: simulate a validated scenario; ``progress(t,
        t_final)`` is called as the run advances (or ``None``).
    speed_exponent : float
        The exact gain-to-speed law ``speed ~ kp ** speed_exponent`` of its time-rescaling
        symmetry (0 when it has none: speed requests are then refused).
    kp_ref : float
        Default reference gain of a speed calibration.
    with_gain : callable
        ``with_gain(scenario, kp) -> Scenario``: the scenario with its feedback gain replaced.
    check_speed_request : callable
        ``check_speed_request(scenario)`` raises ``ValueError`` with the reason when the symmetry
        behind a speed request does not hold for this scenario.
    rescale : callable or None
        ``rescale(result, factor) -> Result``: a run mapped by the time-rescaling symmetry
        ``t -> factor t`` without integrating (a speed request is then the reference run mapped
        exactly); ``None``: a request re-runs the scenario at the gain found.
    reference_scenario : str
        A bundled scenario (``headway:NAME``) used as the default base of maps.
    panels : tuple of (variable, label)
        Time series :meth:`Result.plot` draws, top to bottom.
    internal_variable : str
        Name of the output variable of the single internal degree of freedom (``"c"``, ``"camber"``).
    rest_velocities : tuple of str
        Initial-state fields that must be 0 for a start from rest.
    batch : callable or None
        ``batch(spec, indices) -> list of dict``: many sweep points at once (a sweep's
        ``method = "batch"``, :mod:`headway.analysis.sweep`); ``None``: not available.
    batch_laws : tuple of str
        The laws (``control.law``) the batch method runs.
    variables : dict of str -> (long_name, units)
        What each output variable of its runs is (time series, extra arrays, ``t``): the CF
        ``long_name`` and ``units`` written into its files, units in the symbols of ``units_note``
        (``"L/T"``, ``"rad"``, ``"1"`` for dimensionless).
    units_note : str
        What the unit symbols stand for (the models are nondimensional): a file's global
        attribute ``units_note``.
    fill_values : dict of str -> int
        Integer output arrays padded where they hold nothing, with the padding value (the CF
        ``_FillValue`` of their files).
    resume : callable or None
        ``resume(scenario, dataset, progress) -> Result``: continue the run a file of this vehicle
        holds (an :class:`xarray.Dataset` with its checkpoint) to the scenario's end time, the
        result being the whole run; ``ValueError`` with the reason when the file and the scenario
        do not fit together. ``None``: runs cannot be continued (``headway run --resume`` refuses).
    extra : dict
        Anything else the vehicle's own code keeps with it (headway itself reads none of it).
    """

    kind: str
    parse: Callable[[dict, str], Any]
    run: Callable[..., Any]
    speed_exponent: float = 0.0
    kp_ref: float = 1.0
    with_gain: Callable[[Any, float], Any] | None = None
    check_speed_request: Callable[[Any], None] | None = None
    rescale: Callable[[Any, float], Any] | None = None
    reference_scenario: str = ""
    panels: tuple[tuple[str, str], ...] = (("theta", "heading θ (rad)"), ("speed", "speed"))
    internal_variable: str = ""
    rest_velocities: tuple[str, ...] = ()
    batch: Callable[..., Any] | None = None
    batch_laws: tuple[str, ...] = ()
    variables: dict[str, tuple[str, str]] = field(default_factory=dict, compare=False)
    units_note: str = ""
    fill_values: dict[str, int] = field(default_factory=dict, compare=False)
    resume: Callable[..., Any] | None = None
    extra: dict = field(default_factory=dict, compare=False)


_REGISTRY: dict[str, Vehicle] = {}
_LOADER: list = []  # how the built-in vehicles get registered (set by the package), until it has run


def set_builtin_loader(loader: Callable[[], Any]) -> None:
    """Name the call that registers the built-in vehicles; it runs the first time the registry is used.

    ``import headway`` sets it (importing :mod:`headway.vehicles`), so that the registry is
    filled only when something asks for a vehicle, and importing the package stays cheap.

    Parameters
    ----------
    loader : callable
        ``loader()``, called once, with no arguments; it replaces any loader not yet run.
    """
    _LOADER[:] = [loader]


def _builtins():
    if _LOADER:
        loader = _LOADER.pop()  # popped first: the vehicles' own register() calls come back here
        loader()


def register(vehicle: Vehicle, *, replace: bool = False) -> Vehicle:
    """Register ``vehicle`` under ``vehicle.kind`` (an error if taken, unless ``replace``).

    Parameters
    ----------
    vehicle : Vehicle
    replace : bool
        Replace a vehicle already registered under the same kind (else ``ValueError``).

    Returns
    -------
    Vehicle
        ``vehicle`` itself.
    """
    if not isinstance(vehicle, Vehicle):
        raise TypeError(f"register() takes a Vehicle, got {type(vehicle).__name__}")
    _builtins()
    if vehicle.kind in _REGISTRY and not replace:
        raise ValueError(f"a vehicle of kind {vehicle.kind!r} is already registered")
    _REGISTRY[vehicle.kind] = vehicle
    return vehicle


def unregister(kind: str) -> None:
    """Remove a registered vehicle (for tests of new vehicles).

    Parameters
    ----------
    kind : str
        The vehicle's kind; a kind not registered is ignored.
    """
    _builtins()
    _REGISTRY.pop(kind, None)


def get(kind: str) -> Vehicle:
    """The vehicle registered as ``kind``; ``KeyError`` naming the registered kinds otherwise.

    Parameters
    ----------
    kind : str
        The scenario name (``vehicle.kind``): ``"cart"``, ``"foil"``, ...

    Returns
    -------
    Vehicle
    """
    _builtins()
    try:
        return _REGISTRY[kind]
    except (KeyError, TypeError):
        raise KeyError(f"unknown vehicle kind {kind!r}; registered: {', '.join(map(repr, kinds()))}") from None


def kinds() -> tuple[str, ...]:
    """The registered kinds, in registration order."""
    _builtins()
    return tuple(_REGISTRY)
