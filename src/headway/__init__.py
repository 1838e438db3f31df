"""headway: single-input planar vehicles steered by proportional heading control.

The public API (everything else is reachable through the subpackages ``models``, ``control``,
``simulation``, ``io`` and ``plotting``):

- the cart: :class:`CartParameters`, :class:`CartInitial`, :class:`CartNumerics`,
  :func:`simulate_cart`, :func:`judicious_offset`;
- control: :class:`Proportional`, :class:`PID`, :class:`Waypoints` (with :class:`LineOfSight`
  guidance), :class:`Prescribed`, :class:`NoControl`, :class:`Schedule`;
- the foil: :func:`simulate_foil`;
- scenarios: :func:`load_scenario`, :func:`parse_scenario`, :func:`simulate`,
  :class:`ScenarioError`;
- results: :class:`Result` (``.to_xarray()``, ``.to_netcdf()``, ``.plot()``).
"""
from .control.guidance import LineOfSight
from .control.laws import PID, NoControl, Prescribed, Proportional, Waypoints
from .control.schedules import Schedule
from .io.scenario import ScenarioError, load_scenario, parse_scenario, simulate
from .models.cart import CartParameters
from .simulation.cart import CartInitial, CartNumerics, judicious_offset, simulate_cart
from .simulation.foil import simulate_foil
from .simulation.result import Result

__version__ = "0.1.0"

__all__ = [
    "CartParameters", "CartInitial", "CartNumerics", "simulate_cart", "judicious_offset",
    "Proportional", "PID", "Waypoints", "LineOfSight", "Prescribed", "NoControl", "Schedule", "simulate_foil",
    "load_scenario", "parse_scenario", "simulate", "ScenarioError", "Result",
]
