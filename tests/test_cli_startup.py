"""The quick CLI commands import only what they use: no matplotlib (unless --plot), diffrax, optax or tqdm
in a process that ran ``hbjax frf``, and ``--timings`` accounts for the run. (scipy is not on the list:
jaxlib's CPU LAPACK kernels take their routines from scipy, so any JAX program with a linear solve loads it.)"""

import json
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
HEAVY = ("matplotlib", "diffrax", "optax", "tqdm", "equinox", "optimistix", "lineax")

SCRIPT = r"""
import json, sys
from hbjax.cli import main
rc = main(sys.argv[2:])
print(json.dumps({"rc": rc, "loaded": [m for m in json.loads(sys.argv[1]) if m in sys.modules]}))
"""


def test_frf_imports_nothing_it_does_not_use(tmp_path):
    env = {**os.environ, "PYTHONPATH": str(ROOT), "HBJAX_CACHE_DIR": str(tmp_path / "cache" / "jax")}
    args = ["frf", "duffing", "--harmonics", "3", "--out", str(tmp_path / "out"), "--json", "--timings"]
    out = subprocess.run([sys.executable, "-c", SCRIPT, json.dumps(HEAVY), *args], env=env, capture_output=True,
                         text=True, timeout=600)
    assert out.returncode == 0, out.stderr[-2000:]
    result = json.loads(out.stdout.strip().splitlines()[-1])
    assert result == {"rc": 0, "loaded": []}
    # --timings: the phases on stderr, and the compiled programs of this first run were compiled, not loaded
    assert "continuation (hb.frf)" in out.stderr and "branch.csv" in out.stderr
    assert " 0 loaded from " in out.stderr and not (tmp_path / "out" / "frf.png").exists()
