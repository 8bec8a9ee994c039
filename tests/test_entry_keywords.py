"""hb.frf and hb.continuation take the keywords a user sets; the step fields, chunk sizes, batching, n_time and the
former options object are still accepted as keywords and give the branch that the settings object gives."""

import inspect

import numpy as np
import pytest

import hbjax as hb
from hbjax._continuation._entry import MORE_KEYWORDS


def test_frf_signature_is_short():
    params = inspect.signature(hb.frf).parameters
    named = [p for p in params.values() if p.kind != inspect.Parameter.VAR_KEYWORD]
    assert len(named) <= 17 and not set(MORE_KEYWORDS) & set(params)
    assert len(inspect.signature(hb.continuation).parameters) <= 14


def test_former_keywords_give_the_settings_objects_branch():
    m = hb.models.duffing(0.05, 0.5, 0.1)
    a = hb.frf(m, omega=(0.5, 2.0), harmonics=1, ds=0.02, ds_max=0.1, chunk=32, max_events=4, n_time=16,
               batching="map", warn=False)
    b = hb.frf(m, omega=(0.5, 2.0), harmonics=1, palc=hb.PALC(ds=0.02, ds_max=0.1), chunk=32, max_events=4,
               n_time=16, warn=False)
    assert a.n_points == b.n_points > 10 and np.array_equal(np.asarray(a.y), np.asarray(b.y))
    # every point against the one-harmonic closed form of the Duffing FRF (harmonics 0, 1; c0 = 0):
    # ((1 - ω² + ¾γA²)² + (2ζω)²) A² = F², A = |c1 − i s1|
    y = np.asarray(a.y)
    A, w = np.hypot(y[:, 1], y[:, 2]), y[:, -1]
    assert np.max(np.abs(((1 - w**2 + 0.75 * 0.5 * A**2) ** 2 + (2 * 0.05 * w) ** 2) * A**2 - 0.1**2)) < 1e-12
    assert len([e for e in a.events if e.kind == "fold"]) == 2
    with pytest.raises(TypeError, match="unexpected keyword argument 'dss'"):
        hb.frf(m, omega=(0.5, 2.0), harmonics=1, dss=0.1)
    with pytest.raises(TypeError, match="unexpected keyword argument 'n_time'"):
        hb.continuation(m, "force", hb.solve(m, omega=1.0, harmonics=1), (0.0, 1.0), n_time=16)
