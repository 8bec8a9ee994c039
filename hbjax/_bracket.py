r"""The one bracketing root finder of hbjax: regula falsi with the Illinois rule.

A bracket ``(a, f_a), (b, f_b)`` with ``f_a·f_b < 0`` is shrunk by the secant point
``x = (a f_b − b f_a)/(f_b − f_a)``; when the same end survives twice its stored value is halved
(Illinois), which restores superlinear convergence where plain regula falsi stalls (Dowell &
Jarratt, BIT 12 (1972) 503–508). The state update :func:`update` is pure and branch-free, so the
continuation loop runs it as one mode of its own ``while_loop``, and :func:`find_root` wraps it in
a ``while_loop`` of its own for the event locators.
"""

from __future__ import annotations

from typing import Callable

import jax
import jax.numpy as jnp

from ._pytree import Pytree

__all__ = ["Bracket", "start", "point", "update", "find_root"]


class Bracket(Pytree):
    """``lo = (x, f)``, ``hi = (x, f)`` with opposite signs of f; ``side`` the end kept last (−1 lo, +1 hi, 0
    none); ``it`` the number of updates."""

    _data = ("lo", "hi", "side", "it")


def start(x_lo, f_lo, x_hi, f_hi) -> Bracket:
    return Bracket(lo=jnp.stack([jnp.asarray(x_lo, float), jnp.asarray(f_lo, float)]),
                   hi=jnp.stack([jnp.asarray(x_hi, float), jnp.asarray(f_hi, float)]),
                   side=jnp.asarray(0), it=jnp.asarray(0))


def point(b: Bracket):
    """The next trial point (the secant point; the midpoint where the secant is degenerate)."""
    (a, fa), (c, fc) = b.lo, b.hi
    denom = fc - fa
    x = (a * fc - c * fa) / jnp.where(denom != 0, denom, 1.0)
    inside = (denom != 0) & jnp.isfinite(x) & (x > jnp.minimum(a, c)) & (x < jnp.maximum(a, c))
    return jnp.where(inside, x, 0.5 * (a + c))


def update(b: Bracket, x, fx) -> Bracket:
    """Replace the end whose value has the sign of ``fx`` by ``(x, fx)``; Illinois-halve the other if it stays twice."""
    new = jnp.stack([x, fx])
    keep_hi = jnp.sign(fx) == jnp.sign(b.lo[1])  # root in [x, hi]: x replaces lo
    lo = jnp.where(keep_hi, new, b.lo.at[1].multiply(jnp.where(b.side == -1, 0.5, 1.0)))
    hi = jnp.where(keep_hi, b.hi.at[1].multiply(jnp.where(b.side == 1, 0.5, 1.0)), new)
    return Bracket(lo=lo, hi=hi, side=jnp.where(keep_hi, 1, -1), it=b.it + 1)


def width(b: Bracket):
    return jnp.abs(b.hi[0] - b.lo[0])


def find_root(fn: Callable, x_lo, f_lo, x_hi, f_hi, *, xtol: float = 1e-12, max_iter: int = 60):
    """Root of ``fn(x) -> (f, aux)`` in the bracket; returns ``(x, f, aux, bracket)`` at the last evaluation.

    Stops when ``|f| = 0``, the bracket is narrower than ``xtol``, or after ``max_iter`` updates. ``aux``
    (any pytree, e.g. the corrected point) must have a fixed structure; it starts as ``fn(x_lo)[1]``'s
    shape filled by the first evaluation.
    """
    b0 = start(x_lo, f_lo, x_hi, f_hi)
    x0 = point(b0)
    f0, aux0 = fn(x0)

    def cond(c):
        b, x, f, _ = c
        return (b.it < max_iter) & (width(b) > xtol) & (f != 0.0) & jnp.isfinite(f)

    def body(c):
        b, x, f, _ = c
        b = update(b, x, f)
        x = point(b)
        f, aux = fn(x)
        return b, x, f, aux

    b, x, f, aux = jax.lax.while_loop(cond, body, (b0, x0, f0, aux0))
    return x, f, aux, b
