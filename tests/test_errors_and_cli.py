"""Bad input fails fast with a clear ValueError; impossible continuations return a status, never NaNs; CLI."""

import json

import numpy as np
import pytest

import hbjax as hb
from hbjax.cli import main


def test_negative_mass():
    with pytest.raises(ValueError, match="M: must be positive definite"):
        hb.Model(M=-1.0, C=0.1, K=1.0, force=1.0)


def test_non_finite_parameter():
    with pytest.raises(ValueError, match="gamma: must be finite"):
        hb.models.duffing(zeta=0.05, gamma=float("nan"), force=0.1)
    with pytest.raises(ValueError, match="K: all entries must be finite"):
        hb.Model(M=1.0, C=0.0, K=np.inf, force=1.0)


def test_empty_range_and_bad_harmonics():
    m = hb.models.duffing()
    with pytest.raises(ValueError, match="omega: empty range"):
        hb.frf(m, omega=(2.0, 1.0))
    with pytest.raises(ValueError, match="harmonics"):
        hb.frf(m, omega=(0.5, 2.0), harmonics=0)
    with pytest.raises(ValueError, match="zeta: must be >= 0"):
        hb.models.duffing(zeta=-0.1)
    with pytest.raises(ValueError, match="param"):
        hb.continuation(m, "mass", hb.solve(m, omega=0.5, harmonics=1), bounds=(0, 1))


def test_impossible_continuation_returns_status_not_nans():
    # one corrector iteration with a tolerance Newton can never reach in one step: every step fails
    m = hb.models.duffing(zeta=0.05, gamma=0.5, force=0.1)
    opts = hb.ContinuationOptions(max_points=50, max_corrector=1,
                                  newton=hb.Newton(xtol=1e-30, ftol=1e-30, max_iter=1))
    with pytest.warns(RuntimeWarning, match="continuation"):
        b = hb.frf(m, omega=(0.5, 2.0), harmonics=3, options=opts)
    assert b.status in (hb.RESULTS.START_FAILED, hb.RESULTS.STEP_COLLAPSED)
    assert not b.ok
    assert np.all(np.isfinite(b.y))


def test_cli_frf_json_and_files(tmp_path, capsys):
    out = tmp_path / "frf"
    code = main(["frf", "duffing", "--zeta", "0.05", "--gamma", "0.5", "--force", "0.1", "--harmonics", "3",
                 "--omega-min", "0.5", "--omega-max", "2", "--out", str(out), "--json", "--plot"])
    assert code == 0
    summary = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    branch = hb.frf(hb.models.duffing(zeta=0.05, gamma=0.5, force=0.1), omega=(0.5, 2.0), harmonics=3)
    assert summary["points"] == branch.n_points and summary["status"] == "ok"
    assert abs(summary["peak"]["amplitude"] - branch.amplitude(0).max()) < 1e-12
    assert [round(f["omega"], 10) for f in summary["folds"]] == [round(e.omega, 10) for e in branch.folds()]
    for name in ("branch.csv", "branch.npz", "branch.json", "frf.png"):
        assert (out / name).stat().st_size > 0
    header = (out / "branch.csv").read_text().splitlines()[0].split(",")
    assert header[:3] == ["omega", "param", "amplitude"] and "stable" in header
    arrays, meta = hb.io.load_branch_arrays(out / "branch.npz")
    np.testing.assert_allclose(arrays["omega"], branch.omega, atol=1e-14)
    assert meta["harmonics"] == [0, 1, 2, 3] and meta["status"] == "reached_bound"


def test_cli_rejects_bad_input(tmp_path, capsys):
    code = main(["frf", "duffing", "--omega-min", "2", "--omega-max", "1", "--out", str(tmp_path)])
    assert code == 2
    assert "omega: empty range" in capsys.readouterr().err
