"""ffmpc: force-feedback model-predictive control of torque-controlled robots in contact.

The multibody algorithms as in C++ (Model, Data, rnea, aba, ... on NumPy arrays), experiments run
as the `ffmpc` command runs them (run, check, load_run), and contact models written in Python
(ContactModel, register_contact_model, check_derivatives); docs/python.md.
"""
from ._ffmpc import *  # noqa: F401,F403  (the extension's public names)
from ._ffmpc import Error, __version__  # noqa: F401
from .experiment import Run, check, load_run, run  # noqa: F401
from .models import ContactModel, check_derivatives, register_contact_model  # noqa: F401
