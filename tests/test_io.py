"""hb.io: a saved branch loads back as a Branch; save → load → save writes identical files; bad files are refused.

References: the rebuilt model's HB residual at the loaded points (must vanish, so the constructor and its
parameters were restored), and the arrays of the original branch (exact equality).
"""

import json

import numpy as np
import pytest

import hbjax as hb


@pytest.fixture(scope="module")
def branch():
    model = hb.models.duffing(zeta=0.05, gamma=0.5, force=0.1)
    return hb.stability(hb.frf(model, omega=(0.8, 1.6), harmonics=3))


def test_save_load_save_is_identical_and_restores_the_branch(branch, tmp_path):
    first = hb.io.save_branch(branch, tmp_path / "a")
    loaded = hb.io.load_branch(first["npz"])
    second = hb.io.save_branch(loaded, tmp_path / "b")
    for kind in ("csv", "npz", "json"):
        assert first[kind].read_bytes() == second[kind].read_bytes(), kind
    assert isinstance(loaded, hb.Branch) and loaded.status == branch.status
    np.testing.assert_array_equal(loaded.y, branch.y)
    np.testing.assert_array_equal(loaded.stable, branch.stable)
    np.testing.assert_array_equal(loaded.multipliers, branch.multipliers)
    assert [e.kind for e in loaded.events] == [e.kind for e in branch.events] and len(branch.folds()) == 2
    for a, b in zip(loaded.events, branch.events):
        np.testing.assert_array_equal(a.y, b.y)
    assert loaded.basis == branch.basis and loaded.problem.param == "omega"
    # the model came back from its constructor with the same parameters: R(X, ω) = 0 along the loaded branch
    for k in range(0, loaded.n_points, 25):
        r = hb.hb_residual(loaded.problem.model, loaded.basis, loaded.X[k], loaded.omega[k])
        assert float(np.max(np.abs(r))) < 1e-9
    meta = json.loads(first["json"].read_text())
    assert meta["schema_version"] == hb.io.SCHEMA_VERSION and meta["hbjax_version"] == hb.__version__
    assert meta["problem"]["model"]["constructor"] == "hbjax.models.duffing:duffing"


def test_object_arrays_and_unknown_versions_are_refused(branch, tmp_path):
    paths = hb.io.save_branch(branch, tmp_path)
    with np.load(paths["npz"]) as z:
        arrays = {k: z[k] for k in z.files}
    arrays["y"] = np.array([{"payload": 1}], dtype=object)  # a pickled object in place of the points
    np.savez(paths["npz"], **arrays)
    with pytest.raises(ValueError, match="object"):
        hb.io.load_branch(paths["npz"])

    paths = hb.io.save_branch(branch, tmp_path / "v")
    meta = json.loads(paths["json"].read_text())
    paths["json"].write_text(json.dumps({**meta, "schema_version": 99}))
    with pytest.raises(ValueError, match="schema version 99"):
        hb.io.load_branch(paths["json"])
    # a version-1 file (hbjax 0.1.0: flat keys, no constructor) loads only with the model given
    v1 = {k: meta[k] for k in ("kind", "param", "harmonics", "n_dof", "n_time", "model_params", "status",
                               "status_message", "n_points", "layout")}
    v1["events"] = [{k: e[k] for k in ("kind", "index", "omega", "param", "converged")} for e in meta["events"]]
    paths["json"].write_text(json.dumps(v1))
    with np.load(paths["npz"]) as z:  # and its NPZ had no schema_version entry
        np.savez(paths["npz"], **{k: z[k] for k in z.files if k != "schema_version"})
    with pytest.raises(ValueError, match="schema version 1"):
        hb.io.load_branch(paths["json"])
    old = hb.io.load_branch(paths["json"], model=branch.problem.model)
    np.testing.assert_array_equal(old.y, branch.y)


def test_a_model_without_constructor_needs_to_be_given(branch, tmp_path):
    # the same branch, its model stripped of its constructor (as if built with hb.Model directly)
    bare = branch.problem.model.replace(builder=None, params={})
    b = branch.replace(problem=branch.problem.replace(model=bare))
    paths = hb.io.save_branch(b, tmp_path)
    with pytest.raises(ValueError, match="model="):
        hb.io.load_branch(paths["npz"])
    np.testing.assert_array_equal(hb.io.load_branch(paths["npz"], model=bare).y, b.y)
