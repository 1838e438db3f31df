"""Gymnasium environments of headway's vehicles (the optional extra ``headway[rl]``).

Importing this package registers, with :mod:`gymnasium`:

* ``headway/CartHeading-v0``: the cart with a moving mass, action ``c''``
  (:mod:`headway.envs.cart`); ``gymnasium.make_vec(..., vectorization_mode="vector_entry_point")``
  gives :class:`~headway.envs.cart_vector.CartHeadingVectorEnv`, many carts on one compiled kernel;
* ``headway/FoilSwim-v0``: the shedding Joukowski foil, action the camber rate
  (:mod:`headway.envs.foil`).

``gymnasium.make("headway.envs:headway/CartHeading-v0")`` imports this package on the way. The
environment classes are imported on first use, so registering costs only the import of gymnasium.
"""
from __future__ import annotations

from importlib import import_module
from typing import Any

try:
    import gymnasium
except ImportError as exc:  # pragma: no cover - depends on the installation
    raise ImportError("headway.envs needs gymnasium: pip install 'headway[rl]'") from exc

__all__ = ["CartHeadingEnv", "CartHeadingVectorEnv", "FoilSwimEnv", "CartTask", "FoilTask", "ENV_IDS"]

#: The registered ids, each with its entry point (and the cart's vector entry point).
ENV_IDS: dict[str, dict[str, Any]] = {
    "headway/CartHeading-v0": dict(entry_point="headway.envs.cart:CartHeadingEnv",
                                   vector_entry_point="headway.envs.cart_vector:CartHeadingVectorEnv"),
    "headway/FoilSwim-v0": dict(entry_point="headway.envs.foil:FoilSwimEnv"),
}

_LOCATIONS = {"CartHeadingEnv": "cart", "CartTask": "cart", "CartHeadingVectorEnv": "cart_vector",
              "FoilSwimEnv": "foil", "FoilTask": "foil"}

for _id, _points in ENV_IDS.items():
    if _id not in gymnasium.registry:  # importing twice (a reload) registers once
        gymnasium.register(id=_id, **_points)


def __getattr__(name: str):
    if name in _LOCATIONS:
        value = getattr(import_module(f".{_LOCATIONS[name]}", __name__), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'headway.envs' has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(_LOCATIONS))
