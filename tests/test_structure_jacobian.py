"""Jacobians formed as matrices (issue 29): the uncondensed large model (:class:`hbjax._structure.StructuredFRF`)
and the condensed one (``CondensedFRF.value_and_jacobian``) against forward-mode automatic differentiation of the
same residual and against central finite differences in ω; Newton with them reaches the root of the plain HB
residual; and hbjax keeps scipy's OpenBLAS on one thread even when scipy.linalg was imported first."""

from __future__ import annotations

import subprocess
import sys
import textwrap

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import hbjax as hb
from hbjax._problem import ForcedFRF
from hbjax._residual import hb_residual, make_basis
from hbjax._solve import linear_guess, solve_compiled
from hbjax._structure import StructuredFRF, full_problem, plan


def _chain(n=12, contacts=(7, 9, 11), relative=True):
    """A fixed-free chain of unit masses with grounded Jenkins contacts, a relative one and a cubic spring."""
    K = 2.0 * np.eye(n) - np.eye(n, k=1) - np.eye(n, k=-1)
    K[-1, -1] = 1.0
    W = np.zeros((len(contacts), n))
    W[np.arange(len(contacts)), contacts] = 1.0
    els = [hb.elements.jenkins(W, kd=0.5, slip_force=0.004)]
    if relative:
        Wr = np.zeros((1, n))
        Wr[0, 3], Wr[0, 5] = 1.0, -0.5
        els.append(hb.elements.jenkins(Wr, kd=0.3, slip_force=0.002))
    f = np.zeros(n)
    f[-1] = 0.01
    return hb.Model.from_matrices(np.eye(n), K, damping_ratios=0.02, force=f, elements=tuple(els))


def _slipping_point(model, basis, omega):
    return 3.0 * linear_guess(model, basis, omega)          # three times the free response: the contacts slip


@pytest.mark.parametrize("extra", [False, True])
def test_full_jacobian_equals_forward_mode(extra):
    model = _chain()
    if extra:   # an element without a structured Jacobian (forward mode inside elements_dense)
        model = model.replace(elements=model.elements + (hb.elements.cubic_spring(np.eye(12)[5], 0.3),))
    basis = make_basis(model, 3)
    P = StructuredFRF(model, basis)
    om = 0.1
    z = _slipping_point(model, basis, om)
    r, J, r_w = jax.jit(lambda P, z: P.value_and_jacobian(z, om, z))(P, z)   # the elements traced, as in frf
    J_ad = jax.jacfwd(lambda y: hb_residual(model, basis, y[:-1], y[-1]))(jnp.append(z, om))
    assert float(jnp.max(jnp.abs(r - hb_residual(model, basis, z, om)))) <= 1e-13 * float(jnp.max(jnp.abs(r)))
    assert float(jnp.max(jnp.abs(J - J_ad[:, :-1]))) <= 1e-12 * float(jnp.max(jnp.abs(J_ad)))
    assert float(jnp.max(jnp.abs(r_w - J_ad[:, -1]))) <= 1e-12 * float(jnp.max(jnp.abs(J_ad[:, -1])))
    assert P.maps[0] is not None and (extra is False or P.maps[-1] is None)


def test_condensed_jacobian_equals_forward_mode_and_fd():
    model = _chain(40)
    basis = make_basis(model, 3)
    P = plan(model, basis, True).problem
    om = 0.08
    z = 3.0 * P.linear_guess(om)
    r, J, r_w = jax.jit(lambda P, z: P.value_and_jacobian(z, om, z))(P, z)
    J_ad = jax.jacfwd(lambda v: P._plain_residual(v, om))(z)
    assert float(jnp.max(jnp.abs(J - J_ad))) <= 1e-12 * float(jnp.max(jnp.abs(J_ad)))
    h = 1e-6 * om          # the ω-column in closed form (dZ = −Z dH Z) against central differences
    fd = (P._plain_residual(z, om + h) - P._plain_residual(z, om - h)) / (2 * h)
    assert float(jnp.max(jnp.abs(r_w - fd))) <= 1e-6 * float(jnp.max(jnp.abs(fd)))
    assert float(jnp.max(jnp.abs(r - P._plain_residual(z, om)))) <= 1e-13 * float(jnp.max(jnp.abs(r)))


def test_newton_with_formed_jacobian_reaches_the_plain_root():
    model = _chain(20, (12, 15, 19))
    basis = make_basis(model, 6)
    om = 0.1
    P = full_problem(model, basis)
    assert isinstance(P, StructuredFRF) and basis.n_coef >= 256
    z0 = linear_guess(model, basis, om)
    a = solve_compiled(P, z0, om, hb.Newton())
    b = solve_compiled(ForcedFRF(model, basis), z0, om, hb.Newton())      # forward mode over every unknown
    assert int(a.status) == hb.RESULTS.CONVERGED
    assert float(jnp.max(jnp.abs(hb_residual(model, basis, a.y, om)))) <= 1e-10
    assert float(jnp.max(jnp.abs(a.y - b.y))) <= 1e-10 * float(jnp.max(jnp.abs(b.y)))
    assert abs(int(a.iterations) - int(b.iterations)) <= 1


def test_one_blas_thread_after_scipy_first():
    code = textwrap.dedent("""
        import ctypes, os
        os.environ.pop("OPENBLAS_NUM_THREADS", None)
        import scipy.linalg  # loads scipy's OpenBLAS with a thread per core
        path = [l.split()[-1] for l in open("/proc/self/maps") if "libscipy_openblas-" in l][0]
        lib = ctypes.CDLL(path)
        before = lib.scipy_openblas_get_num_threads()
        import hbjax
        print(before, lib.scipy_openblas_get_num_threads())
    """)
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300,
                         env={k: v for k, v in __import__("os").environ.items() if k != "OPENBLAS_NUM_THREADS"})
    assert out.returncode == 0, out.stderr
    before, after = map(int, out.stdout.split()[-2:])
    assert before == min(__import__("os").cpu_count(), 64) and after == 1
