"""Shared CLI pieces: model parameters as options, output folders, the JSON summary, ``--timings``."""

from __future__ import annotations

import contextlib
import inspect
import json
import os
import sys
import time
from pathlib import Path

import numpy as np


def add_model_params(parser, constructor) -> list[str]:
    """Add ``--kd-over-k VALUE`` style options for every numeric keyword of ``constructor``."""
    names = []
    for name, p in inspect.signature(constructor).parameters.items():
        if isinstance(p.default, bool) or not isinstance(p.default, (int, float)):
            continue
        parser.add_argument("--" + name.replace("_", "-"), dest=name, type=float, default=p.default,
                            help=f"model parameter {name} (default {p.default})")
        names.append(name)
    return names


def model_parsers(sub, command: str, help: str, names, run):
    """``hbjax COMMAND MODEL [--PARAM VALUE ...]``: one subparser per constructor of ``hbjax.models``.

    Each model's parser gets the constructor's numeric parameters as options and ``run`` as its
    action; returns the parsers, for the options the command adds.
    """
    from .. import models

    msub = sub.add_parser(command, help=help).add_subparsers(dest="model", required=True)
    parsers = []
    for name in names:
        constructor = getattr(models, name, None)
        if constructor is None:
            continue
        mp = msub.add_parser(name, help=(constructor.__doc__ or "").strip().splitlines()[0])
        mp.set_defaults(param_names=add_model_params(mp, constructor), constructor=constructor, run=run)
        parsers.append(mp)
    return parsers


def command_group(sub, command: str, help: str):
    """``hbjax COMMAND ACTION ...``: the subparsers of a command made of several actions."""
    return sub.add_parser(command, help=help).add_subparsers(dest=f"{command}_command", required=True)


def out_dir(path) -> Path:
    d = Path(path)
    d.mkdir(parents=True, exist_ok=True)
    return d


def add_output_options(parser, default_out: str) -> None:
    """``--out DIR``, ``--json`` and ``--timings``: the options every subcommand shares."""
    parser.add_argument("--out", default=default_out, help=f"output folder (default {default_out})")
    parser.add_argument("--json", action="store_true", help="print a JSON summary on stdout")
    parser.add_argument("--timings", action="store_true",
                        help="print where the time went (start-up, compiled-program loads, compute, files) on stderr")


def branch_summary(branch, seconds: float, dof: int = 0) -> dict:
    from ..plot.frf import event_measure  # (no matplotlib: the measure the figure marks)

    amp = branch.amplitude(dof)
    k = int(np.argmax(amp))
    folds = branch.folds()
    fold_amp = event_measure(branch, folds, dof, "amplitude")
    return {
        "points": int(branch.n_points),
        "peak": {"omega": float(branch.omega[k]), "amplitude": float(amp[k])},
        "folds": [{"omega": e.omega, "amplitude": float(a)} for e, a in zip(folds, fold_amp)],
        "status": "ok" if branch.ok else branch.status.name.lower(),
        "seconds": round(seconds, 4),
    }


def emit_json(obj) -> None:
    json.dump(obj, sys.stdout)
    sys.stdout.write("\n")


def report(args, summary: dict, line: str) -> None:
    """A command's result on stdout: ``summary`` as one JSON line with ``--json``, else ``line``."""
    if args.json:
        emit_json(summary)
    else:
        print(line)


class Timings:
    """Wall time per phase of one command (``with timings.phase("frf"): ...``), printed by ``--timings``.

    The first row is the process's start-up (interpreter, ``import jax``/``hbjax``, argument parsing),
    read from the kernel's process start time where available; compiled-program loads and compiles
    come from :data:`hbjax._aot.STATS`.
    """

    def __init__(self):
        self.t0 = time.perf_counter()
        self.startup = _process_age()
        self.phases: list[tuple[str, float]] = []

    @contextlib.contextmanager
    def phase(self, name: str):
        t = time.perf_counter()
        try:
            yield
        finally:
            self.phases.append((name, time.perf_counter() - t))

    def report(self, file=None) -> None:
        from .. import _aot

        file = file or sys.stderr
        rows = [("start-up (python, import jax/hbjax, parse)", self.startup)] if self.startup is not None else []
        rows += self.phases
        total = (self.startup or 0.0) + time.perf_counter() - self.t0
        print("timings (wall seconds):", file=file)
        for name, sec in rows:
            print(f"  {name:<44s} {sec:8.3f}", file=file)
        print(f"  {'total':<44s} {total:8.3f}", file=file)
        st = _aot.STATS
        if st:
            print(f"  compiled programs: {int(st.get('hits', 0))} loaded from {_aot.store_dir()} in "
                  f"{st.get('load_s', 0.0):.3f} s, {int(st.get('misses', 0))} compiled in {st.get('compile_s', 0.0):.3f} s, "
                  f"run {st.get('run_s', 0.0):.3f} s", file=file)


def _process_age() -> float | None:
    """Seconds since this process started (Linux /proc), or None elsewhere."""
    try:
        with open(f"/proc/{os.getpid()}/stat") as fh:
            start_ticks = float(fh.read().rsplit(")", 1)[1].split()[19])
        with open("/proc/uptime") as fh:
            uptime = float(fh.read().split()[0])
        return max(uptime - start_ticks / os.sysconf("SC_CLK_TCK"), 0.0)
    except (OSError, ValueError, IndexError):
        return None
