"""hb.sweep: parameter sets, the Parquet table, resume after SIGKILL, 2 forced CPU devices, a Dask LocalCluster
with a worker killed, validation before running, statuses of failed sets.

One sweep serves as the reference of every mode: Duffing FRF summaries (H = 1, 16 sets: cheap to compile) computed
in this process with chunk 1; the same sets through the CLI on 2 forced CPU devices (chunk 2), SIGKILLed and
resumed, and on a 2-worker LocalCluster (chunk 1, a worker SIGKILLed mid-way) give the same table to 1e-12. The
processes share the run's persistent compilation cache (HBJAX_CACHE_DIR, tests/conftest.py), so the cluster's workers
and the resumed CLI load the programs compiled before them: the file stays within seconds.
"""

import json
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import jax.numpy as jnp
import numpy as np
import pytest

import hbjax as hb

ROOT = Path(__file__).resolve().parent.parent
GAMMAS, ZETAS = (0.1, 0.2, 0.3, 0.4), (0.03, 0.05, 0.1, 0.2)
JOB = dict(omega=(0.5, 2.5), harmonics=1)
VALUES = ("peak_amplitude", "peak_omega", "n_folds", "fold_omega", "points", "code")


@pytest.fixture(scope="module")
def cache():
    """The run's persistent compilation cache (HBJAX_CACHE_DIR, set by tests/conftest.py), turned on in this
    process too; the CLI subprocesses and the Dask workers inherit it."""
    from hbjax._config import enable_compilation_cache

    return enable_compilation_cache()


@pytest.fixture(scope="module")
def reference(cache, tmp_path_factory):
    out = tmp_path_factory.mktemp("ref")
    sets = hb.sweep.grid(gamma=GAMMAS, zeta=ZETAS)
    return hb.sweep.run(sets, hb.sweep.FRFSummary(**JOB), model=hb.models.duffing, out=out, chunk=1)


def _same(a, b, columns=VALUES):
    assert len(a) == len(b)
    assert np.array_equal(a["set"], b["set"])
    for k in columns:
        x, y = a[k].astype(float), b[k].astype(float)
        assert np.array_equal(np.isnan(x), np.isnan(y)), k
        np.testing.assert_allclose(x[~np.isnan(x)], y[~np.isnan(y)], rtol=1e-12, atol=1e-12, err_msg=k)
    assert list(a["status"]) == list(b["status"])


def _env(cache, **extra):
    return {**os.environ, "PYTHONPATH": str(ROOT), "HBJAX_CACHE_DIR": str(cache), **extra}


def test_grid_order_and_sample_draws():
    g = hb.sweep.grid(beta=[1.0, 2.0], zeta=[0.1, 0.2, 0.3])
    B, Z = np.meshgrid([1.0, 2.0], [0.1, 0.2, 0.3], indexing="ij")
    np.testing.assert_array_equal(g.values, np.column_stack([B.ravel(), Z.ravel()]))
    s = hb.sweep.parse_sample(["beta=lognormal:1.1:0.2", "zeta=scatter:0.1:0.2"], n=500, seed=3)
    np.testing.assert_allclose(s.values[:, 0], np.exp(np.log(1.1) + 0.2 * np.random.default_rng([3, 0]).standard_normal(500)),
                               rtol=1e-15)
    np.testing.assert_allclose(s.values[:, 1], 0.1 * np.random.default_rng([3, 1]).uniform(0.8, 1.2, 500), rtol=1e-15)
    assert abs(np.median(np.log(s.values[:, 0])) - np.log(1.1)) < 0.03  # median of a lognormal(1.1, 0.2)
    assert hb.sweep.parse_grid(["beta=0.2:5:40"]).values.shape == (40, 1)


def test_bad_set_is_rejected_before_anything_runs(tmp_path):
    sets = hb.sweep.grid(beta=[0.5, 1.0], eta=[0.3, 1.2])
    with pytest.raises(ValueError, match=r"set 1 \(beta=0.5, eta=1.2\): eta: N1/N0 must satisfy 0 <= eta < 1"):
        hb.sweep.run(sets, hb.sweep.Peak(omega=(0.5, 2.5), harmonics=3), model=hb.models.griffin, out=tmp_path / "s")
    assert not (tmp_path / "s").exists()
    with pytest.raises(ValueError, match="'gamma' is not a numeric parameter of the model griffin"):
        hb.sweep.run(hb.sweep.grid(gamma=[1.0]), hb.sweep.Peak(omega=(0.5, 2.5), harmonics=3), model=hb.models.griffin,
                     out=tmp_path / "s")


