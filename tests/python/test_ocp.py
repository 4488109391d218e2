"""ffmpc.Problem and ffmpc.Solver: the OCP of a config solves as the controller solves it (the
offline solve and warm-started, shifted re-plans: the same iterations, xs and us to 1e-12); a
problem built from dicts with an exact solution (a linear-quadratic one) converges in one SQP
iteration to the solution of its KKT system in NumPy; bad names, keys and sizes raise."""
import tomllib

import numpy as np
import pytest

import ffmpc
from conftest import SOURCE

CONFIG = SOURCE / "configs" / "polishing_force_feedback.toml"

# A slider: one prismatic joint along z, so that its dynamics are linear (M q̈ = τ - g, M and g
# constant) and with quadratic costs its OCP is an LQR.
SLIDER = """<?xml version="1.0"?>
<robot name="slider">
  <link name="base"/>
  <link name="carriage">
    <inertial><origin xyz="0 0 0"/><mass value="2.0"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
  </link>
  <link name="contact"/>
  <joint name="z" type="prismatic">
    <parent link="base"/><child link="carriage"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="100" velocity="10"/>
  </joint>
  <joint name="tip" type="fixed">
    <parent link="carriage"/><child link="contact"/><origin xyz="0 0 0.1"/>
  </joint>
</robot>
"""


def config_robot():
    with CONFIG.open("rb") as f:
        return tomllib.load(f)


def test_config_problem_solves_as_the_controller():
    """The offline solve, then three re-plans (the 2nd and 3rd warm-started by a shift), driven
    once through ffmpc.Controller and once through Problem + Solver."""
    controller = ffmpc.Controller.from_config(str(CONFIG))
    problem = ffmpc.Problem.from_config(CONFIG)
    solver = ffmpc.Solver(problem)
    assert problem.formulation == "force_feedback" and problem.has_task
    assert problem.horizon == 5 and problem.nx == len(solver.plan.xs[0])
    q0 = np.array(config_robot()["robot"]["q0"])
    nv = problem.nv
    rest = (q0, np.zeros(nv), np.zeros(nv), np.zeros(3))

    expected = controller.start(*rest)
    problem.update(0.0, *rest)
    problem.prepare_offline(*rest)
    solver.set_initial_guess(*problem.rest_guess())
    got = solver.solve(max_iterations=max(1, problem.settings["offline_iterations"]))
    compare(got, expected, solver.plan, controller.plan_in_force)

    rng = np.random.default_rng(3)
    for i in range(1, 4):
        t = i * 0.002
        m = (q0 + 0.02 * rng.standard_normal(nv), 0.1 * rng.standard_normal(nv),
             rng.standard_normal(nv), np.array([0.0, 0.0, 10.0 * i]))
        controller.observe(*m)
        expected = controller.plan(t)
        problem.update(t, *m)
        if i > 1:  # the controller's first re-plan starts from the offline solve unshifted
            solver.shift()
        got = solver.solve(start_time=t)
        compare(got, expected, solver.plan, controller.plan_in_force)
        assert got["iterations"] >= 1


def compare(got, expected, plan, expected_plan):
    assert got["iterations"] == expected["iterations"]
    assert got["converged"] == expected["converged"] and not got["failed"]
    assert got["cost"] == pytest.approx(expected["cost"], rel=1e-12, abs=0)
    for name in ("xs", "us", "K"):
        np.testing.assert_allclose(np.array(getattr(plan, name)),
                                   np.array(getattr(expected_plan, name)), rtol=0, atol=1e-12)
    assert plan.start_time == expected_plan.start_time


def slider_problem(tmp_path, horizon, dt, weights, **controller):
    urdf = tmp_path / "slider.urdf"
    urdf.write_text(SLIDER)
    wq, wv, wt, tq, tv = weights
    return ffmpc.Problem.from_parts(
        robot={"urdf": str(urdf), "contact_frame": "contact", "q0": [0.3], "v0": [-0.5]},
        controller={"formulation": "classical", "horizon": horizon, "dt": dt,
                    "contact": {"axes": "z"}, **controller},
        cost=[{"type": "joint_configuration", "name": "q", "weight": wq, "terminal_weight": tq,
               "axes_weights": [2.0], "reference": [0.1]},
              {"type": "joint_velocity", "name": "v", "weight": wv, "terminal_weight": tv},
              {"type": "torque_regularisation", "name": "tau", "weight": wt}])


