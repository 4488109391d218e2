#!/usr/bin/python3
"""The tables and figures of docs/results.md, generated from studies' output.

  scripts/results.py STUDY_DIR [--name NAME]
      extracts the study's runs (study.json and each run folder's summary.json, with the
      per-period and per-push errors) into docs/data/NAME.json (NAME: the study config's name)
  scripts/results.py --update [RESULTS_MD]
      rewrites every generated block of docs/results.md from docs/data, and its figure
  scripts/results.py --check [RESULTS_MD]
      exit 1 naming each generated block that differs from what docs/data gives (the test)

A generated block of docs/results.md is
  <!-- generated: DATA LAYOUT -->
  ...
  <!-- end generated -->
with DATA a file of docs/data without .json and LAYOUT one of LAYOUTS below. Paper numbers come
from docs/data/paper_hardware.toml (the robot experiments of section VII) and the digits of the
tables are never typed by hand. Statistics: mean and population standard deviation over the runs
(or the circles) named in each table, as the study's tables.
"""
import json
import math
import os
import re
import sys
import tomllib

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DATA = os.path.join(ROOT, "docs", "data")
FIGURES = os.path.join(ROOT, "docs", "figures")
CONTROLLERS = ["classical", "torque_feedback", "force_feedback"]
BEGIN = re.compile(r"<!-- generated: (\S+) (\S+) -->\n")
END = "<!-- end generated -->"


def extract(study_dir, name=None):
    with open(os.path.join(study_dir, "study.json")) as f:
        study = json.load(f)
    name = name or os.path.splitext(os.path.basename(study["study"]["config"]))[0]
    runs = []
    for r in study["runs"]:
        run = {k: r[k] for k in ("name", "row", "variant", "formulation", "sweep", "pid", "seed",
                                 "tilt_deg", "ok", "error", "E_P_mm", "E_lambda_N",
                                 "lambda_max_N", "t_break_pct")}
        summary_path = os.path.join(study_dir, "runs", r["name"], "summary.json")
        if os.path.exists(summary_path):
            with open(summary_path) as f:
                summary = json.load(f)
            for key in ("periods", "pushes"):
                if key in summary:
                    run[key] = summary[key]
        runs.append(run)
    out = {"study": study["study"]["config"], "runs": runs}
    path = os.path.join(DATA, name + ".json")
    with open(path, "w") as f:
        json.dump(out, f, indent=1)
        f.write("\n")
    print(f"{path}: {len(runs)} runs ({sum(not r['ok'] for r in runs)} failed)")


def mean_std(values):
    if not values:
        return None
    m = sum(values) / len(values)
    return m, math.sqrt(sum((v - m) ** 2 for v in values) / len(values))


def fmt(stat, digits=2):
    if stat is None:
        return "—"
    if isinstance(stat, tuple):
        return f"{stat[0]:.{digits}f} ± {stat[1]:.{digits}f}"
    return f"{stat:.{digits}f}"


def paper():
    with open(os.path.join(DATA, "paper_hardware.toml"), "rb") as f:
        return tomllib.load(f)


def ok_runs(runs, **match):
    return [r for r in runs if r["ok"] and all(r[k] == v for k, v in match.items())]


def failed(runs, **match):
    return [r for r in runs if not r["ok"] and all(r[k] == v for k, v in match.items())]


def ordering(values):
    """'a < b < c' by increasing value, from a {name: number} dict."""
    return " < ".join(k for k, _ in sorted(values.items(), key=lambda kv: kv[1]))


def controller_of(variant):
    return next(c for c in CONTROLLERS if variant.startswith(c))


# --- layouts: (text of the block, figure drawing) from one data file --------------------------


