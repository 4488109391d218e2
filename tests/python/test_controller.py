"""ffmpc.Controller: the MPC controller of a config driven from Python as the closed loop drives
it: the offline solve, warm-started re-plans converging, the plan in force (xs, us, K), commands;
bad input raises."""
import numpy as np
import pytest

import ffmpc
from conftest import SOURCE

CONFIG = SOURCE / "configs" / "polishing_force_feedback.toml"


@pytest.fixture()
def controller():
    return ffmpc.Controller.from_config(str(CONFIG))


def robot_q0():
    import tomllib
    with CONFIG.open("rb") as f:
        return np.array(tomllib.load(f)["robot"]["q0"])


def test_offline_solve_then_warm_started_plans(controller):
    q = robot_q0()
    v = np.zeros(controller.nv)
    tau = np.zeros(controller.nv)
    force = np.zeros(3)
    first = controller.start(q, v, tau, force)
    assert first["converged"] and not first["failed"]
    reports = []
    for i in range(1, 6):
        controller.observe(q, v, tau, force)
        reports.append(controller.plan(i * 0.002))
    assert all(r["converged"] and not r["failed"] for r in reports)
    # Warm-started from the shifted solution at the same state: few iterations.
    assert max(r["iterations"] for r in reports) <= 2
    # The C++ call's wall time holds the solve's.
    assert all(r["time_plan"] >= r["time_total"] > 0.0 for r in reports)
    assert controller.status == "good" and controller.plans == 5  # start() is not counted
    plan = controller.plan_in_force
    assert plan.horizon == 5 and len(plan.xs) == 6 and len(plan.us) == 5 and len(plan.K) == 5
    assert plan.K[0].shape == (len(plan.us[0]), plan.K[0].shape[1])
    assert plan.start_time == pytest.approx(0.010)
    command = controller.command(q, v, tau, force)
    assert command.shape == (controller.nv,) and np.all(np.isfinite(command))
    np.testing.assert_array_equal(command, plan.us[0][:controller.nv])
    assert controller.formulation == "force_feedback"


def test_bad_input_raises(controller):
    with pytest.raises(ValueError, match=r"force: expected 3 floats"):
        controller.observe(robot_q0(), np.zeros(6), np.zeros(6), np.zeros(2))
    with pytest.raises(ffmpc.Error, match="controller.horizon"):
        ffmpc.Controller.from_config(str(CONFIG), ["controller.horizon=0"])
