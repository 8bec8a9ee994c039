"""The ``hbjax`` command. Each subcommand lives in its own module with a ``register(subparsers)``.

No numerics here: parse, validate, call the library, write files.
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys

#: modules under hbjax.cli, each adding one top-level subcommand
SUBCOMMANDS = ("frf", "demo", "coulomb", "ring", "optimise", "mode", "sweep", "reproduce")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="hbjax", description="Harmonic balance and continuation in JAX")
    parser.add_argument("--version", action="version", version=f"hbjax {_version()}")
    sub = parser.add_subparsers(dest="command", required=True)
    for name in SUBCOMMANDS:
        importlib.import_module(f"hbjax.cli.{name}").register(sub)
    return parser


def _version() -> str:
    from .._config import __version__

    return __version__


def main(argv=None) -> int:
    from .._config import enable_compilation_cache

    enable_compilation_cache()
    args = build_parser().parse_args(argv)
    try:
        return int(args.run(args) or 0)
    except ValueError as err:
        print(f"hbjax: error: {err}", file=sys.stderr)
        return 2


def console() -> None:
    """The ``hbjax`` executable: :func:`main`, then exit without the interpreter's teardown.

    Releasing JAX's backends and loaded executables at interpreter exit takes a few tenths of a second,
    a fifth of a quick command; every file the command writes is closed by the time :func:`main`
    returns, so the process leaves at once (output streams flushed). Exceptions other than
    ``SystemExit`` take the normal path (traceback, teardown)."""
    try:
        code = main()
    except SystemExit as exc:  # argparse's --help and usage errors have printed already
        if isinstance(exc.code, str):
            print(exc.code, file=sys.stderr)
        code = exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 1)
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(code)


if __name__ == "__main__":
    console()
