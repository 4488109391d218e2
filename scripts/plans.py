#!/usr/bin/python3
"""Read plans.bin, the MPC's prediction of every solve of a run ([log] plans = true;
docs/run_files.md): a JSON header line, then one record of little-endian float64 per solve.

    header, plans = read_plans("runs/R/plans.bin")   # or the run folder
    plans.shape == (solves, header["nodes"], len(node_columns(header)))
    plans[i, k, node_columns(header).index("lambda_z")]   # solve i's force at node k

Each record's leading `t` (the plan's start time) equals its node 0's `time`, so the array keeps
the node columns only. A trailing partial record (a run that crashed while writing it) is
dropped with a message on stderr.

    python3 scripts/plans.py RUN_DIR [--solve I]   # a summary, or one solve's nodes
"""
from __future__ import annotations

import argparse
import json
import pathlib
import sys
from typing import Callable, Union

import numpy as np

FORMAT = "ffmpc-plans"
VERSION = 1
PathLike = Union[str, pathlib.Path]


def node_columns(header: dict) -> list[str]:
    """The columns of one node: time, p_x, p_y, p_z, lambda_x, lambda_y, lambda_z, q_0 .."""
    return (["time", "p_x", "p_y", "p_z", "lambda_x", "lambda_y", "lambda_z"]
            + [f"q_{i}" for i in range(header["nq"])])


def plans_path(path: PathLike) -> pathlib.Path:
    """plans.bin itself, or the one in a run folder."""
    p = pathlib.Path(path)
    return p / "plans.bin" if p.is_dir() else p


def _check_header(header: dict, name: str) -> None:
    if not isinstance(header, dict) or header.get("format") != FORMAT:
        raise ValueError(f"{name}: not a plans file (the header's format is not '{FORMAT}')")
    if header.get("version") != VERSION:
        raise ValueError(f"{name}: plans format version {header.get('version')}; this reader "
                         f"reads version {VERSION}")
    nodes, nq, r = header["nodes"], header["nq"], header["record_doubles"]
    if r != 1 + nodes * (7 + nq):
        raise ValueError(f"{name}: record_doubles = {r}, but nodes = {nodes} and nq = {nq} "
                         f"make records of {1 + nodes * (7 + nq)} doubles")
    expected = ["t"] + [f"{c}_{k}" for k in range(nodes) for c in node_columns(header)]
    if header.get("record") != expected:
        raise ValueError(f"{name}: the header's record names are not t, time_0, p_x_0, ...")


def read_plans(path: PathLike, on_partial: Callable[[str], None] | None = None
               ) -> tuple[dict, np.ndarray]:
    """The header (dict) and the records as a (solves, nodes, 7 + nq) float64 array."""
    p = plans_path(path)
    data = p.read_bytes()
    end = data.find(b"\n")
    if end < 0:
        raise ValueError(f"{p}: no header line")
    try:
        header = json.loads(data[:end])
    except json.JSONDecodeError as e:
        raise ValueError(f"{p}: the header line is not JSON: {e}") from None
    _check_header(header, str(p))
    body = memoryview(data)[end + 1:]
    record_bytes = 8 * header["record_doubles"]
    solves, partial = divmod(len(body), record_bytes)
    if partial:
        message = (f"{p}: dropped a trailing partial record ({partial} of {record_bytes} bytes): "
                   "the run stopped while writing it")
        (on_partial or (lambda m: print(m, file=sys.stderr)))(message)
    records = np.frombuffer(body[:solves * record_bytes], dtype="<f8")
    records = records.reshape(solves, header["record_doubles"])
    plans = records[:, 1:].reshape(solves, header["nodes"], 7 + header["nq"])
    return header, plans.astype(np.float64, copy=False)


def summary(header: dict, plans: np.ndarray) -> str:
    cols = node_columns(header)
    lines = [f"formulation {header['formulation']}, contact frame {header['contact_frame']}, "
             f"{header['nodes']} nodes, nq {header['nq']}, "
             f"{8 * header['record_doubles']} bytes per solve",
             f"{plans.shape[0]} solves"]
    if plans.shape[0] > 0:
        t = plans[:, 0, cols.index("time")]
        span = plans[:, -1, cols.index("time")] - t
        fz = plans[:, :, cols.index("lambda_z")]
        lines[-1] += (f", t from {t[0]:.4f} to {t[-1]:.4f} s, "
                      f"horizon {span.min():.4f} .. {span.max():.4f} s")
        lines.append(f"predicted lambda_z: {fz.min():.3f} .. {fz.max():.3f} N")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description="Summarise a run's plans.bin")
    parser.add_argument("path", help="a run folder or its plans.bin")
    parser.add_argument("--solve", type=int, help="print the nodes of this solve (0-based)")
    args = parser.parse_args(argv)
    try:
        header, plans = read_plans(args.path)
    except (OSError, ValueError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    if args.solve is None:
        print(summary(header, plans))
        return 0
    if not 0 <= args.solve < plans.shape[0]:
        print(f"error: --solve {args.solve}: the file has {plans.shape[0]} solves",
              file=sys.stderr)
        return 2
    cols = node_columns(header)
    print("node " + " ".join(f"{c:>12}" for c in cols))
    for k, row in enumerate(plans[args.solve]):
        print(f"{k:4d} " + " ".join(f"{v:12.6g}" for v in row))
    return 0


if __name__ == "__main__":
    sys.exit(main())
