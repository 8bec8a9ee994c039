"""A Griffin damper whose normal load comes from a wedge (issue 30): the blade's displacement x moves the contact
tangentially by x and normally by x (a 45° wedge), the normal pre-load 2.2 opens over up to half the cycle at
resonance. Its FRF by defaults (H = 7) reaches its bound and opens; at three points of the branch (closed with
stick-slip, the peak open half the cycle, open a quarter of it) the HB solution equals the periodic steady state
of an independent Newmark integration with the contact's return map implicit in each step (2048 steps per period,
the period closed by shooting from the HB state, tests/contact_reference.py) to 1e-4 of the largest harmonic
coefficient; the lift-off fraction equals the integration's share of open steps.

Measured: the HB truncation at H = 7 is ≤ 5e-5 of the amplitude (H = 7 against H = 31 at Ω = 1.2, the worst: the
closed stick-slip point), the integration's discretisation ≤ 6e-6 (2048 against 4096 steps)."""

import numpy as np
from contact_reference import newmark_periodic

import hbjax as hb

PARAMS = dict(kt=1.5, kn=1.0, mu=0.5, n0=2.2)
ZETA = 0.05
STEPS = 2048


def wedge_griffin():
    el = hb.elements.contact([1.0], [1.0], **PARAMS)
    return hb.Model(M=1.0, C=2 * ZETA, K=1.0, force=0.0, force_sin=1.0, elements=[el]), el


def newmark_coefficients(basis, X, omega):
    """Harmonic coefficients (n_rows,) of x and the share of open steps of the Newmark steady state started from
    the HB state X (n_coef,), and the shooting's fixed-point defect."""
    Xm = np.asarray(basis.as_matrix(X))[:, 0]
    x0 = float(basis.synthesis(np.zeros(1))[0] @ Xm)
    v0 = omega * float(np.where(basis.row_is_sin, basis.row_harmonic, 0.0) @ Xm)
    # the slider starts at x0 (no tangential force): the shooting's Newton moves it to the steady loop's position
    t, x, _, N, defect, _ = newmark_periodic(1.0, 2 * ZETA, 1.0, 0.0, 1.0, omega,
                                          ([1.0], [1.0], [PARAMS["kt"]], [PARAMS["kn"]], [PARAMS["mu"]],
                                           [PARAMS["n0"]]), [x0], [v0], [x0], STEPS)
    E = basis.synthesis(omega * t)                                    # (steps, n_rows)
    w = np.where(basis.row_harmonic == 0, 1.0, 2.0) / t.size
    return (E * w).T @ x[:, 0], float(np.mean(N[:, 0] <= 0)), defect


def test_wedge_griffin_frf_equals_newmark_steady_states():
    model, el = wedge_griffin()
    br = hb.frf(model, omega=(1.0, 2.2), harmonics=7, warn=False)
    assert br.status == hb.RESULTS.REACHED_BOUND, br.status
    w, a = np.asarray(br.omega), np.asarray(br.harmonic_amplitude(0, 1))
    assert abs(w[-1] - 2.2) <= 1e-12
    frac = hb.elements.liftoff_fraction(el, br.basis, br.X)
    assert frac.shape == w.shape and 0.45 < frac.max() < 0.55 and frac[0] == 0 and frac[-1] == 0
    picks = [int(np.argmin(np.abs(w - 1.2) + 10 * (frac > 0))), int(np.argmax(a)),
             int(np.argmin(np.abs(w - 1.7) + 10 * (np.arange(w.size) < np.argmax(a))))]
    opens = []
    for i in picks:
        c, open_ref, defect = newmark_coefficients(br.basis, br.X[i], w[i])
        assert defect <= 1e-9
        hb_c = np.asarray(br.basis.as_matrix(br.X[i]))[:, 0]
        assert np.abs(hb_c - c).max() <= 1e-4 * np.abs(c).max(), (w[i], np.abs(hb_c - c).max() / np.abs(c).max())
        assert abs(frac[i] - open_ref) <= 2 / STEPS
        opens.append(frac[i])
    assert opens[0] == 0 and opens[1] > 0.45 and 0.2 < opens[2] < 0.35
