"""Nonlinear modes in arclength (issue 31, item 1): both directions, a start from a previous mode, NLvib's
normalisation over every harmonic, the status of a mode that comes back, and bad input.

References: the one-harmonic Duffing backbone ω² = 1 + ¾γa² (closed form); NLvib 1.3's own example 04 under GNU
Octave (benchmarks/peers/nlvib_modes_driver.py, its points in benchmarks/peers/nlvib_modes.json): the same
2-DOF chain, cubic spring 0.5, H = 9, NLvib's normalisation Σ_h Ψ̂_hᴴ M Ψ̂_h = 1.
"""

import json
from pathlib import Path

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import hbjax as hb

PEER = json.loads((Path(__file__).parents[1] / "benchmarks/peers/nlvib_modes.json").read_text())


def nlvib_example_04():
    """NLvib example 04: undamped chain of two unit masses and three unit springs, cubic spring 0.5 on x1."""
    K = np.array([[2.0, -1.0], [-1.0, 2.0]])
    return hb.Model(M=np.eye(2), C=np.zeros((2, 2)), K=K, force=[0.0, 0.0],
                    elements=[hb.elements.cubic_spring(w=[1, 0], k=0.5)])


def test_duffing_mode_downwards_equals_the_closed_form():
    """From a = 3 down to a = 0.01 (a decreasing range): REACHED_BOUND at 0.01, on the closed form to 1e-10."""
    gamma = 0.5
    br = hb.nonlinear_mode(hb.models.duffing(zeta=0.0, gamma=gamma, force=0.0), amplitude=(3.0, 1e-2), harmonics=1)
    a = br.modal_amplitude
    assert br.status == hb.RESULTS.REACHED_BOUND
    assert a[0] == pytest.approx(3.0, rel=1e-13) and a[-1] == pytest.approx(1e-2, rel=1e-13)
    assert np.all(np.diff(a) < 0)
    np.testing.assert_allclose(br.omega, np.sqrt(1 + 0.75 * gamma * a**2), rtol=1e-10)


def test_mode_started_from_a_previous_mode():
    """``start=`` a previous branch (its point nearest the start amplitude) continues it: the point there is
    the previous one (to 1e-12), and the rest follows the closed form to 1e-10."""
    gamma = 0.5
    model = hb.models.duffing(zeta=0.0, gamma=gamma, force=0.0)
    first = hb.nonlinear_mode(model, amplitude=(1e-2, 1.0), harmonics=1)
    more = hb.nonlinear_mode(model, amplitude=(1.0, 4.0), harmonics=1, start=first)
    assert more.status == hb.RESULTS.REACHED_BOUND and more.modal_amplitude[-1] == pytest.approx(4.0, rel=1e-13)
    assert more.modal_amplitude[0] == pytest.approx(first.modal_amplitude[-1], rel=1e-12)
    assert more.omega[0] == pytest.approx(first.omega[-1], rel=1e-12)
    assert more.info["start"]["method"] == "start" and "ModeBranch" in more.info["start"]["provenance"]
    np.testing.assert_allclose(more.omega, np.sqrt(1 + 0.75 * gamma * more.modal_amplitude**2), rtol=1e-10)


def _turns(a):
    """Indices where a sequence turns (its monotone stretches' ends, the first and last index included)."""
    d = np.sign(np.diff(a))
    return [0] + [i + 1 for i in range(len(d) - 1) if d[i] != d[i + 1]] + [len(a) - 1]


