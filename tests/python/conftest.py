"""Shared fixtures of the Python package's tests (run by CTest with PYTHONPATH=build/python)."""
import os
import pathlib

import numpy as np
import pytest

import ffmpc

SOURCE = pathlib.Path(os.environ.get("FFMPC_SOURCE_DIR", pathlib.Path(__file__).parents[2]))
BUILD = pathlib.Path(os.environ.get("FFMPC_BUILD_DIR", SOURCE / "build"))
IIWA = SOURCE / "robots" / "iiwa14_ft_shell.urdf"


@pytest.fixture(scope="session")
def iiwa():
    """The iiwa of robots/ with A7 locked, as the shipped configs use it."""
    return ffmpc.Model.from_urdf(str(IIWA), lock={"A7": 0.0})


def assert_same_run(ran, builtin):
    """`ran` completed as `builtin` did: the same mean iterations, every log.csv column to 1e-9."""
    assert ran.summary["completed"]
    assert ran.summary["solver"]["mean_iterations"] == builtin.summary["solver"]["mean_iterations"]
    for name in builtin.log.dtype.names:
        np.testing.assert_allclose(ran.log[name], builtin.log[name], rtol=1e-9, atol=1e-9,
                                   err_msg=name)
