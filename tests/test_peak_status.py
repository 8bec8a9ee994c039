"""Peaks that never lie: a peak taken from a branch that never reached its bound carries the branch's status (and
``throw=True`` raises); a complete branch gives a converged peak equal to the closed-form single-harmonic one."""

import numpy as np
import pytest

import hbjax as hb
from hbjax import RESULTS


def duffing():
    return hb.models.duffing(zeta=0.05, gamma=0.5, force=0.1)


def test_complete_branch_gives_a_converged_peak():
    """H = 1, Duffing x'' + 0.1 x' + x + 0.5 x³ = 0.1 cos Ωt: the single-harmonic peak a solves
    (ζ-balance at the backbone) F = 2ζΩa with Ω² = 1 + ¾γa², the closed form of Krack & Gross (2019) §3."""
    m = duffing()
    br = hb.frf(m, omega=(0.5, 2.0), harmonics=1)
    assert br.ok
    pk = hb.studies.peak(m, omega=(0.5, 2.0), harmonics=1, measure="h1", branch=br)
    assert int(pk.status) == RESULTS.CONVERGED
    a = float(pk.amplitude)
    om = np.sqrt(1 + 0.75 * 0.5 * a ** 2)
    assert abs(0.1 - 2 * 0.05 * om * a) <= 1e-6 * 0.1


def test_broken_branch_carries_its_status():
    m = duffing()
    # a step that can neither grow nor shrink (ds = ds_min = ds_max) cannot turn the fold: the branch stops there
    br = hb.frf(m, omega=(0.5, 2.0), harmonics=1, ds=0.6, ds_min=0.6, ds_max=0.6, warn=False)
    assert not br.ok
    with pytest.warns(RuntimeWarning, match="no continuation reached the bound"):
        pk = hb.studies.peak(m, omega=(0.5, 2.0), harmonics=1, measure="h1", branch=br)
    assert int(pk.status) == int(br.status) != RESULTS.CONVERGED
    with pytest.raises(hb.HBError, match="no continuation reached the bound"):
        hb.studies.peak(m, omega=(0.5, 2.0), harmonics=1, measure="h1", branch=br, throw=True)
