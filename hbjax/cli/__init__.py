"""The ``hbjax`` command. Each subcommand lives in its own module with a ``register(subparsers)``.

No numerics here: parse, validate, call the library, write files.
"""

from __future__ import annotations

import argparse
import importlib
import sys

#: modules under hbjax.cli, each adding one top-level subcommand
SUBCOMMANDS = ("frf", "demo", "coulomb", "ring", "optimise")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="hbjax", description="Harmonic balance and continuation in JAX")
    parser.add_argument("--version", action="version", version=f"hbjax {_version()}")
    sub = parser.add_subparsers(dest="command", required=True)
    for name in SUBCOMMANDS:
        importlib.import_module(f"hbjax.cli.{name}").register(sub)
    return parser


def _version() -> str:
    from .. import __version__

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


if __name__ == "__main__":
    raise SystemExit(main())
