"""The files where users work: round-trips that close, and a format version in every file hbjax saves.

- ``hb.io.load_branch`` takes the folder ``save_branch`` wrote as well as either file, and all three give back the
  saved branch exactly (arrays, events, stability, status); a file of a future schema version is refused.
- ``print(branch.status)`` / ``print(solution.status)`` say name and message, while the status stays the int of
  ``hb.RESULTS`` for comparisons, ``int()``, JSON and arrays.
- The other writers (the sweep store, the isola catalogue, the reproduction cache, the ``save_to`` chunks) write
  their format version, and refuse a version newer than this hbjax reads.

References: the branch that was saved (exact equality of every array), the messages of ``hb.RESULTS``.
"""

import json

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import hbjax as hb


@pytest.fixture(scope="module")
def branch():
    model = hb.models.duffing(zeta=0.05, gamma=0.5, force=0.1)
    return hb.stability(hb.frf(model, omega=(0.8, 1.6), harmonics=3))


def _same_branch(a: hb.Branch, b: hb.Branch):
    for name in ("y", "tangent", "iterations", "det_sign", "stable", "multipliers"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)
    assert a.status is b.status and a.basis == b.basis and a.problem.param == b.problem.param
    assert len(a.events) == len(b.events) > 0
    for ea, eb in zip(a.events, b.events):
        assert (ea.kind, ea.index, ea.omega, ea.param, ea.converged) == (eb.kind, eb.index, eb.omega, eb.param,
                                                                          eb.converged)
        np.testing.assert_array_equal(ea.y, eb.y)


def test_load_branch_takes_the_folder_save_branch_wrote(branch, tmp_path):
    paths = hb.io.save_branch(branch, tmp_path / "out")
    from_folder = hb.io.load_branch(tmp_path / "out")
    from_npz = hb.io.load_branch(paths["npz"])
    from_json = hb.io.load_branch(paths["json"])
    for loaded in (from_folder, from_npz, from_json):
        _same_branch(loaded, branch)
    assert len(branch.folds()) == 2 and branch.status == hb.RESULTS.REACHED_BOUND

    # a folder with two branches: the name picks one (as given to save_branch), none is ambiguous
    hb.io.save_branch(branch.replace(y=branch.y[:40], tangent=branch.tangent[:40], iterations=branch.iterations[:40],
                                     det_sign=branch.det_sign[:40], stable=branch.stable[:40],
                                     multipliers=branch.multipliers[:40], events=()), tmp_path / "out", name="first")
    with pytest.raises(FileNotFoundError, match=r"2 saved branches \['branch', 'first'\].*name="):
        hb.io.load_branch(tmp_path / "out")
    _same_branch(hb.io.load_branch(tmp_path / "out", name="branch"), branch)
    assert hb.io.load_branch(tmp_path / "out", name="first").n_points == 40
    (tmp_path / "empty").mkdir()
    with pytest.raises(FileNotFoundError, match="holds no saved branch"):
        hb.io.load_branch(tmp_path / "empty")
    with pytest.raises(FileNotFoundError, match="nothing.npz and nothing.json missing"):
        hb.io.load_branch(tmp_path / "nothing.npz")


def test_every_branch_file_says_its_version_and_a_future_one_is_refused(branch, tmp_path):
    paths = hb.io.save_branch(branch, tmp_path)
    arrays, meta = hb.io.load_branch_arrays(tmp_path)
    assert int(arrays["schema_version"]) == meta["schema_version"] == hb.io.SCHEMA_VERSION == 2
    meta_future = {**meta, "schema_version": hb.io.SCHEMA_VERSION + 1, "hbjax_version": "9.0"}
    paths["json"].write_text(json.dumps(meta_future))
    with pytest.raises(ValueError, match=r"schema version 3 \(written by hbjax 9.0\).*reads up to version 2"):
        hb.io.load_branch(tmp_path)
    # the NPZ of another save (its own version) beside this JSON: refused, not mixed
    paths["json"].write_text(json.dumps(meta))
    np.savez(paths["npz"], **{**arrays, "schema_version": np.int64(3)})
    with pytest.raises(ValueError, match="the .npz has schema version 3 but the .json 2"):
        hb.io.load_branch(paths["npz"])


