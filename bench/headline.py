#!/usr/bin/python3
"""docs/performance.md's headline table: the same benchmarks from two or more builds, alternated.

  bench/headline.py [--rounds R] [--cpu C] [--rows REGEX] [--no-study] [--no-transport]
                    LABEL=BUILD_DIR ...
  e.g. bench/headline.py --rounds 3 native=build-native x86-64-v3=build-v3
       bench/headline.py --rows Bullet --no-transport native=build-native x86-64-v3=build-v3

Each round runs every benchmark of the table once per build, the builds' order alternating from
round to round, pinned to one CPU (taskset -c C). A figure is the median over the rounds of the
benchmark's CPU time (or of the named counter), and each is also given as a multiple of the same
build's BM_ABADerivatives/7 in the same rounds. --rows keeps the rows whose label matches REGEX (and
∂ABA, which the ratios need). Prints the Markdown table, then the raw medians as
JSON on stderr. The study row times `ffmpc study configs/study.toml` on one seed (42 runs, one
thread) by the children's CPU seconds; the DDS rows are the native build's only (the ISA does not
enter a round trip). CYCLONEDDS_URI must pin Cyclone to loopback (configs/cyclonedds/loopback.xml).
"""
import argparse
import json
import os
import re
import resource
import statistics
import subprocess
import sys
import tempfile

# (row label, bench binary, benchmark name, counter or None for CPU time, scale of the figure)
ROWS = [
    ("RNEA, 7 DoF", "multibody", "BM_RNEA/7", None),
    ("ABA, 7 DoF", "multibody", "BM_ABA/7", None),
    ("RNEA derivatives, 7 DoF", "multibody", "BM_RNEADerivatives/7", None),
    ("**ABA derivatives, 7 DoF** (∂ABA)", "multibody", "BM_ABADerivatives/7", None),
    ("Riccati step (12, 6), dynamic / fixed", "solver", "BM_RiccatiStep/[01]/12/6", None),
    ("Riccati step (13, 6), dynamic / fixed", "solver", "BM_RiccatiStep/[01]/13/6", None),
    ("Riccati step (15, 6), dynamic / fixed", "solver", "BM_RiccatiStep/[01]/15/6", None),
    ("Riccati step (18, 6), dynamic / fixed", "solver", "BM_RiccatiStep/[01]/18/6", None),
    ("Riccati step (14, 7), dynamic / fixed", "solver", "BM_RiccatiStep/[01]/14/7", None),
    ("Riccati step (15, 7), dynamic / fixed", "solver", "BM_RiccatiStep/[01]/15/7", None),
    ("Riccati step (17, 7), dynamic / fixed", "solver", "BM_RiccatiStep/[01]/17/7", None),
    ("Riccati step (21, 7), dynamic / fixed", "solver", "BM_RiccatiStep/[01]/21/7", None),
    ("SQP iteration per node, N = 5", "solver", "BM_SqpIteration/5", "per_node"),
    ("SQP iteration per node, N = 100", "solver", "BM_SqpIteration/100", "per_node"),
    ("SQP iteration per node, N = 200", "solver", "BM_SqpIteration/200", "per_node"),
    ("workspace per node (KiB, not µs), reach", "solver", "BM_SqpIteration/5", "node_bytes"),
    ("MPC solve, classical", "formulations", "MpcLoop/classical/iterations:1", "solve_cpu_us"),
    ("MPC solve, torque_feedback", "formulations", "MpcLoop/torque_feedback/iterations:1",
     "solve_cpu_us"),
    ("**MPC solve, force_feedback**", "formulations", "MpcLoop/force_feedback/iterations:1",
     "solve_cpu_us"),
    ("MPC solve, force_feedback, numerical contact derivatives", "formulations",
     "MpcLoop/force_feedback/numerical/iterations:1", "solve_cpu_us"),
    ("MPC solve + plans.bin record, classical", "formulations",
     "MpcLoop/classical/plans/iterations:1", "solve_cpu_us"),
    ("MPC solve + plans.bin record, torque_feedback", "formulations",
     "MpcLoop/torque_feedback/plans/iterations:1", "solve_cpu_us"),
    ("MPC solve + plans.bin record, force_feedback", "formulations",
     "MpcLoop/force_feedback/plans/iterations:1", "solve_cpu_us"),
    ("workspace per node (KiB, not µs), classical", "formulations",
     "Workspace/classical/iterations:1", "node_bytes"),
    ("workspace per node (KiB, not µs), torque_feedback", "formulations",
     "Workspace/torque_feedback/iterations:1", "node_bytes"),
    ("workspace per node (KiB, not µs), force_feedback", "formulations",
     "Workspace/force_feedback/iterations:1", "node_bytes"),
    ("Bullet plant cycle", "plant", "BM_BulletStep/0", None),
    ("Bullet plant cycle behind the imperfections", "plant", "BM_ImperfectBulletStep", None),
    ("Bullet plant construction (once per run)", "plant", "BM_BulletPlantCreate", None),
]
ABA = "BM_ABADerivatives/7"
TRANSPORT = [
    ("DDS round trip, lockstep, defaults (median / p99)", "BM_RoundTrip2kHz/0/iterations:1"),
    ("DDS round trip, lockstep, both on one CPU (median / p99)", "BM_RoundTripPinned/0/iterations:1"),
    ("DDS round trip, lockstep, DDS Security on (median / p99)",
     "BM_RoundTripSecurity/0/1/iterations:1"),
    ("raw UDP floor (median / p99)", "BM_Floor2kHz/0/iterations:1"),
]
TIME_UNIT = {"ns": 1e-3, "us": 1.0, "ms": 1e3, "s": 1e6}


