"""Shared fixtures of the Python package's tests (run by CTest with PYTHONPATH=build/python)."""
import os
import pathlib

import pytest

import ffmpc

SOURCE = pathlib.Path(os.environ.get("FFMPC_SOURCE_DIR", pathlib.Path(__file__).parents[2]))
BUILD = pathlib.Path(os.environ.get("FFMPC_BUILD_DIR", SOURCE / "build"))
IIWA = SOURCE / "robots" / "iiwa14_ft_shell.urdf"


@pytest.fixture(scope="session")
def iiwa():
    """The iiwa of robots/ with A7 locked, as the shipped configs use it."""
    return ffmpc.Model.from_urdf(str(IIWA), lock={"A7": 0.0})
