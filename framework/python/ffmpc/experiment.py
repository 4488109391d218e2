"""Experiments from Python: ffmpc.run runs a config as `ffmpc run` does; load_run reads a result
folder (docs/run_files.md) into a dict and NumPy structured arrays."""
from __future__ import annotations

import csv
import dataclasses
import io
import json
import math
import pathlib
import tomllib
from typing import Any, Callable, Mapping, Optional, Union

import numpy as np

from . import _ffmpc

PathLike = Union[str, pathlib.Path]


@dataclasses.dataclass
class Run:
    """A run's result folder, read: `summary` as in summary.json; `log` and `timing` the rows of
    log.csv and timing.csv as structured arrays (run.log["lambda_meas_z"], column names as in the
    files); `config` the config as run (config.toml, parsed)."""
    folder: pathlib.Path
    summary: dict
    log: np.ndarray
    timing: Optional[np.ndarray]
    config: dict


def toml_value(value: Any, what: str = "set") -> str:
    """A Python value as a TOML value for an override (`--set key=value`); `what` names the
    argument in an error."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    if isinstance(value, (float, np.floating)):
        if not math.isfinite(value):
            raise ValueError(f"{what}: {value} is not a finite number")
        return repr(float(value))
    if isinstance(value, str):
        return json.dumps(value)  # a TOML basic string: JSON's escapes are TOML's
    if isinstance(value, (list, tuple, np.ndarray)):
        return "[" + ", ".join(toml_value(v, what) for v in value) + "]"
    if isinstance(value, Mapping):
        return "{" + ", ".join(f"{k} = {toml_value(v, what)}" for k, v in value.items()) + "}"
    raise ValueError(f"{what}: cannot write a {type(value).__name__} as a config value")


def toml_document(tables: Mapping[str, Any], what: str) -> str:
    """Config tables given as dicts ({"controller": {...}, "cost": [{...}, ...]}) as a TOML
    document, one `[table]` or `[[table]]` per entry and one line per key, so that the framework
    reads them as it reads a file (errors name the key and its line in this text)."""
    lines: list[str] = []
    for name, table in tables.items():
        entries = [table] if isinstance(table, Mapping) else list(table)
        for entry in entries:
            if not isinstance(entry, Mapping):
                raise ValueError(f"{what}: [{name}] must be a dict, got {type(entry).__name__}")
            lines.append(f"[{name}]" if isinstance(table, Mapping) else f"[[{name}]]")
            lines += [f"{key} = {toml_value(value, what)}" for key, value in entry.items()]
    return "\n".join(lines) + "\n"


def overrides(set: Optional[Mapping[str, Any]]) -> list[str]:
    return [f"{key}={toml_value(value)}" for key, value in (set or {}).items()]


def check(config: PathLike, set: Optional[Mapping[str, Any]] = None) -> pathlib.Path:
    """`ffmpc check CONFIG`: builds everything the config names without running; raises
    ffmpc.Error listing every error (file, line, key). Returns the config's path."""
    return pathlib.Path(_ffmpc._check(str(config), overrides(set)))


def run(config: PathLike, set: Optional[Mapping[str, Any]] = None,
        out: Optional[PathLike] = None,
        progress: Optional[Callable[[float, float], None]] = None) -> Run:
    """`ffmpc run CONFIG --set key=value ... --out OUT`: one closed-loop experiment.

    config: a file, or the name of a shipped config ("polishing_force_feedback").
    set: overrides, {"plant.duration": 2.0, "controller.horizon": 8}.
    out: the result folder (default: runs/<config>-<UTC time>/, as the command).
    progress: called about 100 times with (simulated time, duration), with the GIL held.
    The loop runs with the GIL released. Ctrl-C ends it with the files flushed, then raises
    KeyboardInterrupt; an exception in `progress` ends it too and is raised."""
    result = _ffmpc._run(str(config), overrides(set), "" if out is None else str(out), progress)
    if result["interrupted"]:
        raise KeyboardInterrupt(f"ffmpc.run interrupted; {result['folder']} holds what ran")
    return load_run(result["folder"])


