#!/usr/bin/python3
"""Figures of one `ffmpc study` result folder, in the manner of the reference's study figures.

    plot_study.py DIR

reads DIR/study.json and writes
    DIR/force_error_vs_tilt.png     E_lambda against the table tilt, one line per table row
    DIR/position_error_vs_tilt.png  E_P against the table tilt, one line per table row
and, for every key of [study.sweep] whose values are numbers,
    DIR/E_P_mm_vs_<key>.png, DIR/E_lambda_N_vs_<key>.png   the metric against the swept key,
                                    one series per variant (mean ± std over its runs there)
one panel per PID setting the study ran; lines are means over runs, dots the individual runs.
Exit codes: 0 ok, 1 a file could not be read or written, 2 bad arguments, 3 matplotlib is missing.
"""
import json
import os
import sys

import plotting

METRICS = [("E_lambda_N", "E_λ (N)"), ("E_P_mm", "E_P (mm)")]


def mean_std(values):
    m = sum(values) / len(values)
    return m, (sum((v - m) ** 2 for v in values) / len(values)) ** 0.5


def save(plt, fig, out, written):
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    plt.close(fig)
    written.append(out)


def panels(plt, settings):
    fig, axes = plt.subplots(1, len(settings), figsize=(5.5 * len(settings), 4.2), squeeze=False)
    return fig, list(zip(axes[0], settings))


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
    rows = [row["name"] for row in study.get("rows", [])]
    rows += [r["row"] for r in runs if r["row"] not in rows]
    variants = []
    for r in runs:
        if r["variant"] not in variants:
            variants.append(r["variant"])
    settings = [pid for pid in (True, False) if any(r["pid"] == pid for r in runs)]
    title = {True: "with the torque PID", False: "without the torque PID"}
    written = []
    try:
        for (key, label), filename in zip(METRICS, ["force_error_vs_tilt.png",
                                                    "position_error_vs_tilt.png"]):
            fig, axes = panels(plt, settings)
            for ax, pid in axes:
                for row in rows:
                    mine = [r for r in runs if r["row"] == row and r["pid"] == pid]
                    if not mine:
                        continue
                    tilts = sorted({r["tilt_deg"] for r in mine})
                    means = [mean_std([r[key] for r in mine if r["tilt_deg"] == t])[0]
                             for t in tilts]
                    line, = ax.plot(tilts, means, "o-", label=row)
                    ax.scatter([r["tilt_deg"] for r in mine], [r[key] for r in mine], s=10,
                               alpha=0.3, color=line.get_color())
                ax.set_title(title[pid])
                ax.set_xlabel("table tilt (deg)")
                ax.set_ylabel(label)
                ax.grid(True, alpha=0.3)
                ax.legend(fontsize="small")
            save(plt, fig, os.path.join(directory, filename), written)
        swept = sorted({k for r in runs for k in r.get("sweep", {})})
        for sweep_key in swept:
            if not all(isinstance(r["sweep"].get(sweep_key), (int, float)) for r in runs
                       if sweep_key in r["sweep"]):
                continue  # arrays and strings have no axis
            for key, label in METRICS:
                fig, axes = panels(plt, settings)
                for ax, pid in axes:
                    for variant in variants:
                        mine = [r for r in runs if r["variant"] == variant and r["pid"] == pid
                                and sweep_key in r["sweep"]]
                        if not mine:
                            continue
                        xs = sorted({r["sweep"][sweep_key] for r in mine})
                        stats = [mean_std([r[key] for r in mine if r["sweep"][sweep_key] == x])
                                 for x in xs]
                        ax.errorbar(xs, [m for m, _ in stats], yerr=[s for _, s in stats],
                                    fmt="o-", capsize=3, label=variant)
                    ax.set_title(title[pid])
                    ax.set_xlabel(sweep_key)
                    ax.set_ylabel(label)
                    ax.grid(True, alpha=0.3)
                    ax.legend(fontsize="small")
                name = f"{key}_vs_{sweep_key.replace('/', '_')}.png"
                save(plt, fig, os.path.join(directory, name), written)
    except OSError as e:
        print(f"plot_study.py: {e}", file=sys.stderr)
        return 1
    for out in written:
        print(out)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