def force_profile(data, draw):
    """Experiment 1: E_lambda per controller over the seeds, beside the paper's MAE."""
    ref = paper()["experiment_1"]["force_n"]
    runs = data["runs"]
    lines = ["| controller | E_λ (N), ours | E_λ (N), paper (robot) | E_P (mm), ours | runs |",
             "|---|---|---|---|---|"]
    ours = {}
    for c in CONTROLLERS:
        rs = ok_runs(runs, variant=c)
        force = mean_std([r["E_lambda_N"] for r in rs])
        ours[c] = force[0]
        lines.append(f"| {c} | {fmt(force)} | {ref[c]:.2f} | "
                     f"{fmt(mean_std([r['E_P_mm'] for r in rs]))} | {runs_text(runs, variant=c)} |")
    lines.append("")
    lines.append(f"Ordering of E_λ, ours: {ordering(ours)}; the paper's: {ordering(ref)}.")
    if draw:
        bars(draw, "E_λ (N)", {c: ours[c] for c in CONTROLLERS}, ref)
    return lines


def runs_text(runs, **match):
    n_ok, n_failed = len(ok_runs(runs, **match)), len(failed(runs, **match))
    return f"{n_ok}" if n_failed == 0 else f"{n_ok} ({n_failed} failed)"


def per_circle(data, draw, table="table_v"):
    """Experiment 2: each circle's errors, mean ± std over the circles, beside Table V."""
    ref = paper()[table]
    runs = data["runs"]
    lines = ["| controller | force (N), ours | force (N), paper (robot) | position (mm), ours | "
             "position (mm), paper (robot) | circles |", "|---|---|---|---|---|---|"]
    ours_force, ours_position, series = {}, {}, {}
    for c in CONTROLLERS:
        circles = [e for r in ok_runs(runs, variant=c) for e in r["periods"]["each"]]
        force = mean_std([e["E_lambda_N"] for e in circles])
        position = mean_std([e["E_P_mm"] for e in circles])
        ours_force[c], ours_position[c], series[c] = force[0], position[0], circles
        lines.append(f"| {c} | {fmt(force)} | {fmt(tuple(ref['force_n'][c]))} | {fmt(position)} | "
                     f"{fmt(tuple(ref['position_mm'][c]))} | {len(circles)} |")
    lines.append("")
    lines.append(f"Ordering, ours: force {ordering(ours_force)}, position "
                 f"{ordering(ours_position)}; the paper's: force "
                 f"{ordering({c: v[0] for c, v in ref['force_n'].items()})}, position "
                 f"{ordering({c: v[0] for c, v in ref['position_mm'].items()})}.")
    if draw:
        plt, fig, axes = draw(2)
        for c in CONTROLLERS:
            k = range(1, len(series[c]) + 1)
            axes[0].plot(k, [e["E_lambda_N"] for e in series[c]], marker="o", label=c)
            axes[1].plot(k, [e["E_P_mm"] for e in series[c]], marker="o", label=c)
        axes[0].set_ylabel("E_λ over the circle (N)")
        axes[1].set_ylabel("E_P over the circle (mm)")
        for a in axes:
            a.set_xlabel("circle")
            a.legend()
    return lines


