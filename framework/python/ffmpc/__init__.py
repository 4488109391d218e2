"""ffmpc: force-feedback model-predictive control of torque-controlled robots in contact.

The multibody algorithms as in C++ (Model, Data, rnea, aba, ... on NumPy arrays), experiments run
as the `ffmpc` command runs them (run, study, check, load_run, load_study), the OCP of a config and
the solvers on their own (Problem, Solver), and contact models written in Python (ContactModel,
register_contact_model, check_derivatives); docs/python.md.
"""
from ._ffmpc import *  # noqa: F401,F403  (the extension's public names)
from ._ffmpc import Error, __version__  # noqa: F401
from .experiment import Run, Study, check, load_run, load_study, run, study  # noqa: F401
from .models import (ContactModel, Cost, check_derivatives, register_contact_model,  # noqa: F401
                     register_cost)
from .ocp import Problem, Solver  # noqa: F401
