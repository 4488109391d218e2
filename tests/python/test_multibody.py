"""The multibody bindings against the C++ results (multibody_reference), to 1e-12, and their
handling of bad arguments."""
import subprocess

import numpy as np
import pytest

import ffmpc
from conftest import BUILD, IIWA


@pytest.fixture(scope="module")
def cpp():
    out = subprocess.run([str(BUILD / "bin" / "multibody_reference"), str(IIWA)],
                         check=True, capture_output=True, text=True).stdout
    values = {}
    for line in out.splitlines():
        name, *numbers = line.split()
        values[name] = np.array([float(x) for x in numbers])
    return values


@pytest.fixture(scope="module")
def point(cpp):
    """multibody_reference's (q, v, a = tau), bit for bit."""
    return cpp["q"], cpp["v"], cpp["a"]


def same(python_value, cpp_value):
    np.testing.assert_allclose(np.asarray(python_value).ravel(), cpp_value, rtol=0, atol=1e-12)


def test_dynamics_equal_the_cpp_results(iiwa, point, cpp):
    q, v, a = point
    data = iiwa.create_data()
    same(ffmpc.rnea(iiwa, data, q, v, a), cpp["rnea"])
    same(ffmpc.aba(iiwa, data, q, v, a), cpp["aba"])
    same(ffmpc.crba(iiwa, data, q), cpp["crba"])
    same(ffmpc.minverse(iiwa, data, q), cpp["minverse"])
    same(ffmpc.compute_generalized_gravity(iiwa, data, q), cpp["gravity"])
    same(ffmpc.nonlinear_effects(iiwa, data, q, v), cpp["nle"])


def test_derivatives_equal_the_cpp_results(iiwa, point, cpp):
    q, v, tau = point
    data = iiwa.create_data()
    ddq_dq, ddq_dv, ddq_dtau = ffmpc.compute_aba_derivatives(iiwa, data, q, v, tau)
    same(ddq_dq, cpp["ddq_dq"])
    same(ddq_dv, cpp["ddq_dv"])
    same(ddq_dtau, cpp["ddq_dtau"])
    dtau_dq, dtau_dv = ffmpc.compute_rnea_derivatives(iiwa, data, q, v, tau)
    same(dtau_dq, cpp["dtau_dq"])
    same(dtau_dv, cpp["dtau_dv"])


def test_kinematics_equal_the_cpp_results(iiwa, point, cpp):
    q, v, a = point
    data = iiwa.create_data()
    ffmpc.forward_kinematics(iiwa, data, q, v, a)
    placement = ffmpc.update_frame_placement(iiwa, data, "contact")
    same(placement.rotation, cpp["placement_rotation"])
    same(placement.translation, cpp["placement_translation"])
    same(ffmpc.frame_velocity(iiwa, data, "contact"), cpp["velocity_local"])
    lwa = ffmpc.ReferenceFrame.LOCAL_WORLD_ALIGNED
    same(ffmpc.frame_velocity(iiwa, data, iiwa.frame_id("contact"), lwa), cpp["velocity_lwa"])
    same(ffmpc.frame_classical_acceleration(iiwa, data, "contact", lwa),
         cpp["classical_acceleration_lwa"])
    ffmpc.compute_joint_jacobians(iiwa, data, q)
    same(ffmpc.frame_jacobian(iiwa, data, "contact", lwa), cpp["jacobian_lwa"])
    same(ffmpc.frame_jacobian(iiwa, data, "contact", ffmpc.ReferenceFrame.WORLD),
         cpp["jacobian_world"])


def test_the_derivatives_match_finite_differences(iiwa, point):
    q, v, tau = point
    data = iiwa.create_data()
    ddq_dq, ddq_dv, ddq_dtau = ffmpc.compute_aba_derivatives(iiwa, data, q, v, tau)
    h = 1e-6
    for name, analytic, arg in (("q", ddq_dq, 0), ("v", ddq_dv, 1), ("tau", ddq_dtau, 2)):
        numeric = np.empty_like(analytic)
        for j in range(iiwa.nv):
            plus, minus = [np.array(x) for x in (q, v, tau)], [np.array(x) for x in (q, v, tau)]
            plus[arg][j] += h
            minus[arg][j] -= h
            numeric[:, j] = (ffmpc.aba(iiwa, data, *plus) - ffmpc.aba(iiwa, data, *minus)) / (2 * h)
        np.testing.assert_allclose(analytic, numeric, atol=1e-5, err_msg=f"d(ddq)/d{name}")


