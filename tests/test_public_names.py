"""Every public name of hbjax before the package was restructured (issue 28; the table ``public_names.json`` was
read from the syntax trees of main at 5e82812) still resolves: at its module path, importing it either works
silently or forwards with one DeprecationWarning naming the new home, and a second read does not warn again."""

import importlib
import json
import re
import sys
import warnings
from pathlib import Path

import pytest

TABLE = json.loads((Path(__file__).parent / "public_names.json").read_text())["modules"]


def _read(module: str, names):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        mod = importlib.import_module(module)
        values = {n: getattr(mod, n) for n in names}
    return mod, values, [w for w in caught if issubclass(w.category, DeprecationWarning)]


def test_the_table_is_the_whole_former_surface():
    assert len(TABLE) == 65 and sum(map(len, TABLE.values())) == 464
    assert {"solve", "frf", "NewtonStatus", "monodromy"} <= set(TABLE["hbjax"])


@pytest.mark.parametrize("module", sorted(TABLE))
def test_former_public_names_resolve(module):
    names = TABLE[module]
    mod, values, warned = _read(module, names)
    for w in warned:  # a forward says where the name went
        assert re.search(r"deprecated; (use|import) (hb|hbjax)\.\w", str(w.message)), str(w.message)
    # read again: nothing warns twice
    _, again, warned_again = _read(module, names)
    assert warned_again == [] and all(again[n] is values[n] for n in names)


def test_a_former_name_warns_once_with_its_replacement():
    import hbjax.studies as studies

    studies.__dict__.pop("griffin", None)
    sys.modules.pop("hbjax.studies.griffin", None)
    with pytest.warns(DeprecationWarning, match=r"hbjax\.studies\.griffin is deprecated; use hbjax\.thesis\.ch8_griffin"):
        first = studies.griffin
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert studies.griffin is first
    assert first is importlib.import_module("hbjax.thesis.ch8_griffin.study")


@pytest.mark.parametrize("alias, target", [("NewtonStatus", "RESULTS"), ("BranchStatus", "RESULTS"),
                                           ("NewtonOptions", "Newton")])
def test_aliases_are_out_of_all_and_warn_once(alias, target):
    import hbjax as hb

    assert alias not in hb.__all__ and target in hb.__all__
    hb.__dict__.pop(alias, None)
    with pytest.warns(DeprecationWarning, match=rf"hbjax\.{alias} is deprecated; use hb\.{target}"):
        value = getattr(hb, alias)
    assert value is getattr(hb, target)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert getattr(hb, alias) is value
