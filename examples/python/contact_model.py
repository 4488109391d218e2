#!/usr/bin/python3
"""A contact law prototyped in Python, no compiler: the hardening spring of
examples/hardening_spring (a Kelvin-Voigt model whose stiffness doubles at `hardening` metres of
deflection) as an ffmpc.ContactModel with its law only (differentiated numerically by ffmpc),
checked, then the force-feedback polishing experiment run with it to the end beside the built-in
linear model (docs/python.md, "Contact models in Python").

    PYTHONPATH=build/python /usr/bin/python3 examples/python/contact_model.py [--duration 10]
"""
import argparse

import numpy as np

import ffmpc


class HardeningSpring(ffmpc.ContactModel):
    """Per axis λ = -K (Δp + Δp³/(3d²)) - B ṗ, so λ̇ = -K (1 + Δp²/d²) ṗ - B p̈."""
    parameters = {"stiffness": [1000.0], "damping": [100.0], "hardening": 0.01}

    def __init__(self, stiffness, damping, hardening):
        self.K, self.B, self.d2 = stiffness[0], damping[0], hardening ** 2

    def calc(self, deflection, velocity, acceleration, force):
        return -self.K * (1.0 + deflection ** 2 / self.d2) * velocity - self.B * acceleration


parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--duration", type=float, default=None, help="seconds (default: the config's)")
parser.add_argument("--out", default="runs/python_contact_model")
args = parser.parse_args()

ffmpc.register_contact_model("py_hardening_spring", HardeningSpring)
passes, report, _ = ffmpc.check_derivatives(HardeningSpring)
print(report, end="")
assert passes

duration = {} if args.duration is None else {"plant.duration": args.duration}
for model in ("linear", "py_hardening_spring"):
    run = ffmpc.run("polishing_force_feedback", out=f"{args.out}/{model}",
                    set={**duration, "controller.contact.model": model,
                         "controller.contact.hardening": 0.005} if model != "linear"
                    else duration)
    s = run.summary
    print(f"{model:20s} completed {s['completed']}, t = {s['t_end_s']:.1f} s: "
          f"E_P {s['E_P_mm']:.3f} mm, E_lambda {s['E_lambda_N']:.3f} N, "
          f"{s['solver']['mean_iterations']:.2f} iterations per plan")
