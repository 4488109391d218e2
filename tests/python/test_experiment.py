"""ffmpc.run against `ffmpc run`: the same config and overrides give the same metrics and log;
bad input raises naming the key; Ctrl-C ends a run with its files and raises KeyboardInterrupt."""
import json
import os
import signal
import subprocess
import sys
import textwrap

import numpy as np
import pytest

import ffmpc
from conftest import BUILD, SOURCE

CONFIG = SOURCE / "configs" / "polishing_force_feedback.toml"
SHORT = {"plant.duration": 1.2}


def test_a_run_from_python_equals_ffmpc_run(tmp_path):
    ran = ffmpc.run(CONFIG, set=SHORT, out=tmp_path / "python")
    subprocess.run([str(BUILD / "bin" / "ffmpc"), "run", str(CONFIG), "--set",
                    "plant.duration=1.2", "--out", str(tmp_path / "cli"), "--progress", "none"],
                   check=True, capture_output=True)
    cli = ffmpc.load_run(tmp_path / "cli")
    for key in ("E_P_mm", "E_lambda_N", "lambda_max_N", "t_break_pct", "E_tau_Nm", "t_end_s",
                "plant_cycles"):
        assert ran.summary[key] == cli.summary[key], key
    assert ran.summary["solver"]["mean_iterations"] == cli.summary["solver"]["mean_iterations"]
    assert ran.summary["completed"] and ran.summary["t_end_s"] == pytest.approx(1.2)
    assert ran.log.dtype.names == cli.log.dtype.names
    assert ran.log.dtype.names[0] == "t" and "lambda_meas_z" in ran.log.dtype.names
    assert len(ran.log) == ran.summary["plant_cycles"]
    for name in ran.log.dtype.names:
        np.testing.assert_array_equal(ran.log[name], cli.log[name], err_msg=name)
    assert ran.config == cli.config and ran.timing is not None


def test_a_shipped_config_by_name_and_overrides_of_every_type(tmp_path):
    ran = ffmpc.run("polishing_force_feedback", out=tmp_path / "r",
                    set={"plant.duration": 0.3, "controller.horizon": 6,
                         "controller.x0": "newest", "plant.safety.enabled": True,
                         "robot.lock": {"A7": 0.0}})
    assert ran.config["controller"]["horizon"] == 6
    assert ran.config["controller"]["x0"] == "newest"
    assert ran.summary["t_end_s"] == pytest.approx(0.3)


def test_progress_is_reported_and_an_exception_in_it_ends_the_run(tmp_path):
    seen = []
    ffmpc.run(CONFIG, set={"plant.duration": 0.5}, out=tmp_path / "a",
              progress=lambda t, duration: seen.append((t, duration)))
    assert 50 <= len(seen) <= 110 and seen[-1][1] == pytest.approx(0.5)
    assert all(a[0] < b[0] for a, b in zip(seen, seen[1:]))

    def stop(t, duration):
        if t > 0.2:
            raise RuntimeError("stop here")
    with pytest.raises(RuntimeError, match="stop here"):
        ffmpc.run(CONFIG, set={"plant.duration": 5.0}, out=tmp_path / "b", progress=stop)
    summary = json.loads((tmp_path / "b" / "summary.json").read_text())
    assert not summary["completed"] and summary["t_end_s"] < 1.0


def test_bad_input_raises_naming_the_key_or_file(tmp_path):
    with pytest.raises(ffmpc.Error, match=r"controller\.horizonn"):
        ffmpc.run(CONFIG, set={"controller.horizonn": 3}, out=tmp_path / "x")
    with pytest.raises(ffmpc.Error, match="controller.horizon"):
        ffmpc.check(CONFIG, set={"controller.horizon": -1})
    with pytest.raises(ffmpc.Error, match="no_such_config"):
        ffmpc.run("no_such_config")
    with pytest.raises(ValueError, match="not a finite number"):
        ffmpc.run(CONFIG, set={"plant.duration": float("nan")})
    with pytest.raises(ffmpc.Error, match="not a run folder"):
        ffmpc.load_run(tmp_path)
    assert not (tmp_path / "x").exists()  # nothing was run


def test_ctrl_c_ends_the_run_with_its_files_and_raises_keyboard_interrupt(tmp_path):
    script = textwrap.dedent(f"""
        import sys, ffmpc
        def started(t, duration):
            if t > 0.1 and not hasattr(started, "said"):
                started.said = True
                print("running", flush=True)
        try:
            ffmpc.run({str(CONFIG)!r}, set={{"plant.duration": 60.0}},
                      out={str(tmp_path / "r")!r}, progress=started)
        except KeyboardInterrupt as e:
            print("KeyboardInterrupt", e, flush=True)
            sys.exit(3)
    """)
    child = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, text=True,
                             env=dict(os.environ))
    assert child.stdout.readline().strip() == "running"
    child.send_signal(signal.SIGINT)
    out, _ = child.communicate(timeout=60)
    assert child.returncode == 3, out
    assert "holds what ran" in out
    summary = json.loads((tmp_path / "r" / "summary.json").read_text())
    assert summary["interrupted"] and not summary["completed"]
    assert 0.1 < summary["t_end_s"] < 60.0
    log = ffmpc.load_run(tmp_path / "r").log
    assert len(log) == summary["plant_cycles"]
