"""Peaks that never lie: a peak taken from a branch that never reached its bound carries the branch's status (and
``throw=True`` raises); a complete branch gives a converged peak equal to the closed-form single-harmonic one."""

import numpy as np
import pytest

import hbjax as hb
from hbjax import RESULTS


def duffing():
    return hb.models.duffing(zeta=0.05, gamma=0.5, force=0.1)


def test_complete_branch_gives_a_converged_peak():
    """H = 1, Duffing x'' + 0.1 x' + x + 0.5 x³ = 0.1 cos Ωt: the single-harmonic response
    a²[(1 − Ω² + ¾γa²)² + (2ζΩ)²] = F² peaks (∂/∂Ω = 0) where 1 − Ω² + ¾γa² = 2ζ², so F = 2ζa·√(Ω² + ζ²)."""
    m = duffing()
    br = hb.frf(m, omega=(0.5, 2.0), harmonics=1)
    assert br.ok
    pk = hb.studies.peak(m, omega=(0.5, 2.0), harmonics=1, measure="h1", branch=br)
    assert int(pk.status) == RESULTS.CONVERGED
    a = float(pk.amplitude)
    om2 = 1 - 2 * 0.05 ** 2 + 0.75 * 0.5 * a ** 2
    assert abs(0.1 - 2 * 0.05 * a * np.sqrt(om2 + 0.05 ** 2)) <= 1e-8 * 0.1
    assert abs(float(pk.omega) ** 2 - om2) <= 1e-8


def test_broken_branch_carries_its_status():
    m = duffing()
    # the same branch, as if its continuation had stopped early (a step collapse past the peak)
    br = hb.frf(m, omega=(0.5, 2.0), harmonics=1).replace(status=RESULTS.STEP_COLLAPSED)
    assert not br.ok
    with pytest.warns(RuntimeWarning, match="no continuation reached the bound"):
        pk = hb.studies.peak(m, omega=(0.5, 2.0), harmonics=1, measure="h1", branch=br)
    assert int(pk.status) == int(br.status) != RESULTS.CONVERGED
    with pytest.raises(hb.HBError, match="no continuation reached the bound"):
        hb.studies.peak(m, omega=(0.5, 2.0), harmonics=1, measure="h1", branch=br, throw=True)
