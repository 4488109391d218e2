#!/usr/bin/python3
"""Old against new `ffmpc study` on the 42-run sample, alternated pairs (docs/performance.md).

  bench/study/study_pairs.py [--pairs P] [--cpu C] OLD_BUILD NEW_BUILD
  e.g. bench/study/study_pairs.py --pairs 3 ../old/build build

Each pair runs `ffmpc study configs/study.toml --set study.seeds=[19] --set study.threads=1`
(one seed, all tilts, both PID settings, three formulations) with each build's ffmpc, pinned to
one CPU, the order alternating from pair to pair. A figure is the study's CPU seconds (the child's
user + system) per run. Prints each pair, the medians and the median of the pairs' ratios
new/old, and whether the two builds' tables.md are equal (they must be, to the printed digit).
Run from the source tree (configs/study.toml).
"""
import argparse
import os
import resource
import statistics
import subprocess
import sys
import tempfile

RUNS = 42


def study(build, cpu, out):
    """CPU seconds per run and the text of tables.md of one study with `build`'s ffmpc."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    subprocess.run(["taskset", "-c", str(cpu), os.path.join(build, "bin", "ffmpc"), "study",
                    "configs/study.toml", "--out", out, "--progress", "none", "--set",
                    "study.seeds=[19]", "--set", "study.threads=1"],
                   capture_output=True, check=True)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu_s = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    with open(os.path.join(out, "tables.md"), encoding="utf-8") as f:
        return cpu_s / RUNS, f.read()


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("old")
    parser.add_argument("new")
    parser.add_argument("--pairs", type=int, default=3)
    parser.add_argument("--cpu", type=int, default=1)
    args = parser.parse_args()
    cpu = {"old": [], "new": []}
    tables = {}
    with tempfile.TemporaryDirectory() as tmp:
        for i in range(args.pairs):
            order = ("old", "new") if i % 2 == 0 else ("new", "old")
            for tag in order:
                seconds, text = study(getattr(args, tag), args.cpu, os.path.join(tmp, f"{tag}{i}"))
                cpu[tag].append(seconds)
                tables.setdefault(tag, text)
            print(f"pair {i + 1}: old {cpu['old'][-1]:.3f} s, new {cpu['new'][-1]:.3f} s per run, "
                  f"new/old {cpu['new'][-1] / cpu['old'][-1]:.3f}", flush=True)
    ratios = [n / o for o, n in zip(cpu["old"], cpu["new"])]
    print(f"old median {statistics.median(cpu['old']):.3f} s, new median "
          f"{statistics.median(cpu['new']):.3f} s per run; median of the pairs' ratios new/old "
          f"{statistics.median(ratios):.3f} (range {min(ratios):.3f}-{max(ratios):.3f})")
    same = tables["old"] == tables["new"]
    print("tables.md: " + ("equal" if same else "DIFFERENT"))
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