def lqr_solution(model, horizon, dt, weights, x0, q_ref, aq):
    """min sum_k dt (wq/2 (aq (q_k - q_ref))² + wv/2 v_k² + wt/2 (τ_k - g)²)
           + tq/2 (aq (q_N - q_ref))² + tv/2 v_N²
    s.t. v_{k+1} = v_k + dt (τ_k - g) / M, q_{k+1} = q_k + dt v_{k+1}: the KKT system of the
    equality-constrained QP in z = (x_1..x_N, u_0..u_{N-1}), solved directly."""
    wq, wv, wt, tq, tv = weights
    data = model.create_data()
    g = ffmpc.rnea(model, data, np.zeros(1), np.zeros(1), np.zeros(1))[0]
    M = ffmpc.crba(model, data, np.zeros(1))[0, 0]
    A = np.array([[1.0, dt], [0.0, 1.0]])
    B = np.array([dt * dt / M, dt / M])
    c = -g * B
    N = horizon
    nz = 3 * N
    H = np.zeros((nz, nz))
    h = np.zeros(nz)
    for k in range(1, N + 1):  # x_k at 2 (k - 1); x_0 is fixed
        i = 2 * (k - 1)
        sq, sv = (tq, tv) if k == N else (dt * wq, dt * wv)
        H[i, i] += sq * aq * aq
        h[i] -= sq * aq * aq * q_ref
        H[i + 1, i + 1] += sv
    for k in range(N):  # u_k at 2 N + k
        j = 2 * N + k
        H[j, j] += dt * wt
        h[j] -= dt * wt * g
    G = np.zeros((2 * N, nz))
    b = np.zeros(2 * N)
    for k in range(N):  # x_{k+1} - A x_k - B u_k = c
        G[2 * k:2 * k + 2, 2 * k:2 * k + 2] = np.eye(2)
        if k > 0:
            G[2 * k:2 * k + 2, 2 * (k - 1):2 * k] = -A
        G[2 * k:2 * k + 2, 2 * N + k] = -B
        b[2 * k:2 * k + 2] = c + (A @ x0 if k == 0 else 0.0)
    kkt = np.block([[H, G.T], [G, np.zeros((2 * N, 2 * N))]])
    z = np.linalg.solve(kkt, np.concatenate([-h, b]))[:nz]
    xs = np.vstack([x0, z[:2 * N].reshape(N, 2)])
    return xs, z[2 * N:].reshape(N, 1)


@pytest.mark.parametrize("name", ["sqp", "csqp"])
def test_lqr_converges_in_one_iteration(tmp_path, name):
    horizon, dt = 20, 0.01
    weights = (5.0, 0.5, 0.2, 3.0, 0.4)
    problem = slider_problem(tmp_path, horizon, dt, weights)
    assert not problem.has_task and problem.costs == ["q", "v", "tau"]
    np.testing.assert_array_equal(problem.x0, [0.3, -0.5])
    model = ffmpc.Model.from_urdf(str(tmp_path / "slider.urdf"))
    for x0 in (np.array([0.3, -0.5]), np.array([-0.2, 0.4])):
        xs, us = lqr_solution(model, horizon, dt, weights, x0, 0.1, 2.0)
        scale = np.abs(us).max()
        # One full Newton step from x0 with zero controls lands on the solution, up to the bias
        # of the solver's regularisation (mu = 1e-9 on Q_uu and V's diagonal): 5e-7 relative.
        solver = ffmpc.Solver(problem, name, {"max_iterations": 10, "kkt_tolerance": 1e-5})
        report = solver.solve(x0=x0)
        assert report["converged"] and report["iterations"] == 1, report
        assert report["step_lengths"] == [1.0]
        np.testing.assert_allclose(np.array(solver.plan.us), us, rtol=0, atol=1e-6 * scale)
        np.testing.assert_allclose(np.array(solver.plan.xs), xs, rtol=0, atol=1e-6)
        # A second step removes that bias.
        solver = ffmpc.Solver(problem, name, {"max_iterations": 10, "kkt_tolerance": 1e-9})
        report = solver.solve(x0=x0)
        assert report["converged"] and report["iterations"] == 2, report
        np.testing.assert_allclose(np.array(solver.plan.us), us, rtol=0, atol=1e-11 * scale)
        np.testing.assert_allclose(np.array(solver.plan.xs), xs, rtol=0, atol=1e-11)