def test_results_are_new_arrays_and_inputs_are_not_copied_needlessly(iiwa, point):
    q, v, a = point
    data = iiwa.create_data()
    first = ffmpc.aba(iiwa, data, q, v, a)
    kept = first.copy()
    ffmpc.aba(iiwa, data, q, v, 2 * a)
    np.testing.assert_array_equal(first, kept)  # the next call did not overwrite it
    # Data's fields are read-only views of the workspace.
    assert not data.ddq.flags.writeable
    np.testing.assert_array_equal(data.ddq, ffmpc.aba(iiwa, data, q, v, 2 * a))
    # Lists and integer arrays are converted.
    np.testing.assert_allclose(ffmpc.aba(iiwa, data, list(q), list(v), list(a)), kept, atol=0)
    ints = np.zeros(iiwa.nv, dtype=int)
    assert ffmpc.aba(iiwa, data, ints, ints, ints).shape == (iiwa.nv,)


@pytest.mark.parametrize("bad, message", [
    (np.zeros(3), "q: expected 6 floats (shape (6,)), got shape (3,)"),
    (np.zeros((6, 1)), "q: expected 6 floats (shape (6,)), got shape (6, 1)"),
    ("abc", "q: expected 6 floats, got <class 'str'>"),
    (None, "q: expected 6 floats, got <class 'NoneType'>"),
    ([1, "x", 3, 4, 5, 6], "q: expected 6 floats, got <class 'list'>"),
])
def test_a_wrong_argument_raises_value_error_naming_it(iiwa, bad, message):
    data = iiwa.create_data()
    zeros = np.zeros(iiwa.nv)
    with pytest.raises(ValueError) as error:
        ffmpc.aba(iiwa, data, bad, zeros, zeros)
    assert str(error.value) == message


def test_a_wrong_velocity_or_frame_or_data_raises(iiwa):
    data = iiwa.create_data()
    zeros = np.zeros(iiwa.nv)
    with pytest.raises(ValueError, match=r"^v: expected 6 floats \(shape \(6,\)\), got shape \(7,\)"):
        ffmpc.rnea(iiwa, data, zeros, np.zeros(7), zeros)
    with pytest.raises(ffmpc.Error, match="'contakt'"):
        ffmpc.update_frame_placement(iiwa, data, "contakt")
    with pytest.raises(ValueError, match=r"frame: index 999 out of range \[0, 21\)"):
        ffmpc.frame_velocity(iiwa, data, 999)
    full = ffmpc.Model.from_urdf(str(IIWA))
    with pytest.raises(ValueError, match="data: made for another model"):
        ffmpc.aba(full, data, np.zeros(7), np.zeros(7), np.zeros(7))


def test_a_broken_urdf_raises_naming_the_file(tmp_path, iiwa):
    with pytest.raises(ffmpc.Error, match="cannot open URDF file '/nonexistent.urdf'"):
        ffmpc.Model.from_urdf("/nonexistent.urdf")
    broken = tmp_path / "broken.urdf"
    broken.write_text('<robot name="x">\n  <link name="a">\n</robot>\n')
    with pytest.raises(ffmpc.Error, match="broken.urdf"):
        ffmpc.Model.from_urdf(str(broken))
    with pytest.raises(ffmpc.Error, match="A8"):
        ffmpc.Model.from_urdf(str(IIWA), lock={"A8": 0.0})
    assert issubclass(ffmpc.Error, ValueError)


def test_the_model(iiwa):
    assert (iiwa.nq, iiwa.nv) == (6, 6)
    assert iiwa.joint_names == ["A1", "A2", "A3", "A4", "A5", "A6"]
    assert "contact" in iiwa.frame_names
    assert iiwa.effort_limit.shape == (6,)
    assert ffmpc.__version__.count(".") == 2