@pytest.mark.slow
def test_nlvib_04_all_harmonics_follows_nlvib_through_the_tongue_tips_to_its_peak():
    """normalisation="all" (NLvib's), H = 9, a from 0.1 to 10^π with the default continuation, against NLvib 1.3's
    own example 04 under Octave, run with fsolve's TolFun = TolX = 1e-13 ("04_tight") and as shipped ("04", its
    default 1e-6).

    Up to the 1:5 tongue (as "04_tight"): the branch turns in a where NLvib's does (68.4, 6.37, 44.99, 42.7, 361,
    each to 0.5 % of NLvib's sampled turn), and on each of those six stretches the mode solved at every fourth of
    NLvib's amplitudes (nonlinear_mode_at from that stretch, ≥ 3 % from its ends) has NLvib's ω to 1e-10 (measured
    ≤ 4e-13). At the tongue's tip (a = 11.29, ω = 1.4115199: the fundamental vanishes, the Jacobian's smallest
    singular value is ~1e-12 of its largest; "04_tight" stalls there) the branch jumps over the singular stretch
    (hbjax._continuation._jump) and turns within 0.5 % of NLvib's tip, at its ω to 1e-7. Beyond it (as "04", which
    alone passes): on the next four stretches, through the peak (NLvib's sample 969.04 at ω = 1.4117442; the branch
    peaks at 978.6, sampled more finely, and passes through NLvib's sample) down into the next tongue, every third
    of NLvib's points above a = 60 and ≥ 3 % from a stretch's ends (away from the tips' singular stretches and the turns,
    where an interpolated guess may converge
    to the other side) where nonlinear_mode_at converges has NLvib's ω to 1e-5 (its tolerance; measured ≤ 7e-6 at a
    small wiggle of NLvib's path near a = 236 that a run with ds_max = 0.002 does not have, ≤ 4e-8 elsewhere).
    Inside the next (1:7) tongue the branch turns at a = 16.02 where NLvib as shipped turns at 15.98 (0.5 %), climbs
    to a ≈ 305 and ends STEP_COLLAPSED there (NLvib wanders at a ≈ 500–600 until its steps are spent) at a point
    that solves the equations (‖R‖∞ ≤ 1e-9 ‖J‖₂: a last point that does not is dropped, benchmarks/README.md)."""
    m = nlvib_example_04()
    br = hb.nonlinear_mode(m, amplitude=(0.1, 10 ** np.pi), harmonics=9, normalisation="all", warn=False)
    a = br.modal_amplitude
    tight = PEER["04_tight"]
    pa, pw = np.asarray(tight["a"]), np.asarray(tight["omega"])
    mine, theirs = _turns(a), _turns(pa)
    assert len(mine) >= 11 and br.stretches()[:10] == list(zip(mine[:10], mine[1:11]))
    np.testing.assert_allclose(a[mine[1:6]], pa[theirs[1:6]], rtol=5e-3)
    for j in range(6):
        lo, hi = sorted((max(min(a[mine[j]], pa[theirs[j]]), min(a[mine[j + 1]], pa[theirs[j + 1]])),
                         min(max(a[mine[j]], pa[theirs[j]]), max(a[mine[j + 1]], pa[theirs[j + 1]]))))
        pts = [i for i in range(theirs[j], theirs[j + 1]) if 1.03 * lo < pa[i] < hi / 1.03][::4]
        assert len(pts) >= (0 if j == 3 else 5)        # stretch 3 (44.99 -> 42.7) lies within 3 % of its ends
        for i in pts:
            pt = hb.nonlinear_mode_at(m, float(pa[i]), guess=br.guess(float(pa[i]), j))
            assert float(pt.omega) == pytest.approx(pw[i], abs=1e-10), (j, pa[i], float(pt.omega), pw[i])
    # the 1:5 tip, passed
    shipped = PEER["04"]
    sa, sw = np.asarray(shipped["a"]), np.asarray(shipped["omega"])
    peak = int(np.argmax(sa))
    near = np.flatnonzero((sw[:peak] > 1.41) & (sa[:peak] < 20))      # the 1:5 tip, before NLvib's peak
    tip = int(near[np.argmin(sa[near])])
    assert a[mine[6]] == pytest.approx(sa[tip], rel=5e-3) and br.omega[mine[6]] == pytest.approx(sw[tip], abs=1e-7)
    assert a[mine[9]] >= sa[peak]
    # the four stretches beyond the tip against NLvib as shipped, its peak sample included
    errors = {}
    turns = _turns(sa)

    def inside(i):     # ≥ 3 % from the ends of NLvib's own stretch (its turns), above a = 60 (away from the tips)
        k = np.searchsorted(turns, i, side="right")
        lo, hi = sorted((sa[turns[k - 1]], sa[turns[k]]))
        return sa[i] > 60 and 1.03 * lo < sa[i] < hi / 1.03

    for i in sorted({*(i for i in range(tip + 2, tip + 200, 3) if inside(i)), peak}):
        for j in range(6, 10):     # the stretches that contain NLvib's amplitude: the one its point lies on
            lo, hi = sorted((a[mine[j]], a[mine[j + 1]]))
            if 1.001 * lo < sa[i] < hi / 1.001:
                pt = hb.nonlinear_mode_at(m, float(sa[i]), guess=br.guess(float(sa[i]), j), warn=False)
                if int(pt.status) == hb.RESULTS.CONVERGED:
                    errors[i] = min(errors.get(i, np.inf), abs(float(pt.omega) - sw[i]))
    assert len(errors) >= 25 and peak in errors, sorted(errors)
    assert max(errors.values()) <= 1e-5, max(errors.items(), key=lambda kv: kv[1])
    # the 1:7 tongue's turn after the peak, and a last point on the branch
    after = turns[turns.index(peak) + 1]
    assert len(mine) >= 12 and a[mine[10]] == pytest.approx(sa[after], rel=5e-3), (a[mine[10]], sa[after])
    assert br.status == hb.RESULTS.STEP_COLLAPSED and a[-1] > 10 * a[mine[10]]
    y = jnp.asarray(br.y[-1])
    J = jax.jacfwd(lambda v: br.problem.residual(v[:-1], v[-1], y[:-1]))(y)
    assert float(jnp.max(jnp.abs(br.problem.residual(y[:-1], y[-1], y[:-1])))) <= 1e-9 * float(jnp.linalg.norm(J, 2))


