"""ffmpc.study against `ffmpc study`: the same study gives the same runs and metrics; the logs
of a study that keeps them load as runs; a failed study raises."""
import subprocess

import pytest

import ffmpc
from conftest import BUILD, SOURCE

STUDY = """
[study]
pid = [true]
seeds = [3, 5]
tilts_deg = [0.0]
set = ["plant.duration=0.5"]
threads = 2

[[study.variant]]
name = "force_feedback"
config = "{config}"
"""


@pytest.fixture()
def study_toml(tmp_path):
    path = tmp_path / "study.toml"
    path.write_text(STUDY.format(config=SOURCE / "configs" / "polishing_force_feedback.toml"))
    return path


def metrics(summary):
    return {r["name"]: (r["ok"], r["E_P_mm"], r["E_lambda_N"], r["lambda_max_N"])
            for r in summary["runs"]}


def test_a_study_from_python_equals_ffmpc_study(study_toml, tmp_path):
    ran = ffmpc.study(study_toml, out=tmp_path / "python", keep_logs=True, progress="none")
    subprocess.run([str(BUILD / "bin" / "ffmpc"), "study", str(study_toml), "--out",
                    str(tmp_path / "cli"), "--progress", "none"], check=True, capture_output=True)
    cli = ffmpc.load_study(tmp_path / "cli")
    assert len(ran.summary["runs"]) == 2
    assert metrics(ran.summary) == metrics(cli.summary)
    assert "E_" in ran.tables and ran.tables == cli.tables.replace(str(tmp_path / "cli"),
                                                                    str(tmp_path / "python"))
    # keep_logs: each run's folder loads as a run; the CLI's study kept none.
    assert sorted(ran.runs) == sorted(metrics(ran.summary)) and cli.runs == {}
    for name, run in ran.runs.items():
        assert run.summary["E_lambda_N"] == metrics(ran.summary)[name][2]
        assert len(run.log) == run.summary["plant_cycles"]


def test_a_bad_study_raises(study_toml, tmp_path):
    # The exception carries the study's errors, which name the key.
    with pytest.raises(ffmpc.Error, match=r"failed \(exit code 2\):\n.*study.seeds") as raised:
        ffmpc.study(study_toml, set={"study.seeds": []}, out=tmp_path / "x", progress="none")
    assert len(raised.value.errors) == 1 and "study.seeds" in raised.value.errors[0]
    with pytest.raises(ffmpc.Error, match="not a study folder"):
        ffmpc.load_study(tmp_path)
