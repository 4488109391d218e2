"""Contact models written in Python: subclass ContactModel, implement calc (and optionally
calc_diff), register the class under a name, and name it in a config's [controller.contact]
`model`; ffmpc.run and ffmpc.check then build it (docs/python.md, "Contact models in Python")."""
from __future__ import annotations

from typing import Mapping, Sequence, Union

import numpy as np

from . import _ffmpc

Parameter = Union[float, Sequence[float]]


class ContactModel:
    """The law of a soft contact in the contact frame's three axes (ffmpc::mpc::ContactModel).

    parameters: the keys of [controller.contact] the model reads, with their defaults (a float,
    or a list of floats); the constructor gets them as keyword arguments.
    calc(deflection, velocity, acceleration, force) -> the force rate, three floats: Δp = p - p_c,
    ṗ and p̈ of the contact point (world-aligned), λ in the three axes.
    calc_diff(same) -> (∂λ̇/∂Δp, ∂λ̇/∂ṗ, ∂λ̇/∂p̈, ∂λ̇/∂λ), 3 x 3 each. Optional: without it the
    framework differentiates calc numerically (central differences, a step per entry).
    Each call holds the GIL; a model in Python is not bound by the solver's no-allocation rule."""

    parameters: Mapping[str, Parameter] = {}

    def calc(self, deflection: np.ndarray, velocity: np.ndarray, acceleration: np.ndarray,
             force: np.ndarray) -> np.ndarray:
        raise NotImplementedError(f"{type(self).__name__}.calc")

    def calc_diff(self, deflection: np.ndarray, velocity: np.ndarray, acceleration: np.ndarray,
                  force: np.ndarray):
        raise NotImplementedError  # not called: the class does not define calc_diff


def register_contact_model(name: str, cls: type) -> None:
    """Makes `cls` (a ContactModel subclass) the contact model `name` of ffmpc.run / ffmpc.check
    in this process; a name registered again is replaced."""
    if not (isinstance(cls, type) and issubclass(cls, ContactModel)):
        raise ValueError(f"register_contact_model: {cls!r} is not a subclass of ffmpc.ContactModel")
    if not name.isidentifier():
        raise ValueError(f"register_contact_model: {name!r} is not a valid name")
    for key, default in dict(cls.parameters).items():
        if not isinstance(default, (int, float)) and not (
                isinstance(default, (list, tuple)) and all(isinstance(x, (int, float)) for x in default)):
            raise ValueError(f"{cls.__name__}.parameters['{key}']: a float or a list of floats, "
                             f"got {default!r}")
    _ffmpc._python_contact_models[name] = cls


def check_derivatives(cls: type, parameters: Mapping[str, Parameter] | None = None,
                      axes: str = "xyz", points: int = 20, seed: int = 1,
                      tolerance: float = 1e-6):
    """The plugin kit's checker (ffmpc/testing/derivatives.hpp) on a Python contact model: its
    calc_diff (or the numerical derivatives) against central differences of calc at random points
    about a contact pressed 2 cm deep, with the class's parameters (defaults, then `parameters`). Returns (passes, report text, blocks: one dict per
    derivative with its worst entry)."""
    if axes not in ("z", "xyz"):
        raise ValueError(f"axes: 'z' or 'xyz', got {axes!r}")
    values = {**dict(cls.parameters), **dict(parameters or {})}
    return _ffmpc._check_contact_model(cls, values, axes, points, seed, tolerance)