def test_warm_start_and_guess(tmp_path):
    problem = slider_problem(tmp_path, 10, 0.01, (5.0, 0.5, 0.2, 3.0, 0.4))
    solver = ffmpc.Solver(problem, "sqp", {"max_iterations": 10, "kkt_tolerance": 1e-6})
    solver.solve()
    plan = solver.plan
    # From its own solution the solver has nothing to do.
    solver.set_initial_guess(plan.xs, plan.us)
    assert solver.solve()["iterations"] == 0
    # A shift moves the iterate one node earlier (the last node keeps its value).
    solver.shift()
    solver.solve(max_iterations=1)
    assert solver.max_iterations == 10  # for that solve only
    solver.set_initial_guess(np.array(plan.xs), np.array(plan.us))  # 2-D arrays too
    solver.max_iterations = 3
    assert solver.max_iterations == 3


def test_bad_input_raises(tmp_path):
    problem = slider_problem(tmp_path, 4, 0.01, (1.0, 1.0, 1.0, 1.0, 1.0))
    robot = {"urdf": str(tmp_path / "slider.urdf"), "q0": [0.0]}
    with pytest.raises(ffmpc.Error, match=r"unknown solver 'sqpp'; did you mean one of 'sqp'"):
        ffmpc.Solver(problem, "sqpp")
    with pytest.raises(ffmpc.Error, match=r"unknown key 'max_iteration' in \[controller\]"):
        ffmpc.Solver(problem, "sqp", {"max_iteration": 3})
    with pytest.raises(ffmpc.Error, match=r"controller.max_iterations"):
        ffmpc.Solver(problem, "sqp", {"max_iterations": 0})
    with pytest.raises(ffmpc.Error, match=r"unknown key 'horizn' in \[controller\]"):
        slider_problem(tmp_path, 4, 0.01, (1.0,) * 5, horizn=3)
    with pytest.raises(ffmpc.Error, match=r"unknown formulation 'classicl'; did you mean 'classical'.*controller.formulation"):
        ffmpc.Problem.from_parts(robot=robot,
                                 controller={"formulation": "classicl"})
    with pytest.raises(ffmpc.Error, match=r"cost\[0\].type"):
        ffmpc.Problem.from_parts(robot=robot,
                                 controller={"formulation": "classical", "contact": {}},
                                 cost=[{"type": "joint_configuraton", "name": "q", "weight": 1.0}])
    with pytest.raises(ffmpc.Error, match="controller.horizon"):
        ffmpc.Problem.from_config(CONFIG, set={"controller.horizon": 0})
    with pytest.raises(ffmpc.Error, match="has no task"):
        problem.update(0.0)
    solver = ffmpc.Solver(problem, "sqp")
    with pytest.raises(ValueError, match=r"xs: expected 5 vectors of 2 floats, got 4"):
        solver.set_initial_guess([np.zeros(2)] * 4, [np.zeros(1)] * 4)
    with pytest.raises(ValueError, match=r"us\[2\]: expected 1 floats"):
        solver.set_initial_guess([np.zeros(2)] * 5, [np.zeros(1)] * 2 + [np.zeros(3)] * 2)
    with pytest.raises(ValueError, match=r"x0: expected 2 floats"):
        solver.solve(x0=np.zeros(3))
    with pytest.raises(ValueError, match="max_iterations"):
        solver.solve(max_iterations=0)
