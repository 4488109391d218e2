"""ffmpc: force-feedback model-predictive control of torque-controlled robots in contact.

The multibody algorithms as in C++ (Model, Data, rnea, aba, ... on NumPy arrays), and experiments
run as the `ffmpc` command runs them (run, check, load_run); docs/python.md.
"""
from ._ffmpc import *  # noqa: F401,F403  (the extension's public names)
from ._ffmpc import Error, __version__  # noqa: F401
from .experiment import Run, check, load_run, run  # noqa: F401
