r"""The period map of a smooth model by diffrax, on equal steps.

State ``u = [x, v]`` of the first-order form of :math:`M\ddot x + C\dot x + Kx + f_{nl}(x, \dot x, \omega t)
= f_c\cos\omega t + f_s\sin\omega t` (:func:`hbjax.timeint.smooth.vector_field`), integrated over one period T
from t = 0 by an explicit Runge–Kutta pair of diffrax (Kidger 2021; default Dormand–Prince 8(7)) on
``n_steps`` equal steps of T/n_steps. Equal steps make the period map a smooth function of the start state,
of T and of the model's parameters: its forward-mode derivative (``jax.jacfwd`` through the solver, the
``ForwardMode`` adjoint) is the exact derivative of the discrete map, the monodromy matrix of the variational
equations integrated with the same steps, so Newton converges quadratically and the multipliers are those of
the orbit to the integration error (order 8: ~1e-12 at 128 steps per period for the examples in the tests).
An adaptive step control would make the map only piecewise smooth (its accept/reject decisions jump).
"""

from __future__ import annotations

import jax.numpy as jnp

from ..model import Model

__all__ = ["SOLVERS", "smooth_run", "check_smooth_model"]

SOLVERS = {"dopri8": "Dopri8", "dopri5": "Dopri5", "tsit5": "Tsit5"}


def check_smooth_model(model: Model) -> None:
    for i, e in enumerate(model.elements):
        if e.hysteretic:
            raise ValueError(f"model.elements[{i}] ({type(e).__name__}) is hysteretic: the smooth shooting "
                             "integrator needs a time-domain force law (friction: Jenkins contacts only)")


def smooth_run(model: Model, u0, omega, period, n_steps: int, solver: str = "dopri8", save: bool = False):
    """``(u(T), samples)``: the end state after one period T from ``u0`` (forcing frequency ω), and the states
    at the step ends ``(n_steps, 2n)`` when ``save`` (else None)."""
    import diffrax

    from ..timeint.smooth import vector_field

    term = diffrax.ODETerm(vector_field(model, omega))
    dt = period / n_steps
    grid = dt * jnp.arange(1, n_steps + 1)
    saveat = diffrax.SaveAt(ts=grid) if save else diffrax.SaveAt(t1=True)
    sol = diffrax.diffeqsolve(term, getattr(diffrax, SOLVERS[solver])(), 0.0, period, dt, u0, saveat=saveat,
                              stepsize_controller=diffrax.ConstantStepSize(), max_steps=n_steps + 1,
                              adjoint=diffrax.ForwardMode(), throw=False)
    ys = sol.ys
    return ys[-1], (ys if save else None)
