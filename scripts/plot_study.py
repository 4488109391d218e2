#!/usr/bin/python3
"""Figures of one `ffmpc study` result folder, in the manner of the reference's study figures.

    plot_study.py DIR

reads DIR/study.json and writes
    DIR/force_error_vs_tilt.png     E_lambda against the table tilt, per controller
    DIR/position_error_vs_tilt.png  E_P against the table tilt, per controller
one panel with and one without the low-level torque PID; lines are the mean over seeds per tilt,
dots the individual runs. Exit codes: 0 ok, 1 a file could not be read or written, 2 bad
arguments, 3 matplotlib is missing.
"""
import json
import os
import sys

import plotting

ORDER = ["classical", "torque_feedback", "force_feedback"]
COLORS = {"classical": "tab:blue", "torque_feedback": "tab:green", "force_feedback": "tab:red"}


def main(argv):
    directory = plotting.result_folder(argv, "plot_study.py")
    if directory is None:
        return 2
    try:
        plt = plotting.pyplot()
    except ImportError as e:
        print(f"plot_study.py: {e}", file=sys.stderr)
        return 3
    path = os.path.join(directory, "study.json")
    try:
        with open(path) as f:
            study = json.load(f)
    except (OSError, ValueError) as e:
        print(f"plot_study.py: {path}: {e}", file=sys.stderr)
        return 1
    runs = [r for r in study["runs"] if r["ok"]]
    names = [f for f in ORDER if any(r["formulation"] == f for r in runs)]
    names += sorted({r["formulation"] for r in runs} - set(names))
    written = []
    for key, label, filename in [("E_lambda_N", "E_λ (N)", "force_error_vs_tilt.png"),
                                 ("E_P_mm", "E_P (mm)", "position_error_vs_tilt.png")]:
        fig, axes = plt.subplots(1, 2, figsize=(11, 4.2), sharey=False)
        for ax, pid in zip(axes, [True, False]):
            for f in names:
                mine = [r for r in runs if r["formulation"] == f and r["pid"] == pid]
                if not mine:
                    continue
                color = COLORS.get(f)
                tilts = sorted({r["tilt_deg"] for r in mine})
                means = [sum(r[key] for r in mine if r["tilt_deg"] == t) /
                         sum(1 for r in mine if r["tilt_deg"] == t) for t in tilts]
                ax.scatter([r["tilt_deg"] for r in mine], [r[key] for r in mine], s=10,
                           alpha=0.3, color=color)
                ax.plot(tilts, means, "o-", color=color, label=f)
            ax.set_title("with the torque PID" if pid else "without the torque PID")
            ax.set_xlabel("table tilt (deg)")
            ax.set_ylabel(label)
            ax.grid(True, alpha=0.3)
            ax.legend()
        fig.tight_layout()
        out = os.path.join(directory, filename)
        try:
            fig.savefig(out, dpi=120)
        except OSError as e:
            print(f"plot_study.py: {out}: {e}", file=sys.stderr)
            return 1
        plt.close(fig)
        written.append(out)
    for out in written:
        print(out)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