def tilted(data, draw):
    """Experiments 3.1 and 3.2: per speed, controller and tilt, the circles' mean ± std."""
    p = paper()
    runs = data["runs"]
    lines = ["| speed | controller | tilt | force (N), ours | position (mm), ours | "
             "force (N), paper (robot) | position (mm), paper (robot) |",
             "|---|---|---|---|---|---|---|"]
    orderings, ours_by_speed = [], {}
    for speed, table, label in (("slow", "table_vi", "3 rad/s (Exp. 3.1)"),
                                ("fast", "table_vii", "6 rad/s (Exp. 3.2)")):
        ref = p[table]
        tilts = sorted({r["tilt_deg"] for r in runs}, reverse=True)
        means = {}
        for c in CONTROLLERS:
            variant = f"{c}_{speed}"
            all_circles = []
            for tilt in tilts:
                rs = ok_runs(runs, variant=variant, tilt_deg=tilt)
                circles = [e for r in rs for e in r["periods"]["each"]]
                all_circles += circles
                cell = (fmt(mean_std([e["E_lambda_N"] for e in circles])),
                        fmt(mean_std([e["E_P_mm"] for e in circles])))
                if not rs:
                    cell = ("failed", "failed")
                lines.append(f"| {label} | {c} | {tilt:+g}° | {cell[0]} | {cell[1]} | "
                             f"{fmt(tuple(ref['force_n'][c]))} | "
                             f"{fmt(tuple(ref['position_mm'][c]))} |")
            means[c] = (mean_std([e["E_lambda_N"] for e in all_circles]),
                        mean_std([e["E_P_mm"] for e in all_circles]))
        ours_f = {c: m[0][0] for c, m in means.items() if m[0]}
        ours_p = {c: m[1][0] for c, m in means.items() if m[1]}
        orderings.append(
            f"{label}: ours, over both tilts: force {ordering(ours_f)}, position "
            f"{ordering(ours_p)}; the paper's: force "
            f"{ordering({c: v[0] for c, v in ref['force_n'].items()})}, position "
            f"{ordering({c: v[0] for c, v in ref['position_mm'].items()})}.")
        ours_by_speed[speed] = (ours_f, ours_p)
    if draw:
        plt, fig, axes = draw(2)
        width = 0.2
        bars_of = [(f"{speed}, ours", ours_by_speed[speed], {}) for speed in ("slow", "fast")]
        bars_of += [(f"{speed}, paper (robot)", None, p[table])
                    for speed, table in (("slow", "table_vi"), ("fast", "table_vii"))]
        for j, (name, ours, ref) in enumerate(bars_of):
            for a, i, key in ((axes[0], 0, "force_n"), (axes[1], 1, "position_mm")):
                heights = [ours[i].get(c, float("nan")) if ours else ref[key][c][0]
                           for c in CONTROLLERS]
                a.bar([k + (j - 1.5) * width for k in range(3)], heights, width, label=name,
                      hatch=None if ours else "//", alpha=1.0 if ours else 0.6)
        axes[0].set_ylabel("E_λ over a circle (N)")
        axes[1].set_ylabel("E_P over a circle (mm)")
        for a in axes:
            a.set_xticks(range(3), CONTROLLERS)
            a.legend(fontsize=8)
    lines.append("")
    lines += [o + "  " for o in orderings[:-1]] + orderings[-1:]
    return lines


def pushes(data, draw):
    """Experiment 3.3: errors while pushed, just after, and clear, over the seeds."""
    runs = data["runs"]
    window = next(r["pushes"]["window_s"] for r in runs if r["ok"])
    lines = [f"| controller | E_P (mm) during / {window:g} s after / clear | "
             f"E_λ (N) during / {window:g} s after / clear | runs |", "|---|---|---|---|"]
    during = {}
    for c in CONTROLLERS:
        rs = ok_runs(runs, variant=c)
        cells = []
        for metric in ("E_P_mm", "E_lambda_N"):
            cells.append(" / ".join(
                fmt(mean_std([r["pushes"][part][metric] for r in rs]))
                for part in ("during", "after", "clear")))
        during[c] = (mean_std([r["pushes"]["during"]["E_P_mm"] for r in rs]),
                     mean_std([r["pushes"]["during"]["E_lambda_N"] for r in rs]))
        lines.append(f"| {c} | {cells[0]} | {cells[1]} | {runs_text(runs, variant=c)} |")
    lines.append("")
    lines.append(f"Ordering while pushed, ours: position "
                 f"{ordering({c: v[0][0] for c, v in during.items() if v[0]})}, force "
                 f"{ordering({c: v[1][0] for c, v in during.items() if v[1]})}.")
    if draw:
        plt, fig, axes = draw(2)
        width = 0.25
        for j, part in enumerate(("during", "after", "clear")):
            for a, metric in zip(axes, ("E_lambda_N", "E_P_mm")):
                a.bar([i + (j - 1) * width for i in range(3)],
                      [mean_std([r["pushes"][part][metric] for r in ok_runs(runs, variant=c)])[0]
                       for c in CONTROLLERS], width, label=part)
        axes[0].set_ylabel("E_λ (N)")
        axes[1].set_ylabel("E_P (mm)")
        for a in axes:
            a.set_xticks(range(3), CONTROLLERS)
            a.legend()
    return lines