def test_function_job_closed_form_and_non_finite_status(tmp_path):
    """fn(model) in one compiled call per chunk: the damped natural frequency sqrt(k/m)·sqrt(1 - ζ²) against its
    closed form, and log(ζ - 0.02) which is NaN for ζ < 0.02: those rows say non_finite, never a bare NaN."""
    def fn(m):
        zeta = m.C[0, 0] / (2 * jnp.sqrt(m.K[0, 0] * m.M[0, 0]))
        return {"wd": jnp.sqrt(m.K[0, 0] / m.M[0, 0]) * jnp.sqrt(1 - zeta ** 2), "logz": jnp.log(zeta - 0.02)}

    sets = hb.sweep.grid(zeta=[0.01, 0.05, 0.1, 0.3], gamma=[0.5])
    t = hb.sweep.run(sets, hb.sweep.Function(fn, outputs=("wd", "logz")), model=hb.models.duffing, out=tmp_path / "f",
                     chunk=3)
    z = np.array([0.01, 0.05, 0.1, 0.3])
    bad = z < 0.02
    np.testing.assert_allclose(t["wd"][~bad], np.sqrt(1 - z[~bad] ** 2), rtol=1e-14)
    np.testing.assert_allclose(t["logz"][~bad], np.log(z[~bad] - 0.02), rtol=1e-14)
    assert list(t["status"][bad]) == ["non_finite"] and not t.ok[bad].any() and t.ok[~bad].all()
    assert t["message"][bad][0].endswith(": logz") and np.isnan(t["wd"][bad]).all()  # a failed row: all NaN
    # the default figure of a two-parameter grid is a map: cells hold the values, failed sets are crosses
    import matplotlib

    matplotlib.use("Agg")
    fig = hb.plot.sweep(t, "wd")
    ax = fig.axes[0]
    cells = np.ma.filled(ax.collections[0].get_array().astype(float), np.nan).ravel()
    np.testing.assert_allclose(cells[~bad], t["wd"][~bad], rtol=0)
    assert np.isnan(cells[bad]).all()
    crosses = [ln for ln in ax.lines if ln.get_label() == "failed"]
    assert len(crosses) == 1 and np.array_equal(crosses[0].get_xdata(), z[bad])
    # another tool reads the store as one Parquet dataset, with the spec in the files' metadata
    import pyarrow.dataset as ds

    data = ds.dataset(tmp_path / "f" / "parts").to_table()
    assert data.num_rows == 4 and json.loads(data.schema.metadata[b"hbjax.sweep"])["job"]["kind"] == "function"


def _duffing_peak(zeta, gamma, force):
    """Exact peak of the single-harmonic Duffing FRF [(1 - ω² + ¾γa²)² + (2ζω)²] a² = F²: its two branches
    ω±(a) meet where F² = 4ζ²a²(1 + ¾γa² - ζ²), a quadratic in u = a²; there ω² = 1 + ¾γu - 2ζ²."""
    qa, qb, qc = 3 * zeta**2 * gamma, 4 * zeta**2 * (1 - zeta**2), -force**2
    u = (-qb + np.sqrt(qb**2 - 4 * qa * qc)) / (2 * qa)
    return np.sqrt(u), np.sqrt(1 + 0.75 * gamma * u - 2 * zeta**2)


def test_duffing_peak_matches_the_closed_form_and_a_failed_set_has_its_status(reference, tmp_path):
    sets = hb.sweep.grid(gamma=[0.1, 0.3], zeta=[0.05])
    t = hb.sweep.run(sets, hb.sweep.Peak(**JOB), model=hb.models.duffing, out=tmp_path / "p", chunk=1)
    a, w = _duffing_peak(0.05, np.array([0.1, 0.3]), 0.1)
    np.testing.assert_allclose(t["amplitude"], a, rtol=1e-9)
    np.testing.assert_allclose(t["omega"], w, rtol=1e-9)
    # the largest branch point of the FRF summary lies just below the exact peak
    j = [int(np.flatnonzero((reference["gamma"] == g) & (reference["zeta"] == 0.05))[0]) for g in (0.1, 0.3)]
    assert np.all((0 <= t["amplitude"] - reference["peak_amplitude"][j]) & (
        t["amplitude"] - reference["peak_amplitude"][j] < 2e-2 * t["amplitude"]))
    assert list(t["status"]) == ["converged", "converged"]
    # below resonance the response only rises: no interior peak, a status and a message, NaN outputs
    low = hb.sweep.run(sets, hb.sweep.Peak(omega=(0.2, 0.35), harmonics=1), model=hb.models.duffing,
                       out=tmp_path / "low", chunk=1)
    assert list(low["status"]) == ["no_peak", "no_peak"] and "widen omega" in low["message"][0]
    assert np.isnan(low["amplitude"]).all() and not low.ok.any()


def test_coulomb_job_den_hartog_unbounded_status_and_bad_set(tmp_path):
    """The Coulomb job (no model constructor): a zero-stop orbit against Den Hartog's exact closed form, the
    unbounded resonance Ω = 1 with β < π/4 (thesis §7.5.7) as a status with its explanation, and η ≥ 1
    rejected before anything runs."""
    t = hb.sweep.run(hb.sweep.grid(beta=[0.3], omega=[0.8, 1.0]), hb.sweep.Coulomb(), out=tmp_path / "c", chunk=2)
    from hbjax.studies.coulomb import den_hartog_max_displacement

    assert abs(t["max_displacement"][0] - float(den_hartog_max_displacement(0.3, 0.8))) < 1e-9
    assert t["stops_per_cycle"][0] == 0 and list(t["status"]) == ["converged", "unbounded"]
    assert "unbounded response" in t["message"][1] and np.isnan(t["max_displacement"][1]) and not t.ok[1]
    with pytest.raises(ValueError, match=r"set 1 \(beta=0.3, eta=1.2\): eta: must be < 1"):
        hb.sweep.run(hb.sweep.grid(beta=[0.3], eta=[0.5, 1.2]), hb.sweep.Coulomb(), fixed={"omega": 0.8},
                     out=tmp_path / "bad")
    assert not (tmp_path / "bad").exists()


