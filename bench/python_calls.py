#!/usr/bin/python3
"""The price of a call from Python (docs/performance.md, "Python"): ffmpc.aba on the 7-DoF iiwa
from Python against the same machine's C++ call (bench_multibody BM_ABA/7, run between the Python
rounds) and a no-op pybind11 call, CPU time, medians over the rounds; and the price of a contact
model and of a cost term written in Python: a 3 s polishing run with the built-in linear model
(contact_force term) and with the same law (term) in Python, with its calc_diff, the CPU
difference divided by the Python calls made.

    PYTHONPATH=build/python /usr/bin/python3 bench/python_calls.py --build build [--rounds 5]
"""
import argparse
import json
import pathlib
import statistics
import subprocess
import tempfile
import time
import tomllib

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


class Linear(ffmpc.ContactModel):
    """The built-in linear model's law (eq. 18) in Python, with its derivatives; counts calls."""
    parameters = {"stiffness": [1000.0], "damping": [100.0]}
    calls = 0

    def __init__(self, stiffness, damping):
        self.K = np.broadcast_to(np.asarray(stiffness, float), 3).copy()
        self.B = np.broadcast_to(np.asarray(damping, float), 3).copy()

    def calc(self, deflection, velocity, acceleration, force):
        Linear.calls += 1
        return -(self.B * acceleration) - self.K * velocity

    def calc_diff(self, deflection, velocity, acceleration, force):
        Linear.calls += 1
        zero = np.zeros((3, 3))
        return zero, np.diag(-self.K), np.diag(-self.B), zero


class ContactForce(ffmpc.Cost):
    """The built-in contact_force term (r = λ - λ̄, eq. 25.6) in Python, with its derivatives;
    counts calls."""
    signals = ("lambda",)
    parameters = {"reference": []}
    calls = 0

    def __init__(self, reference):
        self.reference = np.asarray(reference, float)

    def shape(self, dims, q0):
        n = dims["lambda"]
        self.eye = np.eye(n)
        return n, self.reference if len(self.reference) else np.zeros(n)

    def calc(self, signals, reference):
        ContactForce.calls += 1
        return signals["lambda"] - reference

    def calc_diff(self, signals, reference):
        ContactForce.calls += 1
        return {"lambda": self.eye}


def python_call_us(rounds, counter, builtin, python):
    """CPU µs per call of a Python model or term: a 3 s run with `builtin` overrides against one
    with `python` overrides, the difference over the Python calls counted on `counter`."""
    extra = []
    calls = 0
    with tempfile.TemporaryDirectory() as tmp:
        for r in range(rounds):
            cpu = {}
            for label, overrides in (("builtin", builtin), ("python", python)):
                counter.calls = 0
                start = time.process_time()
                ffmpc.run("polishing_force_feedback", out=f"{tmp}/{label}{r}",
                          set={"plant.duration": 3.0, **overrides})
                cpu[label] = time.process_time() - start
            calls = counter.calls
            extra.append((cpu["python"] - cpu["builtin"]) / calls * 1e6)
    return statistics.median(extra), calls


def force_term_type_key():
    with (SOURCE / "configs" / "polishing_force_feedback.toml").open("rb") as f:
        names = [c["name"] for c in tomllib.load(f)["cost"]]
    return f"cost.{names.index('force')}.type"


def plan_overhead(rounds):
    """The warm-started MPC solve from Python: ffmpc.Controller of the force-feedback polishing
    config fed the plant states of a 3 s run (every 2 kHz sample observed, a plan every 4th, as
    the closed loop does), wall time of each plan() call from Python against the C++
    Controller::plan call inside it (time_plan: the binding's price) and against the solver's own
    time_total of that solve (the controller's work around the solve included), over the contact
    phase (t >= 2 s)."""
    ratios, call_ratios, py_us, call_us, cpp_us = [], [], [], [], []
    with tempfile.TemporaryDirectory() as tmp:
        log = ffmpc.run("polishing_force_feedback", out=f"{tmp}/r",
                        set={"plant.duration": 3.0}).log
        nv = sum(1 for n in log.dtype.names if n.startswith("v_"))
        rows = [(np.array([r[f"q_{i}"] for i in range(nv)]), np.array([r[f"v_{i}"] for i in range(nv)]),
                 np.array([r[f"tau_meas_{i}"] for i in range(nv)]),
                 np.array([0.0, 0.0, r["lambda_meas_z"]]), r["t"]) for r in log]
        for _ in range(rounds):
            controller = ffmpc.Controller.from_config("polishing_force_feedback")
            controller.start(*rows[0][:4])
            python, call, inside = 0.0, 0.0, 0.0
            for k, (q, v, tau, force, t) in enumerate(rows):
                controller.observe(q, v, tau, force)
                if k % 4 == 3:
                    start = time.perf_counter()
                    report = controller.plan(t)
                    elapsed = time.perf_counter() - start
                    if t >= 2.0:
                        python += elapsed
                        call += report["time_plan"]
                        inside += report["time_total"]
            ratios.append(python / inside)
            call_ratios.append(python / call)
            n = sum(1 for r in rows[3::4] if r[4] >= 2.0)
            py_us.append(python / n * 1e6)
            call_us.append(call / n * 1e6)
            cpp_us.append(inside / n * 1e6)
    return (statistics.median(py_us), statistics.median(call_us), statistics.median(cpp_us),
            statistics.median(call_ratios), statistics.median(ratios))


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
    ffmpc.register_contact_model("bench_py_linear", Linear)
    model_us, calls = python_call_us(args.rounds, Linear, {"controller.contact.model": "linear"},
                                     {"controller.contact.model": "bench_py_linear"})
    ffmpc.register_cost("bench_py_force", ContactForce)
    cost_us, cost_calls = python_call_us(args.rounds, ContactForce, {},
                                         {force_term_type_key(): "bench_py_force"})
    plan_py, plan_call, plan_cpp, call_ratio, plan_ratio = plan_overhead(args.rounds)
    print(f"ffmpc.aba from Python, 7 DoF   {python:7.3f} us  ({python / cpp:.2f}x the C++ call)")
    print(f"aba from C++ (BM_ABA/7)        {cpp:7.3f} us")
    print(f"no-op pybind11 call            {noop:7.3f} us")
    print(f"Controller.plan() from Python  {plan_py:7.1f} us wall, the C++ Controller::plan call "
          f"inside it {plan_call:.1f} us ({call_ratio:.3f}x), the solve inside that {plan_cpp:.1f} us "
          f"({plan_ratio:.3f}x)")
    print(f"a Python contact model, per call (calc or calc_diff, {calls} calls per 3 s run) "
          f"{model_us:7.3f} us")
    print(f"a Python cost term, per call (calc or calc_diff, {cost_calls} calls per 3 s run) "
          f"{cost_us:7.3f} us")


if __name__ == "__main__":
    main()
