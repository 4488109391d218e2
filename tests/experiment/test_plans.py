"""plans.bin of real runs, read by scripts/plans.py, against the run's own log.csv and timing.csv.

    python3 test_plans.py FFMPC SOURCE_DIR WORK_DIR

For each formulation, 3.5 s of its polishing config with plans on and the sensing imperfections
off (no delay, no noise: the measurement is the plant's true state, which log.csv holds): the file is the header and one
record per solve (timing.csv's rows, at its times); node k's time is t + k dt; node 0's q is x0,
the mean of the samples since the last plan (the configs' x0 = "average": log.csv's rows in
(t - 4 / 2000, t]), and its position that q's contact frame; the force is zero where no node is
in contact, the force state x0's (the mean measured force) for force_feedback, and the rigid
contact's force, within the classical controllers' force error of the true one, for the others. A truncated copy loses its partial
record with a message; the CLI prints the summary.
"""
import csv
import pathlib
import shutil
import subprocess
import sys

import numpy as np

FFMPC, SOURCE, WORK = sys.argv[1], pathlib.Path(sys.argv[2]), pathlib.Path(sys.argv[3])
sys.path.insert(0, str(SOURCE / "scripts"))
import plans  # noqa: E402

PLANT_RATE = 2000.0
DIVIDER = 4  # plant cycles per plan (2 kHz / 500 Hz)
DT = 0.003  # the configs' controller.dt
FAILURES = []


def check(ok, what):
    if not ok:
        FAILURES.append(what)
        print("FAIL:", what)


def table(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], np.array(rows[1:], dtype=float)


def run(formulation):
    out = WORK / formulation
    shutil.rmtree(out, ignore_errors=True)
    subprocess.run([FFMPC, "run", str(SOURCE / "configs" / f"polishing_{formulation}.toml"),
                    "--set", "log.plans=true", "--set", "plant.duration=3.5",
                    "--set", "plant.imperfections.sensing_delay.enabled=false",
                    "--set", "plant.imperfections.state_noise.enabled=false",
                    "--set", "plant.imperfections.force_noise.enabled=false", "--out", str(out),
                    "--progress", "none"], check=True, stdout=subprocess.DEVNULL)
    return out


