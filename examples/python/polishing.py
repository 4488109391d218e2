#!/usr/bin/python3
"""The force-feedback polishing experiment from Python, a short run, and its force against the
reference (docs/python.md).

    PYTHONPATH=build/python /usr/bin/python3 examples/python/polishing.py [--out runs/py]
"""
import argparse

import numpy as np

import ffmpc

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--out", default="runs/python_polishing")
parser.add_argument("--duration", default=4.0, type=float)
args = parser.parse_args()

run = ffmpc.run("polishing_force_feedback", set={"plant.duration": args.duration}, out=args.out,
                progress=lambda t, duration: print(f"\r{t:5.2f} / {duration:.2f} s", end=""))
print()
s = run.summary
print(f"E_P {s['E_P_mm']:.3f} mm, E_lambda {s['E_lambda_N']:.3f} N, "
      f"{s['solver']['mean_iterations']:.2f} SQP iterations per plan")
log = run.log
pressing = log["t"] >= 2.0
error = log["lambda_meas_z"][pressing] - log["lambda_ref_z"][pressing]
print(f"after 2 s: force error {np.sqrt(np.mean(error ** 2)):.3f} N rms over {pressing.sum()} cycles")
