"""Cost terms written in Python: the polishing config's contact_force term (λ - λ̄, its reference
set by the task) written in Python runs the polishing experiment as the built-in does (with its
derivatives to 1e-9; differentiated numerically within 0.5 %); the plugin kit's checker passes on
it and names a wrong derivative; bad classes and keys raise."""
import tomllib

import numpy as np
import pytest

import ffmpc
from conftest import SOURCE, assert_same_run

CONFIG = SOURCE / "configs" / "polishing_force_feedback.toml"
SHORT = {"plant.duration": 2.0}  # the contact phase, with the force term on, starts at 1 s


class ContactForce(ffmpc.Cost):
    """r = λ - λ̄ (eq. 25.6), the built-in "contact_force"."""
    signals = ("lambda",)
    parameters = {"reference": []}

    def __init__(self, reference):
        self.initial = np.asarray(reference, float)

    def shape(self, dims, q0):
        n = dims["lambda"]
        return n, self.initial if len(self.initial) else np.zeros(n)

    def calc(self, signals, reference):
        return signals["lambda"] - reference


class ContactForceWithDerivatives(ContactForce):
    def calc_diff(self, signals, reference):
        return {"lambda": np.eye(len(reference))}


class WrongDerivative(ContactForce):
    def calc_diff(self, signals, reference):
        return {"lambda": 2 * np.eye(len(reference))}


class Unknown(ffmpc.Cost):
    signals = ("lambda_rate",)

    def calc(self, signals, reference):
        return signals["lambda_rate"]


@pytest.fixture(scope="module", autouse=True)
def registered():
    for name, cls in (("py_force", ContactForce), ("py_force_d", ContactForceWithDerivatives),
                      ("py_rate", Unknown)):
        ffmpc.register_cost(name, cls)


def term_index(name):
    with CONFIG.open("rb") as f:
        return [c["name"] for c in tomllib.load(f)["cost"]].index(name)


FORCE = f"cost.{term_index('force')}.type"


@pytest.fixture(scope="module")
def builtin(tmp_path_factory):
    return ffmpc.run(CONFIG, set=SHORT, out=tmp_path_factory.mktemp("builtin") / "r")


def test_with_its_derivatives_it_runs_as_the_builtin_term(builtin, tmp_path):
    ran = ffmpc.run(CONFIG, set={**SHORT, FORCE: "py_force_d"}, out=tmp_path / "r")
    assert_same_run(ran, builtin)


def test_differentiated_numerically_it_runs_within_half_a_percent(builtin, tmp_path, capfd):
    ran = ffmpc.run(CONFIG, set={**SHORT, FORCE: "py_force"}, out=tmp_path / "r")
    assert ran.summary["completed"]
    for key in ("E_P_mm", "E_lambda_N", "lambda_max_N"):
        assert ran.summary[key] == pytest.approx(builtin.summary[key], rel=5e-3, abs=1e-9), key
    assert ran.summary["solver"]["mean_iterations"] == pytest.approx(
        builtin.summary["solver"]["mean_iterations"], rel=0.02)
    # The log's notice names the Python class, not the C++ adapter.
    err = capfd.readouterr().err
    assert "cost term test_costs.ContactForce (Python) is differentiated numerically" in err


def test_in_a_problem_it_solves_as_the_builtin_term():
    ours = ffmpc.Problem.from_config(CONFIG, set={FORCE: "py_force_d"})
    theirs = ffmpc.Problem.from_config(CONFIG)
    plans = []
    for problem in (ours, theirs):
        problem.update(1.5, force=np.array([0.0, 0.0, 20.0]))  # in contact: the term is on
        solver = ffmpc.Solver(problem)
        solver.set_initial_guess(*problem.rest_guess())
        report = solver.solve(max_iterations=20)
        plans.append((report, solver.plan))
    assert plans[0][0]["iterations"] == plans[1][0]["iterations"]
    np.testing.assert_allclose(np.array(plans[0][1].us), np.array(plans[1][1].us), rtol=0,
                               atol=1e-9)


def test_the_checker_passes_on_it_and_names_a_wrong_derivative():
    problem = ffmpc.Problem.from_config(CONFIG)
    passes, text, blocks = ffmpc.check_derivatives(ContactForceWithDerivatives, problem=problem)
    assert passes, text
    assert [b["block"] for b in blocks] == ["dr/dz"]
    passes, text, blocks = ffmpc.check_derivatives(WrongDerivative, problem=problem)
    assert not passes and "FAIL dr/dz" in text
    assert blocks[0]["analytic"] == pytest.approx(2 * blocks[0]["numeric"], rel=1e-6)


def test_bad_terms_and_keys_raise():
    with pytest.raises(ValueError, match="not a subclass of ffmpc.Cost"):
        ffmpc.register_cost("x", ffmpc.ContactModel)
    with pytest.raises(ValueError, match=r"signals: no signal 'force'"):
        ffmpc.register_cost("x", type("Bad", (ffmpc.Cost,), {"signals": ("force",)}))
    ffmpc.check(CONFIG, set={FORCE: "py_force", f"{FORCE[:-5]}.reference": [5.0]})
    with pytest.raises(ffmpc.Error, match=r"unknown key 'referenc'"):
        ffmpc.check(CONFIG, set={FORCE: "py_force", f"{FORCE[:-5]}.referenc": [5.0]})
    # The classical formulation has no lambda_rate signal.
    classical = SOURCE / "configs" / "polishing_classical.toml"
    with classical.open("rb") as f:
        n = len(tomllib.load(f)["cost"])
    with pytest.raises(ffmpc.Error, match=r"Unknown \(Python\) needs the signal 'lambda_rate'"):
        ffmpc.check(classical, set={f"cost.{n}": {"type": "py_rate", "name": "rate", "weight": 1.0}})
