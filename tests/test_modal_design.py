"""Design objectives on nonlinear modes (hb.studies.modal_design): values against direct evaluations, gradients
against finite differences, and the modal optimum against the closed form of Griffin's describing function."""

import numpy as np
import pytest
from scipy.optimize import minimize_scalar

import hbjax as hb
from hbjax.elements import griffin_describing_function
from hbjax.studies.modal_design import ModalDamping, SynthesisedPeakLoss, soft_min


def _build(beta):
    return hb.models.griffin(kd_over_k=1.5, zeta=0.1, beta=beta, eta=0.0)


def test_modal_damping_objective_gradient_and_optimum():
    a_star = 1.35
    obj = ModalDamping(_build, {"beta": 1.0}, [a_star], log=("beta",))
    u = obj.to_vector({"beta": 1.0})
    v, g = obj.value_and_grad(u)
    p = hb.nonlinear_mode_at(_build(1.0), a_star, harmonics=1)
    assert float(v) == pytest.approx(-float(p.modal_damping), rel=1e-12)
    h = 1e-6
    fd = (float(obj(u + h)) - float(obj(u - h))) / (2 * h)
    assert float(g[0]) == pytest.approx(fd, rel=1e-6)

    # one harmonic: D(a; β) in closed form; the β maximising it at a*
    def D_cf(beta):
        c1, s1 = griffin_describing_function(a_star, 1.5, beta)
        w = np.sqrt(1 + c1 / a_star)
        return (0.2 - s1 / (a_star * w)) / (2 * w)

    best = minimize_scalar(lambda b: -D_cf(b), bounds=(0.2, 2.0), method="bounded", options={"xatol": 1e-10})
    for _ in range(8):  # Newton on dD/du = 0 with FD curvature of the exact IFT gradient
        _, g0 = obj.value_and_grad(u)
        _, g1 = obj.value_and_grad(u + 1e-5)
        u = u - g0 * 1e-5 / (g1 - g0)
    assert float(np.exp(u[0])) == pytest.approx(best.x, rel=1e-6)
    assert float(soft_min(np.array([0.1, 0.2]), 1e-3)) == pytest.approx(0.1, abs=1e-12)


def test_synthesised_peak_loss_gradient():
    obj = SynthesisedPeakLoss(_build, {"beta": 1.2}, amplitude=(0.05, 50.0), log=("beta",))
    u = obj.to_vector({"beta": 1.2})
    v, g = obj.value_and_grad(u)
    mode = hb.nonlinear_mode(_build(1.2), amplitude=(0.05, 50.0), harmonics=1)
    assert float(v) == pytest.approx(float(hb.synthesised_peak(_build(1.2), guess=mode).modal_amplitude), rel=1e-10)
    h = 1e-6
    fd = (float(obj(u + h)) - float(obj(u - h))) / (2 * h)
    assert float(g[0]) == pytest.approx(fd, rel=1e-5)
    with pytest.raises(ValueError, match="log"):
        SynthesisedPeakLoss(_build, {"beta": 1.2}, log=("zeta",))