def run_bench(build, binary, pattern, cpu):
    exe = os.path.join(build, "bench", "bench_" + binary)
    pin = [] if cpu is None else ["taskset", "-c", str(cpu)]
    out = subprocess.run(pin + [exe, f"--benchmark_filter=^{pattern}$",
                          "--benchmark_format=json"], capture_output=True, text=True, check=True)
    return json.loads(out.stdout)["benchmarks"]


def figure(entry, counter, name):
    if counter == "node_bytes":
        return entry[counter] / 1024.0
    if counter == "per_node":
        return entry["cpu_time"] * TIME_UNIT[entry["time_unit"]] / int(name.rsplit("/", 1)[1])
    if counter:
        return entry[counter]
    return entry["cpu_time"] * TIME_UNIT[entry["time_unit"]]


def study_cpu_seconds(build, cpu):
    """CPU seconds per run of the 42-run sample (one seed, all tilts, both PID settings, three
    controllers), the children's user + system time."""
    exe = os.path.join(build, "bin", "ffmpc")
    with tempfile.TemporaryDirectory() as out:
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        subprocess.run(["taskset", "-c", str(cpu), exe, "study", "configs/study.toml", "--out",
                        os.path.join(out, "study"), "--set", "study.seeds=[19]", "--set",
                        "study.threads=1"],
                       capture_output=True, check=True)
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu_s = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return cpu_s / 42.0


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("builds", nargs="+", help="LABEL=BUILD_DIR")
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--cpu", type=int, default=1)
    parser.add_argument("--rows", default="", help="only the rows whose label matches (regex)")
    parser.add_argument("--no-study", action="store_true")
    parser.add_argument("--no-transport", action="store_true")
    args = parser.parse_args()
    builds = [b.split("=", 1) for b in args.builds]
    rows = [r for r in ROWS if r[2] == ABA or re.search(args.rows, r[0])]
    values = {label: {} for label, _ in builds}
    for r in range(args.rounds):
        order = builds if r % 2 == 0 else builds[::-1]
        for label, build in order:
            for _, binary, pattern, counter in rows:
                for entry in run_bench(build, binary, pattern, args.cpu):
                    name = entry["run_name"]
                    # A byte count is a second figure of a timed benchmark: its own key.
                    key = name + "#" + counter if counter == "node_bytes" else name
                    values[label].setdefault(key, []).append(figure(entry, counter, name))
            if not args.no_study and r < 2:
                values[label].setdefault("study", []).append(study_cpu_seconds(build, args.cpu))
        print(f"round {r + 1} of {args.rounds} done", file=sys.stderr)
    med = {label: {k: statistics.median(v) for k, v in vs.items()} for label, vs in values.items()}

    def cell(label, name, ratio=True):
        v = med[label][name]
        text = f"{v:.3g}" if v < 100 else f"{v:.0f}"
        if ratio:
            text += f" ({v / med[label][ABA]:.1f}×)"
        return text

    labels = [label for label, _ in builds]
    print("| CPU µs (× ∂ABA) | " + " | ".join(labels) + " | benchmark |")
    print("|---|" + "---|" * len(labels) + "---|")
    for row, binary, pattern, counter in rows:
        if "[01]" in pattern:
            dyn, fix = pattern.replace("[01]", "0"), pattern.replace("[01]", "1")
            cells = [f"{cell(l, dyn, False)} / {cell(l, fix, False)}" for l in labels]
        else:
            suffix = "#" + counter if counter == "node_bytes" else ""
            name = next(k for k in med[labels[0]]
                        if k.endswith(suffix) and re.fullmatch(pattern, k[:len(k) - len(suffix)]))
            cells = [cell(l, name, name != ABA and not suffix) for l in labels]
        print(f"| {row} | " + " | ".join(cells) + f" | `bench_{binary}` `{pattern}` |")
    if not args.no_study:
        cells = [f"{med[l]['study']:.2f} s" for l in labels]
        print("| study, CPU seconds per 10 s run (42-run sample) | " + " | ".join(cells) +
              " | `ffmpc study configs/study.toml --set study.seeds=[19]` |")
    if not args.no_transport:
        label, build = builds[0]
        for row, name in TRANSPORT:
            entries = run_bench(build, "transport", name, None)  # its own pinning
            if not entries:
                continue
            e = entries[0]
            cells = [f"{e['rtt_median_us']:.0f} / {e['rtt_p99_us']:.0f}"] + ["–"] * (len(labels) - 1)
            print(f"| {row} | " + " | ".join(cells) + f" | `bench_transport` `{name}` |")
    json.dump(med, sys.stderr, indent=1)


if __name__ == "__main__":
    main()
