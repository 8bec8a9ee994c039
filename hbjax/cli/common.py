"""Shared CLI pieces: model parameters as options, output folders, the JSON summary."""

from __future__ import annotations

import inspect
import json
import sys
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


def branch_summary(branch, seconds: float, dof: int = 0) -> dict:
    amp = branch.amplitude(dof)
    k = int(np.argmax(amp))
    from ..plot import _event_amplitude

    return {
        "points": int(branch.n_points),
        "peak": {"omega": float(branch.omega[k]), "amplitude": float(amp[k])},
        "folds": [{"omega": e.omega, "amplitude": _event_amplitude(branch, e, dof, "amplitude")} for e in branch.folds()],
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