def sweep_values(runs):
    key = next(iter(runs[0]["sweep"]))
    values = []
    for r in runs:
        if r["sweep"][key] not in values:
            values.append(r["sweep"][key])
    return key, values


def horizon(data, draw):
    """Section VIII-A.2: E_P and E_lambda against N, per controller."""
    runs = data["runs"]
    key, values = sweep_values(runs)
    lines = [f"| controller | {' | '.join(f'N = {v}' for v in values)} |",
             "|---|" + "---|" * len(values)]
    curves = {}
    for metric, unit in (("E_P_mm", "E_P (mm)"), ("E_lambda_N", "E_λ (N)")):
        for c in CONTROLLERS:
            cells, curve = [], []
            for v in values:
                rs = [r for r in ok_runs(runs, variant=c) if r["sweep"][key] == v]
                n_failed = len([r for r in failed(runs, variant=c) if r["sweep"][key] == v])
                stat = mean_std([r[metric] for r in rs])
                cell = fmt(stat) if stat else "—"
                if n_failed:
                    cell += f" ({n_failed} of {n_failed + len(rs)} failed)"
                cells.append(cell)
                curve.append(stat[0] if stat else float("nan"))
            curves[(metric, c)] = curve
            lines.append(f"| {c}, {unit} | {' | '.join(cells)} |")
    if draw:
        plt, fig, axes = draw(2)
        for a, metric, label in ((axes[0], "E_P_mm", "E_P (mm)"),
                                 (axes[1], "E_lambda_N", "E_λ (N)")):
            for c in CONTROLLERS:
                a.plot([int(v) for v in values], curves[(metric, c)], marker="o", label=c)
            a.set_xscale("log")
            a.set_yscale("log")  # a destabilised controller is orders of magnitude off
            a.set_xticks([int(v) for v in values], [str(v) for v in values])
            a.set_xlabel("horizon N (nodes of 3 ms)")
            a.set_ylabel(label)
            a.legend()
    return lines


def variants(data, draw):
    """Rows (a variant at a sweep point) x PID setting: E_P, E_lambda, lambda_max, t_break."""
    runs = data["runs"]
    rows = []
    for r in runs:
        if r["row"] not in rows:
            rows.append(r["row"])
    # With one variant, a row is named by its sweep point alone.
    single = len({r["variant"] for r in runs}) == 1

    def label(row):
        return row.split(" ", 1)[1].replace("[ ", "[").replace(" ]", "]") if single else row
    lines = ["| row | PID | E_P (mm) | E_λ (N) | λ_max (N) | t_break (%) | runs |",
             "|---|---|---|---|---|---|---|"]
    curves = {}
    for pid in (False, True):
        for row in rows:
            rs = ok_runs(runs, row=row, pid=pid)
            if not rs and not failed(runs, row=row, pid=pid):
                continue
            position = mean_std([r["E_P_mm"] for r in rs])
            force = mean_std([r["E_lambda_N"] for r in rs])
            lam = max((r["lambda_max_N"] for r in rs), default=None)
            brk = max((r["t_break_pct"] for r in rs), default=None)
            curves[(row, pid)] = (position, force)
            lines.append(f"| {label(row)} | {'with' if pid else 'without'} | {fmt(position)} | "
                         f"{fmt(force)} | {fmt(lam)} | {fmt(brk)} | "
                         f"{runs_text(runs, row=row, pid=pid)} |")
    if draw:
        plt, fig, axes = draw(2)
        for pid in (False, True):
            xs = [row for row in rows if (row, pid) in curves]
            for a, i in ((axes[0], 0), (axes[1], 1)):
                ys = [curves[(row, pid)][i][0] if curves[(row, pid)][i] else float("nan")
                      for row in xs]
                a.plot(range(len(xs)), ys, marker="o",
                       label="with PID" if pid else "without PID")
                a.set_xticks(range(len(xs)), [label(x).split("=")[-1] for x in xs], rotation=20)
        axes[0].set_ylabel("E_P (mm)")
        axes[1].set_ylabel("E_λ (N)")
        for a in axes:
            a.legend()
    return lines


