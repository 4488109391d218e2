#!/usr/bin/env python3
"""Fair tuning of the three polishing controllers (issue: the randomized study, item 3).

Every controller gets the same effort: the same two-stage search around its shipped weights,
evaluated by `ffmpc study` on the same tuning runs (seeds disjoint from the study's), and scored
by the same objective. Eight candidates per controller:

  1. the circle phase's translation weight (`[[task.phase]]` "circle", running and terminal)
     scaled by CIRCLE_FACTORS, everything else as shipped;
  2. from the best of stage 1, the contact-force tracking weight (`[[cost]]` "force") and then
     the torque regularisation weight (`[[cost]]` "torque_reg"), each scaled by
     KNOB_FACTORS (running and terminal weights alike).

Score of a candidate = mean over its runs of E_lambda [N] + E_P [mm] + 10 * t_break [%]
(contact breaks are what the paper's controllers must avoid first). The candidate with the lowest
score wins; the shipped weights (all factors 1) are always a candidate, so tuning never makes a
controller worse on the tuning runs.

    scripts/tune.py --out runs/tuning            # all three controllers
    scripts/tune.py --controllers force_feedback --seeds 1,2 --tilts=-4,4 --duration 6

Writes OUT/tuning.json (every candidate's metrics and score) and OUT/tuning.md (the table), and
prints the winners as the `--set` assignments to put into the configs. Standard library only.
"""

import argparse
import json
import os
import subprocess
import sys
import tomllib

CIRCLE_FACTORS = [1.0, 0.5, 2.0, 4.0]
KNOB_FACTORS = [1.0 / 3.0, 3.0]
KNOBS = ["force", "torque_reg"]
ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def index_named(entries, name, what, path):
    for i, entry in enumerate(entries):
        if entry.get("name") == name:
            return i
    sys.exit(f"tune.py: {path}: no {what} named '{name}'")


def candidate_sets(config_path, factors):
    """The `--set` assignments of one candidate: `factors` maps "circle" or a cost name to a scale."""
    with open(config_path, "rb") as f:
        config = tomllib.load(f)
    sets = []
    for name, factor in factors.items():
        if factor == 1.0:
            continue
        if name == "circle":
            phases = config["task"]["phase"]
            circle = index_named(phases, "circle", "[[task.phase]]", config_path)
            table, prefix = phases[circle]["cost"]["translation"], f"task.phase.{circle}.cost.translation"
        else:
            index = index_named(config["cost"], name, "[[cost]]", config_path)
            table, prefix = config["cost"][index], f"cost.{index}"
        for key in ("weight", "terminal_weight"):
            if key in table:
                sets.append(f"{prefix}.{key}={table[key] * factor!r}")
    return sets