@pytest.mark.slow  # CLI subprocesses
def test_two_cpu_devices_sigkill_then_resume_completes_without_recomputing(reference, cache, tmp_path, capsys):
    """The CLI on 2 forced CPU devices (each chunk of 2 sets sharded, one per device), SIGKILLed after 2 of its
    8 chunks, then resumed: the table equals the in-process one, and no finished chunk was computed again."""
    out = tmp_path / "k"
    args = [sys.executable, "-m", "hbjax.cli", "sweep", "duffing", "--grid", "gamma=" + ",".join(map(str, GAMMAS)),
            "--grid", "zeta=" + ",".join(map(str, ZETAS)), "--omega", "0.5", "2.5", "--harmonics", "1", "--job", "frf",
            "--chunk", "2", "--devices", "2", "--out", str(out), "--no-plot", "--json"]
    proc = subprocess.Popen(args, env=_env(cache), stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    parts = out / "parts"
    deadline = time.time() + 600
    while time.time() < deadline and proc.poll() is None:
        if parts.is_dir() and len(list(parts.glob("part-*.parquet"))) >= 2:
            break
        time.sleep(0.02)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    finished = {int(f.stem.split("-")[1]) for f in parts.glob("part-*.parquet")}
    assert 2 <= len(finished) < 8, f"the kill came at {len(finished)} of 8 chunks"
    # without --resume the CLI refuses the folder (here in this process, on its one device: the device count is
    # not part of the sweep's identity); with it the sweep completes
    from hbjax.cli import main

    i = args.index("--devices")
    argv = args[3:i] + args[i + 2:]
    assert main(argv) == 2 and "--resume" in capsys.readouterr().err
    r = subprocess.run(args + ["--resume"], env=_env(cache), capture_output=True, text=True, timeout=900)
    assert r.returncode == 0, r.stderr[-3000:]
    assert json.loads(r.stdout.strip().splitlines()[-1])["complete"]
    t = hb.sweep.load(out)
    _same(t, reference)
    # the chunks the resumed process computed (log.jsonl names the computing process; the killed one may have
    # died between a part's rename and its log line): each missing chunk once, no finished chunk again
    log = [json.loads(line) for line in (out / "log.jsonl").read_text().splitlines()]
    resumed = sorted(e["chunk"] for e in log if not e["worker"].endswith(f":{proc.pid}"))
    assert resumed == sorted(set(range(8)) - finished), f"resumed computed {resumed}, finished before {finished}"
    assert all(e["devices"] == 2 for e in log), log


@pytest.mark.slow  # a Dask LocalCluster
def test_local_cluster_with_a_killed_worker_gives_the_same_table(reference, cache, tmp_path):
    import distributed  # in the test extra
    assert os.environ["HBJAX_CACHE_DIR"] == str(cache)  # the workers inherit the run's cache
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None)
    client = distributed.Client(cluster)
    try:
        pids = client.run(os.getpid)
        out = tmp_path / "c"
        sets = hb.sweep.grid(gamma=GAMMAS, zeta=ZETAS)
        result = {}
        th = threading.Thread(target=lambda: result.update(t=hb.sweep.run(
            sets, hb.sweep.FRFSummary(**JOB), model=hb.models.duffing, out=out, chunk=1, scheduler=client)))
        th.start()
        deadline = time.time() + 600
        while time.time() < deadline and not ((out / "parts").is_dir() and list((out / "parts").glob("part-*"))):
            time.sleep(0.02)
        victim = sorted(pids.values())[0]
        os.kill(victim, signal.SIGKILL)
        th.join(900)
        t = result["t"]
        client.wait_for_workers(2, timeout=120)  # the nanny restarts the killed worker
        after = client.run(os.getpid)
    finally:
        client.close()
        cluster.close()
    _same(t, reference)
    store_log = [json.loads(line) for line in (out / "log.jsonl").read_text().splitlines()]
    workers = {e["worker"] for e in store_log}
    assert sorted(e["chunk"] for e in store_log) == list(range(16))
    assert victim not in after.values() and len(after) == 2  # the killed worker is gone, its nanny started another
    # every worker process lowered its programs for one chunk only (one compile, then reuse); the log's order
    # is the client's write order, not the worker's compute order, so count the compiling chunks
    for w in workers:
        mine = [e for e in store_log if e["worker"] == w]
        assert sum(e["programs"] > 3 for e in mine) <= 1 and len(mine) >= 1, mine