def bars(draw, label, ours, ref):
    plt, fig, axes = draw(1)
    a = axes[0]
    xs = range(len(CONTROLLERS))
    a.bar([x - 0.2 for x in xs], [ours[c] for c in CONTROLLERS], 0.4, label="ours (simulation)")
    a.bar([x + 0.2 for x in xs], [ref[c] for c in CONTROLLERS], 0.4, label="paper (robot)",
          hatch="//", alpha=0.6)
    a.set_xticks(list(xs), CONTROLLERS)
    a.set_ylabel(label)
    a.legend()


LAYOUTS = {"force_profile": force_profile, "per_circle": per_circle, "tilted": tilted,
           "pushes": pushes, "horizon": horizon, "variants": variants}


def block(name, layout, figure):
    with open(os.path.join(DATA, name + ".json")) as f:
        data = json.load(f)
    draw = None
    if figure:
        import plotting
        plt = plotting.pyplot()
        state = {}

        def draw(panels):
            fig, axes = plt.subplots(1, panels, figsize=(5.5 * panels, 4), squeeze=False)
            state["fig"] = fig
            return plt, fig, list(axes[0])
    lines = LAYOUTS[layout](data, draw)
    figure_name = f"{name}_{layout}.png"
    if draw:
        state["fig"].suptitle(f"{name} ({layout})")
        state["fig"].tight_layout()
        os.makedirs(FIGURES, exist_ok=True)
        state["fig"].savefig(os.path.join(FIGURES, figure_name), dpi=90)
        plt.close(state["fig"])
    lines.append("")
    lines.append(f"![{name}](figures/{figure_name})")
    return "\n".join(lines) + "\n"


def regenerate(text, figures):
    """text with every generated block rebuilt; and the names of the blocks that changed."""
    out, changed, pos = [], [], 0
    for m in BEGIN.finditer(text):
        end = text.find(END, m.end())
        if end < 0:
            raise SystemExit(f"results.py: the block '{m.group(0).strip()}' has no '{END}'")
        out.append(text[pos:m.end()])
        new = block(m.group(1), m.group(2), figures)
        if new != text[m.end():end]:
            changed.append(f"{m.group(1)} {m.group(2)}")
        out.append(new)
        pos = end
    out.append(text[pos:])
    return "".join(out), changed


def main(argv):
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    if len(argv) >= 2 and argv[1] in ("--update", "--check"):
        path = argv[2] if len(argv) > 2 else os.path.join(ROOT, "docs", "results.md")
        with open(path) as f:
            text = f.read()
        new, changed = regenerate(text, figures=argv[1] == "--update")
        if argv[1] == "--check":
            for c in changed:
                print(f"{path}: the block '{c}' is stale: run scripts/results.py --update",
                      file=sys.stderr)
            return 1 if changed else 0
        with open(path, "w") as f:
            f.write(new)
        print(f"{path}: {len(changed)} blocks changed")
        return 0
    if len(argv) in (2, 4) and not argv[1].startswith("-"):
        if len(argv) == 4 and argv[2] != "--name":
            return usage()
        extract(argv[1], argv[3] if len(argv) == 4 else None)
        return 0
    return usage()


def usage():
    print(__doc__.split("\n\n")[1], file=sys.stderr)
    return 2


if __name__ == "__main__":
    sys.exit(main(sys.argv))
