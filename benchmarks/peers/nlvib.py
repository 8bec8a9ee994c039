"""Running a script against NLvib (Krack & Gross 2019) under GNU Octave, for the NLvib peer drivers.

NLvib is not part of hbjax: ``$NLVIB_DIR`` must point at a checkout of github.com/maltekrack/NLvib. Its ``SRC``
is copied to a temporary folder with ``optimset(@fsolve)`` replaced by ``optimset('fsolve')``, the one change it
needs under Octave. A script prints ``RESULT n t_warm t_first [...]`` and one line ``KEY v1 v2 ...`` per array.
"""

import os
import re
import shutil
import subprocess
import tempfile
from pathlib import Path


def run(script: str, name: str, arrays, *, root=None, edit=None, **values) -> dict:
    """Run ``script`` (formatted with ``src`` = NLvib's copied SRC and ``values``) in Octave; returns
    ``{"result": [floats after RESULT], KEY: [floats] for KEY in arrays}`` or ``{"error": ...}``. ``root``: the
    NLvib checkout (default ``$NLVIB_DIR``); ``edit``: a function called with the copied SRC folder (more Octave
    patches, e.g. the PEACE branch's ``optimoptions``)."""
    src0 = Path(root or os.environ.get("NLVIB_DIR", "")) / "SRC"
    if not src0.is_dir():
        return {"error": "NLVIB_DIR does not point at an NLvib checkout"}
    if shutil.which("octave") is None:
        return {"error": "octave not found"}
    with tempfile.TemporaryDirectory() as tmp:
        src = Path(tmp) / "SRC"
        shutil.copytree(src0, src)
        sc = src / "solve_and_continue.m"
        sc.write_text(sc.read_text().replace("optimset(@fsolve)", "optimset('fsolve')"))
        if edit is not None:
            edit(src)
        path = Path(tmp) / f"{name}.m"
        path.write_text(script.format(src=src, **values))
        out = subprocess.run(["octave", "--no-gui", "--quiet", str(path)], capture_output=True, text=True, cwd=tmp)
    text = out.stdout
    m = re.search(r"^RESULT (.*)$", text, re.M)
    if not m:
        return {"error": "octave failed", "stderr": out.stderr[-2000:], "stdout": text[-2000:]}
    parsed = {"result": [float(v) for v in m.group(1).split()]}
    for key in arrays:
        parsed[key] = [float(v) for v in re.search(rf"^{key} (.*)$", text, re.M).group(1).split()]
    return parsed