def check_run(formulation, out):
    header, p = plans.read_plans(out)
    cols = plans.node_columns(header)
    c = {name: i for i, name in enumerate(cols)}
    nodes, nq = header["nodes"], header["nq"]
    solves = p.shape[0]
    header_bytes = (out / "plans.bin").read_bytes().index(b"\n") + 1
    size = (out / "plans.bin").stat().st_size
    check(size == header_bytes + solves * header["record_doubles"] * 8,
          f"{formulation}: {size} bytes = header + {solves} records")
    check(header["formulation"] == formulation and header["contact_frame"] == "contact",
          f"{formulation}: the header names the formulation and the contact frame")
    check(len(header["units"]) == header["record_doubles"], f"{formulation}: a unit per column")

    _, timing = table(out / "timing.csv")
    check(solves == len(timing), f"{formulation}: {solves} records, {len(timing)} plans")
    t = p[:, 0, c["time"]]
    check(np.array_equal(t, timing[:, 0]), f"{formulation}: the records' t are timing.csv's")
    raw = np.fromfile(out / "plans.bin", dtype="<f8", offset=header_bytes)
    check(np.array_equal(raw.reshape(solves, -1)[:, 0], t), f"{formulation}: t leads each record")
    k = np.arange(nodes)
    check(np.allclose(p[:, :, c["time"]] - t[:, None], k * DT, rtol=0, atol=1e-12),
          f"{formulation}: time_k = t + k dt")

    names, log = table(out / "log.csv")
    lc = {name: i for i, name in enumerate(names)}
    q_cols = [lc[f"q_{i}"] for i in range(nq)]
    worst_q = worst_p = worst_f = 0.0
    rigid_errors = []
    in_contact = 0
    for i in range(1, solves):  # the first plan's x0 includes the initial state
        rows = log[(log[:, 0] > t[i] - DIVIDER / PLANT_RATE + 1e-9) & (log[:, 0] < t[i] + 1e-9)]
        assert len(rows) == DIVIDER, (t[i], len(rows))
        q0 = rows[:, q_cols].mean(axis=0)
        worst_q = max(worst_q, np.abs(p[i, 0, c["q_0"]:c["q_0"] + nq] - q0).max())
        p0 = rows[:, [lc["p_x"], lc["p_y"], lc["p_z"]]].mean(axis=0)
        worst_p = max(worst_p, np.abs(p[i, 0, c["p_x"]:c["p_z"] + 1] - p0).max())
        force = p[i, :, c["lambda_x"]:c["lambda_z"] + 1]
        if t[i] < 1.0 - nodes * DT:  # before the contact phase reaches the horizon
            check(not force.any(), f"{formulation}: no force before contact at t = {t[i]}")
            continue
        check(not force[:, :2].any(), f"{formulation}: a normal force only (axes = \"z\")")
        if force[0, 2] == 0.0:
            continue
        in_contact += 1
        if formulation == "force_feedback":
            worst_f = max(worst_f, abs(force[0, 2] - rows[:, lc["lambda_meas_z"]].mean()))
        elif t[i] >= 3.0:
            rigid_errors.append(force[0, 2] - rows[:, lc["lambda_true_z"]].mean())
    print(f"{formulation}: {solves} solves, {size} bytes; node 0 against log.csv: |q| {worst_q:.2e}"
          f" rad, |p| {worst_p:.2e} m, {in_contact} solves in contact")
    check(worst_q <= 1e-12, f"{formulation}: node 0's q is x0 ({worst_q:.3e})")
    # FK of the mean q against the mean of the plant's positions: equal to second order.
    check(worst_p <= 1e-6, f"{formulation}: node 0's position is q's contact frame ({worst_p})")
    check(in_contact > solves / 2, f"{formulation}: in contact in most solves ({in_contact})")
    if formulation == "force_feedback":
        print(f"  force state against the mean measured force: {worst_f:.2e} N")
        check(worst_f <= 1e-9, f"{formulation}: node 0's force is x0's ({worst_f})")
    else:
        e = np.abs(rigid_errors)
        print(f"  rigid force against the true force, t >= 3 s: mean {e.mean():.2f} N, "
              f"max {e.max():.2f} N")
        # The rigid model's force differs from the soft table's by the classical controllers'
        # force error (several N); a wrong sign, axis or zero would be off by 50 N or more.
        check(e.mean() < 10.0, f"{formulation}: the rigid force is the contact's ({e.mean()} N)")
    return header, solves


def check_partial(out, header, solves):
    cut = WORK / "cut.bin"
    data = (out / "plans.bin").read_bytes()
    cut.write_bytes(data[:-100])
    messages = []
    _, p = plans.read_plans(cut, on_partial=messages.append)
    check(p.shape[0] == solves - 1, "a truncated file keeps its whole records")
    check(len(messages) == 1 and "partial record" in messages[0], f"a message: {messages}")
    r = subprocess.run([sys.executable, str(SOURCE / "scripts" / "plans.py"), str(cut)],
                       capture_output=True, text=True)
    check(r.returncode == 0 and f"{solves - 1} solves" in r.stdout and "partial" in r.stderr,
          f"the CLI summary of a truncated file: {r.returncode} {r.stdout} {r.stderr}")
    bad = WORK / "bad.bin"
    bad.write_bytes(data.replace(b'"ffmpc-plans"', b'"ffmpc-plots"', 1))
    try:
        plans.read_plans(bad)
        check(False, "a file of another format is refused")
    except ValueError as e:
        check("not a plans file" in str(e), f"the refusal says why: {e}")


def main():
    WORK.mkdir(parents=True, exist_ok=True)
    for formulation in ["force_feedback", "classical", "torque_feedback"]:
        out = run(formulation)
        header, solves = check_run(formulation, out)
        if formulation == "force_feedback":
            check_partial(out, header, solves)
    if FAILURES:
        print(f"{len(FAILURES)} failures")
        return 1
    print("all checks passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
