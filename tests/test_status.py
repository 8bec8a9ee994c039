"""One status vocabulary: RESULTS and the periphery's enumerations are subclasses of one base (hbjax._results.Status)
with .ok, .label and .message; the compiled code's integer constants are the members' values."""

import pytest

from hbjax._results import RESULTS, Status
from hbjax._stability import _saltation
from hbjax.sweep.jobs import COULOMB_LABELS
from hbjax.timeint import smooth
from hbjax.timeint.coulomb import exact, shooting


@pytest.mark.parametrize("cls, ok", [(RESULTS, {0, 11, 12, 13}), (smooth.SteadyStatus, {0}),
                                     (shooting.CoulombStatus, {0}), (exact.MarchStatus, {0}),
                                     (_saltation.SaltationStatus, {0})])
def test_every_vocabulary_is_a_status(cls, ok):
    assert issubclass(cls, Status)
    assert {int(m) for m in cls if m.ok} == ok
    for m in cls:
        assert m.label == m.name.lower() and isinstance(m.message, str) and m.message
        if not m.ok and m.name != "RUNNING":  # a failure says what happened (more than its name)
            assert len(m.message) > 20 and m.message != m.label


def test_the_compiled_constants_are_the_members():
    assert (shooting.OK, shooting.NO_ORBIT, shooting.UNBOUNDED, shooting.UNSTABLE, shooting.MULTI_PERIODIC,
            shooting.MAX_ITER) == tuple(range(6))
    assert shooting.CoulombStatus(2).message == shooting.MESSAGES[2] and "unbounded" in shooting.MESSAGES[2]
    assert {k: shooting.CoulombStatus(k).label for k in COULOMB_LABELS} == COULOMB_LABELS
    assert (exact.STATUS_OK, exact.STATUS_MAX_CYCLES, exact.STATUS_MAX_ITER) == tuple(exact.MarchStatus)
    assert (_saltation.STATUS_OK, _saltation.STATUS_EVENTS, _saltation.STATUS_NONFINITE) == (0, 1, 2)
    assert all(type(c) is int for c in (shooting.OK, exact.STATUS_OK, _saltation.STATUS_NONFINITE))
