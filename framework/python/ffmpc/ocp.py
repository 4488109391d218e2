"""Problems and solvers from Python: ffmpc.Problem is the OCP of a config, built by the
controller's own code (formulation, constraints, cost terms, task, horizon), or of its [robot],
[controller] and [[cost]] tables given as dicts; ffmpc.Solver is a solver of the registry on one
(docs/python.md, "Problems and solvers")."""
from __future__ import annotations

from typing import Any, Mapping, Optional, Sequence

from . import _ffmpc
from .experiment import PathLike, overrides

Problem = _ffmpc.Problem
Solver = _ffmpc.Solver


def _from_config(config: PathLike, set: Optional[Mapping[str, Any]] = None) -> Problem:
    """The OCP of a config (a path or a shipped config's name) with overrides as in ffmpc.run,
    the whole config checked as `ffmpc run` checks it; its task's settings are applied at t = 0
    from the robot at rest ([robot] q0, v0). Its solver is Solver(problem)."""
    return _ffmpc.Problem._from_config(str(config), overrides(set))


def _from_parts(robot: Mapping[str, Any], controller: Mapping[str, Any],
                cost: Sequence[Mapping[str, Any]] = (),
                plugins: Optional[Mapping[str, Any]] = None) -> Problem:
    """The OCP of tables given as dicts, each read as the same table of a config file: `robot`
    ([robot]: urdf, contact_frame, lock, q0, v0), `controller` ([controller]: formulation, horizon,
    dt, its sub-tables; the solver's keys go to Solver), `cost` (the [[cost]] tables: type, name,
    weight, ...), `plugins` ([plugins]: paths). No task: x0 is the robot's q0, v0 and the nodes
    keep the [[cost]] settings, contact off."""
    tables: dict[str, Any] = {"robot": robot, "controller": controller}
    if cost:
        tables["cost"] = list(cost)
    if plugins is not None:
        tables["plugins"] = plugins
    return _ffmpc.Problem._from_parts(tables)


Problem.from_config = staticmethod(_from_config)
Problem.from_parts = staticmethod(_from_parts)
