#!/usr/bin/python3
"""Figures of one `ffmpc run` result folder, in the manner of the paper's Fig. 6-8.

    plot_run.py DIR

reads DIR/log.csv (one row per plant cycle) and DIR/timing.csv (one row per plan) and writes
    DIR/force.png           normal contact force (true, filtered like the metrics) vs reference
    DIR/position_error.png  contact-frame position error along x and y, and the path in the plane
    DIR/solver.png          SQP iterations, KKT residual and wall-clock solve time per plan
Exit codes: 0 ok, 1 a file could not be read or written, 2 bad arguments, 3 matplotlib is missing.
"""
import csv
import os
import sys

import plotting


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    if not rows:
        raise ValueError(f"{path}: empty file")
    header, data = rows[0], rows[1:]
    columns = {name: [] for name in header}
    for line_number, row in enumerate(data, start=2):
        if len(row) != len(header):
            raise ValueError(f"{path}:{line_number}: {len(row)} fields, the header has {len(header)}")
        for name, value in zip(header, row):
            columns[name].append(float(value))
    return columns


def moving_average(values, window=20):
    """The metrics' causal moving average (fewer samples at the start)."""
    out, total = [], 0.0
    for i, x in enumerate(values):
        total += x
        if i >= window:
            total -= values[i - window]
        out.append(total / min(i + 1, window))
    return out


def push_windows(log):
    """The (start, end) times of the cycles with an external push ([[plant.disturbance]])."""
    names = [f"push_{kind}_{axis}" for kind in ("force", "torque") for axis in "xyz"]
    if not all(name in log for name in names):
        return []
    windows, start = [], None
    for i, t in enumerate(log["t"]):
        pushed = any(log[name][i] != 0.0 for name in names)
        if pushed and start is None:
            start = t
        if not pushed and start is not None:
            windows.append((start, t))
            start = None
    if start is not None:
        windows.append((start, log["t"][-1]))
    return windows


def shade_pushes(ax, windows):
    for i, (start, end) in enumerate(windows):
        ax.axvspan(start, end, color="C3", alpha=0.15, lw=0,
                   label="external push" if i == 0 else None)


def main(argv):
    directory = plotting.result_folder(argv, "plot_run.py")
    if directory is None:
        return 2
    try:
        plt = plotting.pyplot()
    except ImportError as e:
        print(f"error: matplotlib is not available to {sys.executable} ({e}); "
              "install it with `apt-get install python3-matplotlib`", file=sys.stderr)
        return 3
    try:
        log = read_csv(os.path.join(directory, "log.csv"))
        timing_path = os.path.join(directory, "timing.csv")
        timing = read_csv(timing_path) if os.path.exists(timing_path) else None
    except (OSError, ValueError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 1

    t = log["t"]
    outputs = []
    pushes = push_windows(log)

    fig, ax = plt.subplots(figsize=(8, 3.5))
    ax.plot(t, log["lambda_meas_z"], color="0.75", lw=0.5, label="measured (noisy)")
    ax.plot(t, moving_average(log["lambda_true_z"]), color="C0", lw=1.0,
            label="true (20-sample moving average)")
    ax.plot(t, log["lambda_ref_z"], "k--", lw=1.0, label="reference")
    shade_pushes(ax, pushes)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("normal force (N)")
    ax.grid(alpha=0.3)
    ax.legend(loc="lower right", fontsize=8)
    fig.tight_layout()
    outputs.append(os.path.join(directory, "force.png"))
    fig.savefig(outputs[-1], dpi=150)
    plt.close(fig)

    fig, (ax, ax_xy) = plt.subplots(1, 2, figsize=(11, 3.8),
                                    gridspec_kw={"width_ratios": [2.2, 1]})
    for axis, color in (("x", "C0"), ("y", "C1")):
        err = [1e3 * (p - r) for p, r in
               zip(moving_average(log[f"p_{axis}"]), log[f"pref_{axis}"])]
        ax.plot(t, err, color=color, lw=1.0, label=f"{axis}")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("position error p - p_ref (mm)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    ax_xy.plot(log["pref_x"], log["pref_y"], "k--", lw=1.0, label="reference")
    ax_xy.plot(log["p_x"], log["p_y"], color="C0", lw=0.8, label="contact frame")
    ax_xy.set_xlabel("x (m)")
    ax_xy.set_ylabel("y (m)")
    ax_xy.set_aspect("equal", adjustable="datalim")
    ax_xy.grid(alpha=0.3)
    ax_xy.legend(fontsize=8)
    fig.tight_layout()
    outputs.append(os.path.join(directory, "position_error.png"))
    fig.savefig(outputs[-1], dpi=150)
    plt.close(fig)

    source = timing if timing is not None and timing["t"] else None
    fig, axes = plt.subplots(3, 1, figsize=(8, 6), sharex=True)
    if source is not None:
        axes[0].step(source["t"], source["sqp_iterations"], where="post", lw=0.8)
        axes[1].semilogy(source["t"], [max(k, 1e-12) for k in source["kkt"]], lw=0.8)
        axes[2].plot(source["t"], source["solve_ms"], lw=0.6)
    else:
        axes[0].step(t, log["sqp_iterations"], where="post", lw=0.8)
        axes[1].semilogy(t, [max(k, 1e-12) for k in log["kkt"]], lw=0.8)
        axes[2].text(0.5, 0.5, "no timing.csv", transform=axes[2].transAxes, ha="center")
    axes[0].set_ylabel("SQP iterations")
    axes[1].set_ylabel("KKT residual")
    axes[2].set_ylabel("solve time (ms)")
    axes[2].set_xlabel("t (s)")
    for a in axes:
        a.grid(alpha=0.3)
    fig.tight_layout()
    outputs.append(os.path.join(directory, "solver.png"))
    fig.savefig(outputs[-1], dpi=150)
    plt.close(fig)

    for path in outputs:
        print(path)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
