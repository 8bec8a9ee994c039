"""The four-parameter Iwan element: micro-slip dissipation ∝ a^(3+χ) (log-log slope to 1 %) and equal to Segalman's
closed form (to 2 % with 60 sliders), the macro-slip limit dD/da = 4 F_S, the moments of the discretisation, bad
input."""

import jax
import numpy as np
import pytest

import hbjax as hb
from hbjax.fourier import HarmonicBasis

BASIS = HarmonicBasis((0, 1, 2, 3), 1, 32)
KT, FS = 2.0, 0.5


def dissipation(e, a):
    """∮ T du under u = a cos θ from the element's first sine coefficient: D = −π a T_s1."""
    X = np.zeros((BASIS.n_rows, 1))
    X[1, 0] = a
    return -np.pi * a * float(FF(e, X)[2, 0])


FF = jax.jit(lambda e, X: e.fourier_force(BASIS, X, X, 1.0))


@pytest.mark.parametrize("chi,beta", [(-0.5, 0.1), (-0.2, 1.0)])
def test_microslip_power_law_and_macroslip_limit(chi, beta):
    e = hb.elements.iwan([1.0], KT, FS, chi, beta, n_sliders=60)
    phi_max = FS / KT * (1 + beta) / (beta + (chi + 1) / (chi + 2))
    a = phi_max * np.array([1e-2, 1e-1])
    D = np.array([dissipation(e, x) for x in a])
    slope = np.log(D[1] / D[0]) / np.log(a[1] / a[0])
    assert abs(slope - (3 + chi)) <= 0.01 * (3 + chi)
    ref = hb.elements.iwan_dissipation(a, KT, FS, chi, beta)
    assert np.all(np.abs(D - ref) <= 0.02 * ref)                         # 60 sliders over 4 decades
    # macro-slip: every slider slips; D grows with the slip force: dD/da = 4 F_S
    b = phi_max * np.array([2.0, 3.0])
    Db = np.array([dissipation(e, x) for x in b])
    assert abs((Db[1] - Db[0]) / (b[1] - b[0]) - 4 * FS) <= 1e-10 * 4 * FS


def test_discretisation_keeps_stiffness_and_slip_force():
    for chi, beta, n in ((-0.5, 0.1, 10), (0.0, 0.0, 5), (-0.9, 3.0, 40)):
        e = hb.elements.iwan([1.0, -1.0], KT, FS, chi, beta, n_sliders=n)
        assert e.n_contacts == n + (beta > 0)
        assert abs(float(np.sum(e.kd)) - KT) <= 1e-12 * KT
        assert abs(float(np.sum(e.slip_force)) - FS) <= 1e-12 * FS
    # stuck at small amplitude: the first harmonic stiffness is K_T (no slider slips below min_ratio·φ_max)
    e = hb.elements.iwan([1.0], KT, FS, -0.5, 0.1, n_sliders=20, min_ratio=1e-3)
    X = np.zeros((BASIS.n_rows, 1))
    X[1, 0] = 1e-6
    assert abs(float(FF(e, X)[1, 0]) / 1e-6 - KT) <= 1e-9 * KT


@pytest.mark.parametrize("kwargs,name", [(dict(chi=0.5), "chi"), (dict(chi=-1.0), "chi"), (dict(beta=-0.1), "beta"),
                                         (dict(kt=0.0), "kt"), (dict(slip_force=-1.0), "slip_force"),
                                         (dict(n_sliders=1), "n_sliders"), (dict(min_ratio=1.0), "min_ratio"),
                                         (dict(w=[0.0]), "w")])
def test_bad_input(kwargs, name):
    args = dict(w=[1.0], kt=1.0, slip_force=1.0, chi=-0.5, beta=0.1) | kwargs
    with pytest.raises(ValueError, match=name):
        hb.elements.iwan(args.pop("w"), args.pop("kt"), args.pop("slip_force"), args.pop("chi"), args.pop("beta"),
                         **args)
