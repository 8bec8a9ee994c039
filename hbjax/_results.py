"""One status enumeration for every compiled solver of hbjax, with a message per member.

Compiled code reports how it ended as an integer code of :class:`RESULTS` (never an exception,
never a silent NaN). The Python layer turns a failure into a warning, or into an
:class:`HBError` with ``throw=True`` (cf. optimistix's ``RESULTS`` and its ``throw`` argument).
``hb.NewtonStatus`` and ``hb.BranchStatus``, its former names, forward here with a DeprecationWarning.
"""

from __future__ import annotations

import enum
import warnings

import jax
import numpy as np

__all__ = ["RESULTS", "Status", "HBError", "report", "as_status"]


class Status(enum.IntEnum):
    """The base of hbjax's status vocabularies: integer codes that compiled code returns (lax control flow cannot
    raise), each member with ``.ok`` (the result is usable), ``.label`` (its lower-case name) and ``.message``
    (what happened and what to do). :class:`RESULTS` is the core's (Newton, continuation); the periphery's
    (:class:`hbjax.timeint.smooth.SteadyStatus`, :class:`hbjax.timeint.coulomb.shooting.CoulombStatus`,
    :class:`hbjax.timeint.coulomb.exact.MarchStatus`, :class:`hbjax._stability._saltation.SaltationStatus`) are
    subclasses. A subclass defines its members, each ``NAME = code, "message"`` (or ``NAME = code`` with a
    classmethod ``_messages``, {code: message}), and the classmethod ``_ok`` (the usable codes; default: code 0)."""

    def __new__(cls, code: int, message: str | None = None):
        member = int.__new__(cls, code)
        member._value_ = code
        member._message = message
        return member

    @classmethod
    def _messages(cls) -> dict:
        return {int(m): m._message for m in cls if m._message is not None}

    @classmethod
    def _ok(cls) -> frozenset:
        return frozenset({0})

    @property
    def ok(self) -> bool:
        return int(self) in type(self)._ok()

    @property
    def label(self) -> str:
        return self.name.lower()

    @property
    def message(self) -> str:
        return type(self)._messages().get(int(self), self.label)


class RESULTS(Status):
    """How a solve or a branch ended. ``.ok`` says whether the result is usable, ``.message`` why not."""

    # Newton (hb.solve, every corrector)
    CONVERGED = 0
    MAX_ITERATIONS = 1
    SINGULAR = 2
    NON_FINITE = 3
    LINEAR_SOLVE_FAILED = 4
    # continuation (hb.frf, hb.continuation, ...)
    RUNNING = 10
    REACHED_BOUND = 11
    MAX_POINTS = 12
    CLOSED = 13
    STEP_COLLAPSED = 14
    START_FAILED = 15
    RETURNED = 16

    @classmethod
    def _messages(cls) -> dict:
        return _MESSAGES

    @classmethod
    def _ok(cls) -> frozenset:
        return _OK

    def __str__(self) -> str:
        """``NAME: message``: ``print(branch.status)`` says ``REACHED_BOUND: reached the parameter bound``.

        The member stays an ``int`` everywhere else: ``status == RESULTS.X``, ``int(status)``, NumPy/JAX arrays,
        ``json.dumps`` (the code) and ``repr`` are unchanged."""
        return f"{self.name}: {self.message}"

    def __format__(self, spec: str) -> str:
        # f"{status}" reads as print(status) does; a format spec (f"{status:d}", f"{status:>3}") formats the code
        return str(self) if not spec else format(int(self), spec)


_OK = frozenset({RESULTS.CONVERGED, RESULTS.REACHED_BOUND, RESULTS.MAX_POINTS, RESULTS.CLOSED})

_MESSAGES = {
    RESULTS.CONVERGED: "converged",
    RESULTS.MAX_ITERATIONS: "Newton reached its iteration limit: give a better initial guess or raise max_iter",
    RESULTS.SINGULAR: "singular Jacobian: the point may be a fold or branch point; use continuation instead",
    RESULTS.NON_FINITE: "non-finite residual: the guess or the parameters produce inf/NaN forces",
    RESULTS.LINEAR_SOLVE_FAILED: (
        "the iterative linear solve (Newton(linear_solver='gmres')) did not converge: raise gmres_max_steps or "
        "use the direct solve (linear_solver='lu')"),
    RESULTS.RUNNING: "running",
    RESULTS.REACHED_BOUND: "reached the parameter bound",
    RESULTS.MAX_POINTS: "stopped at the max_points you gave: raise it (or leave it None) to go further",
    RESULTS.CLOSED: "closed: the branch returned to its start (an isola or a loop)",
    RESULTS.STEP_COLLAPSED: (
        "step size collapsed below ds_min: the corrector kept failing (a singular point, or a jump in the "
        "solution); try a smaller ds_max, more harmonics, or another start"),
    RESULTS.START_FAILED: "the start point did not converge: give a better guess or check the parameters",
    RESULTS.RETURNED: (
        "came back: the branch turned and returned to the bound it started from without reaching the other "
        "(a turning point it could not pass); start beyond the turn or from the other bound"),
}


def as_status(code):
    """``code`` as its :class:`RESULTS` member when it is one concrete integer (a solve outside transformations), so
    that it prints as ``NAME: message``; an array of codes (from ``vmap``), a tracer or an unknown code comes back as
    it is."""
    if isinstance(code, RESULTS) or isinstance(code, jax.core.Tracer) or np.ndim(code) != 0:
        return code
    a = np.asarray(code)
    if a.dtype.kind not in "iu" or int(a) not in RESULTS._value2member_map_:
        return code
    return RESULTS(int(a))


class HBError(RuntimeError):
    """A solver of hbjax failed and the caller asked for ``throw=True``; ``.result`` is the :class:`RESULTS`."""

    def __init__(self, message: str, result: RESULTS):
        super().__init__(message)
        self.result = result


def report(result, where: str, *, throw: bool, detail: str = "", stacklevel: int = 3) -> None:
    """Warn (or raise :class:`HBError` with ``throw``) when ``result`` is not ``ok``."""
    result = RESULTS(int(result))
    if result.ok:
        return
    text = f"{where}: {result.message}" + (f" ({detail})" if detail else "")
    if throw:
        raise HBError(text, result)
    warnings.warn(text, RuntimeWarning, stacklevel=stacklevel)
