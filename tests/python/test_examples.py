"""The Python examples run (shortened): examples/python/polishing.py and contact_model.py."""
import os
import subprocess
import sys

from conftest import SOURCE


def run_example(name, *args):
    return subprocess.run([sys.executable, str(SOURCE / "examples" / "python" / name), *args],
                          check=True, capture_output=True, text=True, env=dict(os.environ),
                          timeout=240).stdout


def test_the_polishing_example(tmp_path):
    out = run_example("polishing.py", "--duration", "2.5", "--out", str(tmp_path / "r"))
    assert "E_P" in out and "force error" in out


def test_the_contact_model_example(tmp_path):
    out = run_example("contact_model.py", "--duration", "1.0", "--out", str(tmp_path / "r"))
    assert "ok   d(rate)/d(velocity)" in out
    lines = [line for line in out.splitlines() if "completed True, t = 1.0 s" in line]
    assert len(lines) == 2, out