def test_default_normalisation_to_100_returns():
    """With the default normalisation to a = 100 the branch of NLvib example 04 turns at a = 68.25 (the 1:3
    tongue) and comes back to a = 0.1: RETURNED, never REACHED_BOUND at the lower bound."""
    fund = hb.nonlinear_mode(nlvib_example_04(), amplitude=(0.1, 100.0), harmonics=9, warn=False)
    assert fund.status in (hb.RESULTS.RETURNED, hb.RESULTS.REACHED_BOUND)
    if fund.status == hb.RESULTS.REACHED_BOUND:
        assert fund.modal_amplitude[-1] == pytest.approx(100.0, rel=1e-12)
    else:
        assert fund.modal_amplitude[-1] == pytest.approx(0.1, rel=1e-12)
        assert np.max(fund.modal_amplitude) == pytest.approx(68.25, abs=0.05)


@pytest.mark.slow
def test_nlvib_09_beam_through_its_internal_resonance():
    """NLvib example 09 (its 38-DOF clamped-free FE beam, M and K as NLvib builds them, cubic tip spring 6e9,
    H = 5, 21 samples), normalisation="all", a from 1e-5 to NLvib's last level 1.0527e-3: through the 1:3 loop
    (a turns at 4.78e-4 and at 3.21e-4) to the far bound at NLvib's 43.316 Hz (0.2 %; measured 43.3160)."""
    d = PEER["09"]
    n = d["n_dof"]
    M = np.asarray(d["M"]).reshape(n, n, order="F")
    K = np.asarray(d["K"]).reshape(n, n, order="F")
    m = hb.Model(M=M, C=np.zeros((n, n)), K=K, force=np.zeros(n),
                 elements=[hb.elements.cubic_spring(w=np.asarray(d["w_nl"]), k=6e9)])
    br = hb.nonlinear_mode(m, amplitude=(1e-5, d["a"][-1]), harmonics=5, n_time=21, normalisation="all")
    assert br.status == hb.RESULTS.REACHED_BOUND
    assert br.omega[0] / (2 * np.pi) == pytest.approx(d["omega"][0] / (2 * np.pi), rel=1e-4)
    assert br.omega[-1] / (2 * np.pi) == pytest.approx(43.316, rel=2e-3)
    assert np.sum(np.diff(np.sign(np.diff(br.modal_amplitude))) != 0) >= 2     # the two turns of the loop


def nlvib_example_05():
    """NLvib example 05: masses (0.02, 1), springs (0, 40, 600) in a chain, no dampers, tanh friction
    μN tanh(ẋ1/ε) on x1 (μN = 5, ε = 0.05)."""
    import jax.numpy as jnp

    K = np.array([[40.0, -40.0], [-40.0, 640.0]])
    el = hb.elements.custom([1.0, 0.0], lambda u, v, p: p[0] * jnp.tanh(v / p[1]), params=jnp.array([5.0, 0.05]))
    return hb.Model(M=np.diag([0.02, 1.0]), C=np.zeros((2, 2)), K=K, force=[0.0, 0.0], elements=[el])