def read_csv(path: pathlib.Path) -> np.ndarray:
    """A CSV file of numbers with a header line as a structured array of float64 columns."""
    with path.open(newline="") as f:
        header = next(csv.reader(f), None)
        body = f.read()
    if header is None:
        raise ValueError(f"{path}: empty (no header line)")
    rows = (np.loadtxt(io.StringIO(body), delimiter=",", ndmin=2) if body.strip()
            else np.empty((0, len(header))))
    if rows.shape[1] != len(header):
        raise ValueError(f"{path}: {rows.shape[1]} values per row, {len(header)} columns")
    table = np.empty(rows.shape[0], dtype=[(name, np.float64) for name in header])
    for i, name in enumerate(header):
        table[name] = rows[:, i]
    return table


def load_run(folder: PathLike) -> Run:
    """A result folder of `ffmpc run` (or of one run of a study that kept its log)."""
    folder = pathlib.Path(folder)
    summary_path = folder / "summary.json"
    if not summary_path.is_file():
        raise _ffmpc.Error(f"{folder}: not a run folder (no summary.json)")
    with summary_path.open() as f:
        summary = json.load(f)
    timing = folder / "timing.csv"
    config = folder / "config.toml"
    return Run(folder=folder, summary=summary, log=read_csv(folder / "log.csv"),
               timing=read_csv(timing) if timing.is_file() else None,
               config=tomllib.loads(config.read_text()) if config.is_file() else {})


@dataclasses.dataclass
class Study:
    """A study's result folder, read: `summary` is study.json (its "runs" one entry per run with
    its metrics), `tables` tables.md's text, `runs` the folders of the runs that kept their log,
    read as load_run reads them (keep_logs=True)."""
    folder: pathlib.Path
    summary: dict
    tables: str
    runs: dict


def study(config: PathLike, set: Optional[Mapping[str, Any]] = None,
          out: Optional[PathLike] = None, threads: int = 0, keep_logs: bool = False,
          progress: str = "auto") -> Study:
    """`ffmpc study CONFIG --set ... --out OUT --threads N [--keep-logs]`: the study of the
    config's [study], its runs in parallel on `threads` workers (0: study.threads, else every
    core), printing as the command does (progress: "auto", "bar", "lines" or "none"). Raises
    ffmpc.Error when the study fails, its message and its `errors` (a list) the study's errors
    (bad input, each failed run's `failed: NAME: error`); KeyboardInterrupt on Ctrl-C (the
    finished runs are kept: `ffmpc study --resume OUT` runs the rest)."""
    result = _ffmpc._study(str(config), overrides(set), "" if out is None else str(out),
                           int(threads), bool(keep_logs), progress)
    if result["interrupted"]:
        raise KeyboardInterrupt(f"ffmpc.study interrupted; {result['folder']} holds what ran")
    if result["exit_code"] != 0:
        error = _ffmpc.Error(f"ffmpc.study: the study in {result['folder']} failed (exit code "
                             f"{result['exit_code']}):\n" + "\n".join(result["errors"]))
        error.errors = list(result["errors"])
        raise error
    return load_study(result["folder"])


def load_study(folder: PathLike) -> Study:
    """A result folder of `ffmpc study` (or of ffmpc.study)."""
    folder = pathlib.Path(folder)
    path = folder / "study.json"
    if not path.is_file():
        raise _ffmpc.Error(f"{folder}: not a study folder (no study.json)")
    with path.open() as f:
        summary = json.load(f)
    tables = folder / "tables.md"
    runs = {}
    runs_dir = folder / "runs"
    if runs_dir.is_dir():
        for run_dir in sorted(runs_dir.iterdir()):
            if (run_dir / "summary.json").is_file() and (run_dir / "log.csv").is_file():
                runs[run_dir.name] = load_run(run_dir)
    return Study(folder=folder, summary=summary,
                 tables=tables.read_text() if tables.is_file() else "", runs=runs)
