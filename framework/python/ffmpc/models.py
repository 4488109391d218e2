"""Contact models and cost terms written in Python: subclass ContactModel or Cost, implement calc
(and optionally calc_diff), register the class under a name, and name it in a config (a
[controller.contact] `model`, a [[cost]] `type`); ffmpc.run, ffmpc.check and ffmpc.Problem then
build it (docs/python.md, "Contact models and cost terms in Python")."""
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


SIGNALS = ("q", "v", "tau", "lambda", "lambda_rate", "w")


class Cost:
    """A cost term c * 1/2 * sum_i (w_i r_i)^2 of a residual r on the node's signals
    (ffmpc::ocp::Cost; the weight c, the axes weights w, the switch and the reference are the
    node's, set by the [[cost]] table and the task).

    signals: the signals calc reads, among "q", "v", "tau", "lambda", "lambda_rate", "w" (a
    formulation without one refuses the term).
    parameters: the keys of its [[cost]] table the term reads besides the node-level ones (type,
    name, weight, terminal_weight, axes_weights, node_gain), with their defaults (a float or a
    list of floats); the constructor gets them as keyword arguments.
    shape(dims, q0) -> (nr, reference): the residual's size and the initial reference (None: the
    term has none), given each signal's size in the formulation (dims["q"], ...; 0 when absent)
    and the robot's q0. The default: the sizes of its signals summed, no reference.
    calc(signals, reference) -> r, nr floats; `signals` maps each declared signal to its value.
    calc_diff(signals, reference) -> {signal: dr/d(signal), nr x its size} for the signals r
    depends on. Optional: without it the framework differentiates calc numerically (central
    differences over every signal of the node, two calls per entry).
    Each call holds the GIL; a term in Python is not bound by the solver's no-allocation rule."""

    signals: Sequence[str] = ()
    parameters: Mapping[str, Parameter] = {}

    def shape(self, dims: Mapping[str, int], q0: np.ndarray):
        return sum(dims[s] for s in self.signals), None

    def calc(self, signals: Mapping[str, np.ndarray], reference: np.ndarray) -> np.ndarray:
        raise NotImplementedError(f"{type(self).__name__}.calc")

    def calc_diff(self, signals: Mapping[str, np.ndarray], reference: np.ndarray):
        raise NotImplementedError  # not called: the class does not define calc_diff


def check_parameters(what: str, cls: type) -> None:
    for key, default in dict(cls.parameters).items():
        if not isinstance(default, (int, float)) and not (
                isinstance(default, (list, tuple)) and all(isinstance(x, (int, float)) for x in default)):
            raise ValueError(f"{what}: {cls.__name__}.parameters['{key}']: a float or a list of "
                             f"floats, got {default!r}")


def register(what: str, name: str, cls: type, base: type, table: dict) -> None:
    if not (isinstance(cls, type) and issubclass(cls, base)):
        raise ValueError(f"{what}: {cls!r} is not a subclass of ffmpc.{base.__name__}")
    if not name.isidentifier():
        raise ValueError(f"{what}: {name!r} is not a valid name")
    check_parameters(what, cls)
    table[name] = cls


def register_contact_model(name: str, cls: type) -> None:
    """Makes `cls` (a ContactModel subclass) the contact model `name` of ffmpc.run / ffmpc.check
    in this process; a name registered again is replaced."""
    register("register_contact_model", name, cls, ContactModel, _ffmpc._python_contact_models)


def register_cost(name: str, cls: type) -> None:
    """Makes `cls` (a Cost subclass) the cost term type `name` of every config read in this
    process (ffmpc.run, ffmpc.study, ffmpc.check, ffmpc.Problem, ffmpc.Controller); a name
    registered again is replaced."""
    for s in getattr(cls, "signals", ()):
        if s not in SIGNALS:
            raise ValueError(f"register_cost: {cls.__name__}.signals: no signal {s!r} "
                             f"(the signals: {', '.join(SIGNALS)})")
    register("register_cost", name, cls, Cost, _ffmpc._python_costs)


def check_derivatives(cls: type, parameters: Mapping[str, Parameter] | None = None,
                      axes: str = "xyz", points: int = 20, seed: int = 1,
                      tolerance: float = 1e-6, problem=None):
    """The plugin kit's checker (ffmpc/testing/derivatives.hpp) on a Python contact model or cost
    term, with the class's parameters (defaults, then `parameters`): its calc_diff (or the
    numerical derivatives) against central differences of calc at random points. A contact
    model: about a contact pressed 2 cm deep, on `axes`. A cost term: dr/dz on the signals of
    `problem`'s formulation (an ffmpc.Problem; default: the polishing_force_feedback config's) at
    `points` points about its x0 and rest control, in and out of contact. Returns (passes,
    report text, blocks: one dict per derivative with its worst entry)."""
    values = {**dict(cls.parameters), **dict(parameters or {})}
    if isinstance(cls, type) and issubclass(cls, Cost):
        if problem is None:
            problem = _ffmpc.Problem._from_config("polishing_force_feedback", [])
        return problem._check_cost(cls, values, points, seed, tolerance)
    if axes not in ("z", "xyz"):
        raise ValueError(f"axes: 'z' or 'xyz', got {axes!r}")
    return _ffmpc._check_contact_model(cls, values, axes, points, seed, tolerance)
