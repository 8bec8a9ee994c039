"""Draw the figures of the docs gallery into docs/gallery/ (small settings: a few minutes on a laptop).

Run by hand after a change that moves a figure: ``python docs/make_gallery.py``. The captions are in
docs/gallery/captions.json; the docs build lists every PNG there (docs/hooks.py).
"""

from __future__ import annotations

import shutil
import subprocess
import sys
import tempfile
from functools import partial
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import hbjax as hb  # noqa: E402
from hbjax.models.tmd import den_hartog, nishihara_asami  # noqa: E402

OUT = Path(__file__).resolve().parent / "gallery"
DPI = 110


def duffing() -> None:
    branch = hb.stability(hb.frf(hb.models.duffing(zeta=0.05, gamma=0.5, force=0.1), omega=(0.5, 2.0), harmonics=5))
    fig = hb.plot.frf(branch)
    fig.savefig(OUT / "duffing_frf.png", dpi=DPI, bbox_inches="tight")
    plt.close(fig)


def griffin() -> None:
    with tempfile.TemporaryDirectory() as tmp:
        hb.studies.griffin.fig83_family(tmp, harmonics=3)
        shutil.copy(Path(tmp) / "griffin_fig83.png", OUT / "griffin_fig83.png")


def tmd() -> None:
    mu = 0.05
    fig, ax = plt.subplots(figsize=(6, 4))
    for (f, z), label in ((den_hartog(mu), "Den Hartog (fixed points)"), (nishihara_asami(mu)[:2], "exact H∞ optimum")):
        b = hb.frf(hb.models.tuned_mass_damper(mu=mu, f=f, zeta=z), omega=(0.7, 1.3), harmonics=1, max_points=1500,
                   ds_max=0.5)
        assert b.ok, b.status
        ax.plot(b.omega, b.harmonic_amplitude(0, 1), label=f"{label}: f = {f:.5f}, ζ = {z:.5f}")
    ax.set_xlabel("ω / ω_p")
    ax.set_ylabel("|x1| / (F/k)")
    ax.set_title(f"Tuned-mass damper, μ = {mu}", fontsize=10)
    ax.legend(fontsize=8)
    fig.savefig(OUT / "tmd_equal_peaks.png", dpi=DPI, bbox_inches="tight")
    plt.close(fig)


def coulomb() -> None:
    with tempfile.TemporaryDirectory() as tmp:
        subprocess.run([sys.executable, "-c", "from hbjax.cli import main; raise SystemExit(main())", "coulomb",
                        "stops-map", "--out", tmp, "--n-beta", "24", "--n-omega", "24", "--omega-min", "0.1",
                        "--omega-max", "1.5"], check=True)
        shutil.copy(Path(tmp) / "stops_map.png", OUT / "coulomb_stops_map.png")


def wedge_griffin() -> None:
    """The Griffin damper on a 45° wedge whose normal load 2.2 + x opens at resonance (tests/test_contact_liftoff.py):
    the first-harmonic amplitude and the lift-off fraction along Ω. Stability by Hill's method with the exponents
    of smallest imaginary part (``sorting="imag"``): the default spectral-centroid sorting marks the stick-slip
    start (Ω < 1.09) unstable, where the Newmark period map's multipliers are 0.07–0.36 (tests/contact_reference.py)."""
    el = hb.elements.contact([1.0], [1.0], kt=1.5, kn=1.0, mu=0.5, n0=2.2)
    model = hb.Model(M=1.0, C=0.1, K=1.0, force=0.0, force_sin=1.0, elements=[el])
    branch = hb.stability(hb.frf(model, omega=(1.0, 2.2), harmonics=7), sorting="imag")
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(6.4, 6.0), sharex=True)
    hb.plot.frf(branch, measure="h1", ax=top)
    top.set_xlabel("")
    hb.plot.frf(branch, measure=partial(hb.elements.liftoff_fraction, el), ax=bottom, events=False,
                ylabel="lift-off fraction (N = 0)")
    top.set_title("Griffin damper on a wedge: N = max(0, 2.2 + x), k_t = 1.5, μ = 0.5, ζ = 0.05, H = 7", fontsize=9)
    fig.savefig(OUT / "griffin_wedge_liftoff.png", dpi=DPI, bbox_inches="tight")
    plt.close(fig)


if __name__ == "__main__":
    OUT.mkdir(exist_ok=True)
    np.set_printoptions(precision=4)
    for draw in (duffing, tmd, griffin, wedge_griffin, coulomb):
        print("drawing", draw.__name__, flush=True)
        draw()
