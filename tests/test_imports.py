"""Every module of the package imports (the fast lane's floor: ``make test-fast`` leaves out the slow studies,
but each module, the thesis's chapters and the former paths included, is still loaded once), and every former
module path forwards to its new home with one DeprecationWarning."""

import importlib
import pkgutil
import warnings

import pytest

import hbjax

MODULES = sorted(m.name for m in pkgutil.walk_packages(hbjax.__path__, "hbjax.") if not m.name.endswith("__main__"))

#: former module path -> its new home
FORMER = {
    "hbjax.elements.jenkins_aft": "hbjax.elements.jenkins._aft",
    "hbjax.elements.jenkins_base": "hbjax.elements.jenkins._base",
    "hbjax.timeint.coulomb_exact": "hbjax.timeint.coulomb.exact",
    "hbjax.timeint.coulomb_newmark": "hbjax.timeint.coulomb.newmark",
    "hbjax.timeint.coulomb_shooting": "hbjax.timeint.coulomb.shooting",
    "hbjax.studies.griffin": "hbjax.thesis.ch8_griffin.study",
    "hbjax.studies.snaking_steps": "hbjax.thesis.ch9_ring.snaking_steps",
    "hbjax.studies.reproduction.core": "hbjax.thesis.registry",
    "hbjax.studies.reproduction.coulomb_claims": "hbjax.thesis.ch7_coulomb.claims",
    "hbjax.studies.reproduction.griffin_claims": "hbjax.thesis.ch8_griffin.claims",
    "hbjax.studies.reproduction.griffin_peaks": "hbjax.thesis.ch8_griffin.peaks",
    "hbjax.studies.reproduction.ring_claims": "hbjax.thesis.ch9_ring.claims",
    "hbjax.studies.reproduction.ring_pairs": "hbjax.thesis.ch9_ring.pairs",
}


def test_every_module_imports():
    assert len(MODULES) > 100 and "hbjax.thesis.ch9_ring.study" in MODULES
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        loaded = [importlib.import_module(name) for name in MODULES]
    assert all(m is not None for m in loaded)


@pytest.mark.parametrize("former", sorted(FORMER))
def test_a_former_module_path_is_its_new_home(former):
    import sys

    sys.modules.pop(former, None)
    with pytest.warns(DeprecationWarning, match=FORMER[former].replace(".", r"\.")):
        module = importlib.import_module(former)
    assert module is importlib.import_module(FORMER[former])