def run_candidate(args, controller, sets, out):
    config = os.path.join(ROOT, "configs", f"polishing_{controller}.toml")
    if os.path.exists(out):
        sys.exit(f"tune.py: {out} exists (ffmpc study writes a new folder): give a new --out")
    os.makedirs(os.path.dirname(out), exist_ok=True)
    # The candidate's study: one variant, named after the controller, with the candidate's sets.
    study = out + ".toml"
    with open(study, "w") as f:
        f.write("[study]\n"
                f"pid = [{', '.join('true' if p else 'false' for p in args.pid)}]\n"
                f"seeds = [{', '.join(str(s) for s in args.seeds)}]\n"
                f"tilts_deg = [{', '.join(repr(float(t)) for t in args.tilts)}]\n\n"
                "[[study.variant]]\n"
                f"name = {json.dumps(controller)}\n"
                f"config = {json.dumps(config)}\n"
                "set = [" + ", ".join(json.dumps(s) for s in sets) + "]\n")
    cmd = [args.ffmpc, "study", study, "--out", out]
    if args.duration:
        cmd += ["--set", f"plant.duration={args.duration!r}"]
    if args.threads:
        cmd += ["--threads", str(args.threads)]
    result = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    if result.returncode != 0:
        sys.exit(f"tune.py: {' '.join(cmd)} failed ({result.returncode}):\n{result.stdout}")
    with open(os.path.join(out, "study.json")) as f:
        study = json.load(f)
    runs = [r for r in study["runs"] if r.get("variant") == controller]
    failed = [r for r in runs if r.get("error")]
    good = [r for r in runs if not r.get("error")]
    if not good:
        sys.exit(f"tune.py: every run of {out} failed")

    def mean(key):
        return sum(r[key] for r in good) / len(good)

    metrics = {k: mean(k) for k in ("E_P_mm", "E_lambda_N", "E_tau_Nm", "t_break_pct")}
    metrics["lambda_max_N"] = max(r["lambda_max_N"] for r in good)
    metrics["runs"] = len(good)
    metrics["failed"] = len(failed)
    score = metrics["E_lambda_N"] + metrics["E_P_mm"] + 10.0 * metrics["t_break_pct"]
    # A failed run counts as the worst: it must not make a candidate look better.
    metrics["score"] = score if not failed else float("inf")
    return metrics


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--ffmpc", default=os.path.join(ROOT, "build", "bin", "ffmpc"))
    parser.add_argument("--out", default="runs/tuning")
    parser.add_argument("--controllers", default="classical,torque_feedback,force_feedback")
    parser.add_argument("--seeds", default="1,2,3", help="disjoint from the study's seeds")
    parser.add_argument("--tilts", default="-4,4")
    parser.add_argument("--pid", default="true,false")
    parser.add_argument("--duration", type=float, default=0.0,
                        help="simulated seconds per run (default: the configs' 10 s)")
    parser.add_argument("--threads", type=int, default=0)
    args = parser.parse_args()
    args.seeds = [int(s) for s in args.seeds.split(",")]
    args.tilts = [float(t) for t in args.tilts.split(",")]
    args.pid = [p.strip() == "true" for p in args.pid.split(",")]
    study_seeds = {19, 71, 89, 83, 41, 73, 17, 47, 29, 7}
    if study_seeds & set(args.seeds):
        sys.exit(f"tune.py: seeds {sorted(study_seeds & set(args.seeds))} are the study's")

    os.makedirs(args.out, exist_ok=True)
    report = {"seeds": args.seeds, "tilts_deg": args.tilts, "pid": args.pid,
              "duration_s": args.duration or None,
              "circle_factors": CIRCLE_FACTORS, "knob_factors": KNOB_FACTORS, "knobs": KNOBS,
              "score": "mean E_lambda_N + mean E_P_mm + 10 * mean t_break_pct",
              "controllers": {}}
    for controller in args.controllers.split(","):
        config = os.path.join(ROOT, "configs", f"polishing_{controller}.toml")
        candidates = []

        def evaluate(factors):
            sets = candidate_sets(config, factors)
            label = "_".join(f"{k}{v:.3g}" for k, v in factors.items())
            metrics = run_candidate(args, controller, sets, os.path.join(args.out, controller, label))
            candidates.append({"factors": dict(factors), "set": sets, **metrics})
            print(f"{controller:16s} " + " ".join(f"{k} x{v:<5.3g}" for k, v in factors.items()) +
                  f" E_P {metrics['E_P_mm']:6.2f} mm  E_lambda {metrics['E_lambda_N']:6.2f} N "
                  f"t_break {metrics['t_break_pct']:5.2f} %  score {metrics['score']:7.2f}",
                  flush=True)
            return candidates[-1]

        base = {"circle": 1.0, **{k: 1.0 for k in KNOBS}}
        stage1 = [evaluate({**base, "circle": cf}) for cf in CIRCLE_FACTORS]
        best = min(stage1, key=lambda c: c["score"])["factors"]
        for knob in KNOBS:
            for kf in KNOB_FACTORS:
                evaluate({**best, knob: kf})
        best = min(candidates, key=lambda c: c["score"])
        report["controllers"][controller] = {"candidates": candidates, "best": best}
        print(f"{controller}: best {best['factors']}: " +
              (" ".join(f"--set {s}" for s in best["set"]) or "the shipped weights"), flush=True)

    with open(os.path.join(args.out, "tuning.json"), "w") as f:
        json.dump(report, f, indent=2)
    lines = ["| controller | circle × | force × | torque_reg × | E_P [mm] | E_λ [N] | t_break [%] "
             "| λ_max [N] | score |", "|---|---|---|---|---|---|---|---|---|"]
    for controller, entry in report["controllers"].items():
        for c in entry["candidates"]:
            mark = " **best**" if c is entry["best"] else ""
            f = c["factors"]
            lines.append(f"| {controller}{mark} | {f['circle']:.3g} | {f['force']:.3g} | "
                         f"{f['torque_reg']:.3g} | {c['E_P_mm']:.2f} | {c['E_lambda_N']:.2f} | "
                         f"{c['t_break_pct']:.2f} | {c['lambda_max_N']:.1f} | {c['score']:.2f} |")
    with open(os.path.join(args.out, "tuning.md"), "w") as f:
        f.write("\n".join(lines) + "\n")
    print(f"tuning.json and tuning.md in {args.out}")


if __name__ == "__main__":
    main()
