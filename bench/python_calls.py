#!/usr/bin/python3
"""The price of a call from Python (docs/performance.md, "Python"): ffmpc.aba on the 7-DoF iiwa
from Python against the same machine's C++ call (bench_multibody BM_ABA/7, run between the Python
rounds) and a no-op pybind11 call, CPU time, medians over the rounds.

    PYTHONPATH=build/python /usr/bin/python3 bench/python_calls.py --build build [--rounds 5]
"""
import argparse
import json
import pathlib
import statistics
import subprocess
import time

import numpy as np

import ffmpc
from ffmpc import _ffmpc

SOURCE = pathlib.Path(__file__).resolve().parents[1]


def per_call_us(fn, calls):
    """CPU microseconds per call of fn(), the best of 5 batches of `calls` (Python's timeit way:
    the minimum is the call's cost, the rest is the machine's noise)."""
    best = float("inf")
    for _ in range(5):
        start = time.process_time()
        for _ in range(calls):
            fn()
        best = min(best, (time.process_time() - start) / calls)
    return best * 1e6


def cpp_aba_us(build):
    out = subprocess.run(
        [str(build / "bench" / "bench_multibody"), "--benchmark_filter=^BM_ABA/7$",
         "--benchmark_format=json", "--benchmark_min_time=0.3"],
        check=True, capture_output=True, text=True, cwd=SOURCE).stdout
    (row,) = json.loads(out)["benchmarks"]
    return row["cpu_time"] / 1e3 if row["time_unit"] == "ns" else row["cpu_time"]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--build", default="build", type=pathlib.Path)
    parser.add_argument("--rounds", default=5, type=int)
    parser.add_argument("--calls", default=20000, type=int)
    args = parser.parse_args()

    model = ffmpc.Model.from_urdf(str(SOURCE / "robots" / "iiwa14_ft_shell.urdf"))
    data = model.create_data()
    rng = np.random.default_rng(1)
    q, v, tau = (rng.uniform(-1, 1, model.nv) for _ in range(3))
    rows = {"python": [], "cpp": [], "noop": []}
    for _ in range(args.rounds):
        rows["python"].append(per_call_us(lambda: ffmpc.aba(model, data, q, v, tau), args.calls))
        rows["noop"].append(per_call_us(_ffmpc._noop, args.calls))
        rows["cpp"].append(cpp_aba_us(args.build))
    python, cpp, noop = (statistics.median(rows[k]) for k in ("python", "cpp", "noop"))
    print(f"ffmpc.aba from Python, 7 DoF   {python:7.3f} us  ({python / cpp:.2f}x the C++ call)")
    print(f"aba from C++ (BM_ABA/7)        {cpp:7.3f} us")
    print(f"no-op pybind11 call            {noop:7.3f} us")


if __name__ == "__main__":
    main()