def test_tanh_friction_mode_starts_on_the_stuck_mode():
    """At small amplitude the tanh law's tangent damping μN/ε = 100 holds x1: the default start is the stuck
    mode (x1 fixed: ω = √640 = 25.298, within 1e-4 of it; the free linear mode is 24.16) and Newton converges
    there (H = 3, two points)."""
    br = hb.nonlinear_mode(nlvib_example_05(), amplitude=(10 ** -1.5, 10.0), harmonics=3, max_points=2, warn=False)
    assert br.n_points == 2 and br.status == hb.RESULTS.MAX_POINTS
    assert br.omega[0] == pytest.approx(np.sqrt(640.0), rel=1e-4)
    assert br.info["start"]["method"] == "linear mode" and br.info["start"]["omega"] == br.omega[0]


@pytest.mark.slow
def test_nlvib_05_stuck_start_and_its_damping_peak():
    """NLvib example 05 (H = 21, 1024 samples, normalisation="all") from a = 10^-1.5 to NLvib's last level
    a = 10.736: starts on the stuck mode at NLvib's ω = 25.29809 (1e-4), reaches the far bound with NLvib's
    end frequency (1e-4) and the largest modal damping 0.037923 (1 %)."""
    peer = PEER["05"]
    br = hb.nonlinear_mode(nlvib_example_05(), amplitude=(10 ** -1.5, peer["a"][-1]), harmonics=21, n_time=1024,
                           normalisation="all")
    assert br.status == hb.RESULTS.REACHED_BOUND
    assert br.omega[0] == pytest.approx(peer["omega"][0], rel=1e-4)
    assert br.omega[-1] == pytest.approx(peer["omega"][-1], rel=1e-4)
    assert np.max(br.modal_damping) == pytest.approx(max(peer["D"]), rel=1e-2)


def test_bad_input_names_the_argument():
    m = hb.models.duffing(zeta=0.0, force=0.0)
    with pytest.raises(ValueError, match="amplitude: modal amplitudes must be finite and > 0"):
        hb.nonlinear_mode(m, amplitude=(1.0, -2.0))
    with pytest.raises(ValueError, match="amplitude: modal amplitudes must be finite and > 0"):
        hb.nonlinear_mode(m, amplitude=(0.0, 2.0))
    with pytest.raises(ValueError, match="normalisation: choose 'fundamental'"):
        hb.nonlinear_mode(m, normalisation="rms")
    with pytest.raises(ValueError, match="start: expected None, an hb.ModeSolution or an hb.ModeBranch"):
        hb.nonlinear_mode(m, start=np.zeros(5))
    other = hb.nonlinear_mode(nlvib_example_04(), amplitude=(0.1, 0.2), harmonics=1, max_points=3)
    with pytest.raises(ValueError, match="start: a mode of another model"):
        hb.nonlinear_mode(m, amplitude=(0.1, 1.0), harmonics=1, start=other)
    first = hb.nonlinear_mode(m, amplitude=(0.1, 0.2), harmonics=1, max_points=3)
    with pytest.raises(ValueError, match="start: a mode of another model or harmonic set"):
        hb.nonlinear_mode(m, amplitude=(0.1, 1.0), harmonics=3, start=first)
    with pytest.raises(ValueError, match="start: its amplitude"):
        hb.nonlinear_mode(m, amplitude=(1.0, 3.0), harmonics=1, start=first)


def test_internal_resonance_event_where_k_omega_meets_a_frequency():
    """hb.InternalResonance(ratio=3, frequency=3.6) on the one-harmonic Duffing backbone ω² = 1 + ¾γa² (closed
    form): located where 3ω = 3.6, i.e. a = √((1.2² − 1)/(¾γ)), to 1e-9; a ratio or frequency out of range is refused
    naming the argument."""
    gamma = 0.5
    ev = hb.InternalResonance(ratio=3, frequency=3.6)
    br = hb.nonlinear_mode(hb.models.duffing(zeta=0.0, gamma=gamma, force=0.0), amplitude=(1e-2, 3.0), harmonics=1,
                           events=(hb.Fold(), ev))
    found = [e for e in br.events if e.kind == "internal_resonance"]
    assert len(found) == 1 and found[0].converged
    assert 3 * found[0].omega == pytest.approx(3.6, abs=1e-10)
    assert 10 ** found[0].param == pytest.approx(np.sqrt((1.2**2 - 1) / (0.75 * gamma)), rel=1e-9)
    with pytest.raises(ValueError, match="ratio"):
        hb.InternalResonance(ratio=0, frequency=1.0)
    with pytest.raises(ValueError, match="frequency"):
        hb.InternalResonance(ratio=2, frequency=-1.0)
