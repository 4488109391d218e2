#!/usr/bin/python3
"""Old against new bench_formulations, MpcLoop/<formulation> solve_cpu_us, alternated pairs.

  mpc_loop_pairs.py OLD_BINARY NEW_BINARY PAIRS     (docs/performance.md)
The order alternates from pair to pair; prints each formulation's medians and the median of the
pairs' ratios new/old.
"""
import re, subprocess, statistics, sys
old, new, n = sys.argv[1], sys.argv[2], int(sys.argv[3])
names = ["classical", "torque_feedback", "force_feedback"]
res = {k: {"old": [], "new": []} for k in names}
for i in range(n):
    for tag, binary in (("old", old), ("new", new)) if i % 2 == 0 else (("new", new), ("old", old)):
        out = subprocess.run([binary, "--benchmark_filter=^MpcLoop/[a-z_]+/iterations"], capture_output=True, text=True).stdout
        for line in out.splitlines():
            m = re.match(r"MpcLoop/(\w+)/iterations:1 .*solve_cpu_us=([0-9.]+)", line)
            if m and m.group(1) in res:
                res[m.group(1)][tag].append(float(m.group(2)))
for k in names:
    o, w = res[k]["old"], res[k]["new"]
    ratios = [b / a for a, b in zip(o, w)]
    print(f"{k}: old median {statistics.median(o):.2f} us, new median {statistics.median(w):.2f} us, median of pair ratios new/old {statistics.median(ratios):.3f} (pairs {len(ratios)}, range {min(ratios):.3f}-{max(ratios):.3f})")