def test_statuses_print_name_and_message_and_stay_comparable_ints(branch, capsys):
    print(branch.status)
    sol = hb.solve(hb.models.duffing(zeta=0.05, gamma=0.5, force=0.1), omega=1.2, harmonics=3)
    print(sol.status)
    assert capsys.readouterr().out.splitlines() == ["REACHED_BOUND: reached the parameter bound",
                                                    "CONVERGED: converged"]
    assert f"{branch.status}" == str(branch.status) == "REACHED_BOUND: " + hb.RESULTS.REACHED_BOUND.message
    s = branch.status
    assert s == hb.RESULTS.REACHED_BOUND and s == 11 and int(s) == 11 and f"{s:d}" == "11"
    assert json.dumps({"status": s}) == '{"status": 11}' and repr(s) == "<RESULTS.REACHED_BOUND: 11>"
    assert sol.converged and sol.status == hb.RESULTS.CONVERGED and int(np.asarray(sol.status)) == 0
    assert np.asarray([s, sol.status]).tolist() == [11, 0]
    # inside transformations the status is an array of codes, as before
    statuses = jax.vmap(lambda w: hb.solve(sol.model, w, 3, warn=False).status)(jnp.array([1.0, 1.2]))
    assert statuses.shape == (2,) and statuses.tolist() == [0, 0]
    # a failed solve prints its reason
    bad = hb.solve(sol.model, 1.2, 3, solver=hb.Newton(max_iter=1), warn=False)
    assert str(bad.status) == "MAX_ITERATIONS: " + hb.RESULTS.MAX_ITERATIONS.message


def test_sweep_store_refuses_a_future_version(tmp_path):
    from hbjax.sweep import store

    meta = {"schema_version": store.SCHEMA_VERSION, "identity": "abc", "sets": {"n_sets": 0}, "job": {"kind": "x"}}
    store.Store.open(tmp_path / "s", meta)
    assert json.loads((tmp_path / "s" / "sweep.json").read_text())["schema_version"] == store.SCHEMA_VERSION == 1
    assert len(store.load(tmp_path / "s")) == 0
    future = {**meta, "schema_version": store.SCHEMA_VERSION + 1, "hbjax_version": "9.0"}
    (tmp_path / "s" / "sweep.json").write_text(json.dumps(future))
    for attempt in (lambda: store.load(tmp_path / "s"), lambda: store.Store.open(tmp_path / "s", future)):
        with pytest.raises(ValueError, match=r"store schema version 2 \(written by hbjax 9.0\).*upgrade hbjax"):
            attempt()


def test_isola_catalogue_refuses_a_future_version(tmp_path):
    from hbjax.fourier import HarmonicBasis
    from hbjax.studies.isolas import CATALOGUE_SCHEMA, Catalogue

    cat = Catalogue(basis=HarmonicBasis((1, 3), 2, 16), param="xi1", seeds_done=[0, 1], points=7)
    path = cat.save(tmp_path)
    meta = json.loads(path.read_text())
    assert meta["schema_version"] == CATALOGUE_SCHEMA == 1 and meta["hbjax_version"] == hb.__version__
    back = Catalogue.load(tmp_path)
    assert back.basis == cat.basis and back.seeds_done == [0, 1] and back.points == 7
    del meta["schema_version"]  # a catalogue written before the version was recorded: version 1
    path.write_text(json.dumps(meta))
    assert Catalogue.load(tmp_path).points == 7
    path.write_text(json.dumps({**meta, "schema_version": 2}))
    with pytest.raises(ValueError, match="isola catalogue of schema version 2.*reads up to version 1"):
        Catalogue.load(tmp_path)


def test_reproduction_cache_refuses_a_future_format(tmp_path):
    from hbjax.thesis import registry as core

    study = core.Study("t", 7, "a test study", "", compute=lambda small: ({}, []))
    tables = {"curve": {"x": np.arange(3.0)}}
    core._save(tmp_path, study, True, tables, [], 0.5)
    js = tmp_path / "t-small.json"
    meta = json.loads(js.read_text())
    assert meta["format"] == core.CACHE_FORMAT
    np.testing.assert_array_equal(core._load(tmp_path, study, True)[0]["curve"]["x"], np.arange(3.0))
    js.write_text(json.dumps({**meta, "format": core.CACHE_FORMAT - 1}))  # an older layout: recomputed
    assert core._load(tmp_path, study, True) is None
    js.write_text(json.dumps({**meta, "format": core.CACHE_FORMAT + 1}))
    with pytest.raises(ValueError, match=f"cache format {core.CACHE_FORMAT + 1} .*upgrade hbjax"):
        core._load(tmp_path, study, True)


def test_continuation_chunks_carry_their_format(tmp_path):
    from hbjax._continuation import _driver

    b = hb.frf(hb.models.duffing(zeta=0.05, gamma=0.5, force=0.1), omega=(0.8, 1.6), harmonics=3, save_to=tmp_path)
    files = sorted(tmp_path.glob("chunk_*.npz"))
    assert files and len(files) == b.info["chunks"]
    with np.load(files[0]) as z:
        assert int(z["format_version"]) == _driver.CHUNK_FORMAT == 1
        np.testing.assert_array_equal(z["Y_0"], b.y[: len(z["Y_0"])])
