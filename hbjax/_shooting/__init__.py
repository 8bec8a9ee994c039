"""Periodic orbits by shooting (issue 31): the problem types, the integrators, ``hb.shooting``."""

from ._api import ShootingSolution, play_sliders, shooting, shooting_frf, state_of
from ._problem import Integrator, ShootingAutonomous, ShootingFloquet, ShootingForced

__all__ = ["ShootingSolution", "shooting", "shooting_frf", "state_of", "play_sliders", "Integrator",
           "ShootingForced", "ShootingAutonomous", "ShootingFloquet"]
