"""Contact models written in Python: the linear spring-damper of the polishing config in Python
runs the polishing experiment as the built-in one does (with its analytic derivatives to rounding,
differentiated numerically within 0.5 %); the plugin kit's checker passes on it and names a wrong
derivative; a model's exception ends the run and is raised."""
import numpy as np
import pytest

import ffmpc
from conftest import SOURCE, assert_same_run

CONFIG = SOURCE / "configs" / "polishing_force_feedback.toml"
SHORT = {"plant.duration": 1.2}


class Linear(ffmpc.ContactModel):
    """λ̇ = -K ṗ - B p̈ (eq. 18), the built-in "linear" model."""
    parameters = {"stiffness": [1000.0], "damping": [100.0]}

    def __init__(self, stiffness, damping):
        self.K = np.broadcast_to(np.asarray(stiffness, float), 3).copy()
        self.B = np.broadcast_to(np.asarray(damping, float), 3).copy()

    def calc(self, deflection, velocity, acceleration, force):
        return -(self.B * acceleration) - self.K * velocity


class LinearWithDerivatives(Linear):
    def calc_diff(self, deflection, velocity, acceleration, force):
        zero = np.zeros((3, 3))
        return zero, np.diag(-self.K), np.diag(-self.B), zero


class WrongDerivative(LinearWithDerivatives):
    def calc_diff(self, deflection, velocity, acceleration, force):
        d = list(super().calc_diff(deflection, velocity, acceleration, force))
        d[1] = 2 * d[1]  # ∂λ̇/∂ṗ twice too large
        return tuple(d)


class Failing(Linear):
    calls = 0

    def calc(self, deflection, velocity, acceleration, force):
        Failing.calls += 1
        if Failing.calls > 500:
            raise ArithmeticError("the law failed")
        return super().calc(deflection, velocity, acceleration, force)


@pytest.fixture(scope="module", autouse=True)
def registered():
    for name, cls in (("py_linear", Linear), ("py_linear_d", LinearWithDerivatives),
                      ("py_failing", Failing)):
        ffmpc.register_contact_model(name, cls)


@pytest.fixture(scope="module")
def builtin(tmp_path_factory):
    return ffmpc.run(CONFIG, set=SHORT, out=tmp_path_factory.mktemp("builtin") / "r")


def test_with_its_derivatives_it_runs_as_the_builtin_model(builtin, tmp_path):
    ran = ffmpc.run(CONFIG, set={**SHORT, "controller.contact.model": "py_linear_d"},
                    out=tmp_path / "r")
    assert_same_run(ran, builtin)


def test_differentiated_numerically_it_runs_within_half_a_percent(builtin, tmp_path, capfd):
    ran = ffmpc.run(CONFIG, set={**SHORT, "controller.contact.model": "py_linear"},
                    out=tmp_path / "r")
    assert ran.summary["completed"]
    # The log's notice names the Python class, not the C++ adapter.
    assert ("contact model test_models.Linear (Python) is differentiated numerically"
            in capfd.readouterr().err)
    for key in ("E_P_mm", "E_lambda_N", "lambda_max_N"):
        assert ran.summary[key] == pytest.approx(builtin.summary[key], rel=5e-3, abs=1e-9), key
    assert ran.summary["solver"]["mean_iterations"] == pytest.approx(
        builtin.summary["solver"]["mean_iterations"], rel=0.02)
    np.testing.assert_allclose(ran.log["lambda_meas_z"], builtin.log["lambda_meas_z"],
                               rtol=0, atol=0.05)


def test_the_checker_passes_on_it_and_names_a_wrong_derivative():
    for axes in ("z", "xyz"):
        passes, text, blocks = ffmpc.check_derivatives(LinearWithDerivatives, axes=axes)
        assert passes, text
        assert {b["block"] for b in blocks} == {"d(rate)/d(deflection)", "d(rate)/d(velocity)",
                                                "d(rate)/d(acceleration)", "d(rate)/d(lambda)"}
    passes, text, blocks = ffmpc.check_derivatives(WrongDerivative, {"stiffness": [2000.0]})
    assert not passes
    failed = [b for b in blocks if b["error"] > 1e-6]
    assert [b["block"] for b in failed] == ["d(rate)/d(velocity)"], text
    assert "FAIL d(rate)/d(velocity)" in text
    assert failed[0]["analytic"] == pytest.approx(2 * failed[0]["numeric"], rel=1e-6)


def test_its_parameters_are_config_keys(tmp_path):
    ffmpc.check(CONFIG, set={"controller.contact.model": "py_linear",
                             "controller.contact.stiffness": [1500.0]})
    with pytest.raises(ffmpc.Error, match="controller.contact.stifness"):
        ffmpc.check(CONFIG, set={"controller.contact.model": "py_linear",
                                 "controller.contact.stifness": [1500.0]})
    with pytest.raises(ffmpc.Error, match="py_linaer"):
        ffmpc.check(CONFIG, set={"controller.contact.model": "py_linaer"})


def test_an_exception_in_the_model_ends_the_run_and_is_raised(tmp_path):
    Failing.calls = 0
    with pytest.raises(ArithmeticError, match="the law failed"):
        ffmpc.run(CONFIG, set={"plant.duration": 5.0, "controller.contact.model": "py_failing"},
                  out=tmp_path / "r")
    # The run stopped at the next progress report, with its files.
    summary = ffmpc.load_run(tmp_path / "r").summary
    assert not summary["completed"] and summary["t_end_s"] < 5.0


def test_registration_refuses_what_is_not_a_model():
    with pytest.raises(ValueError, match="not a subclass of ffmpc.ContactModel"):
        ffmpc.register_contact_model("x", object)
    with pytest.raises(ValueError, match="not a valid name"):
        ffmpc.register_contact_model("a b", Linear)

    class BadParameter(Linear):
        parameters = {"stiffness": "stiff"}
    with pytest.raises(ValueError, match=r"BadParameter.parameters\['stiffness'\]"):
        ffmpc.register_contact_model("bad", BadParameter)


def test_a_study_runs_a_python_model_one_run_at_a_time(tmp_path, capfd):
    study = tmp_path / "study.toml"
    study.write_text(f"""
[study]
pid = [true]
seeds = [3, 5]
tilts_deg = [0.0]
set = ["plant.duration=0.5"]
threads = 2

[[study.variant]]
name = "python"
config = "{CONFIG}"
set = ['controller.contact.model="py_linear_d"']

[[study.variant]]
name = "builtin"
config = "{CONFIG}"
""")
    result = ffmpc.study(study, out=tmp_path / "s", progress="none")
    assert "4 runs on 1 threads" in capfd.readouterr().out
    runs = {r["name"]: r for r in result.summary["runs"]}
    assert len(runs) == 4 and all(r["ok"] for r in runs.values())
    for seed in (3, 5):
        python = runs[f"python-pid-s{seed}-t0"]
        builtin = runs[f"builtin-pid-s{seed}-t0"]
        for key in ("E_P_mm", "E_lambda_N", "lambda_max_N"):
            assert python[key] == pytest.approx(builtin[key], rel=1e-9, abs=1e-12), key
