"""Nonlinear force elements (``hb.elements``)."""

from .base import Element as Element, RelativeElement as RelativeElement
from .base import FunctionElement as FunctionElement, custom as custom
from .polynomial import Polynomial as Polynomial, cubic_spring as cubic_spring
from .polynomial import velocity_polynomial as velocity_polynomial
from .jenkins import AbstractJenkins as AbstractJenkins, JenkinsAFT as JenkinsAFT
from .jenkins import Jenkins as Jenkins, JenkinsEvents as JenkinsEvents, jenkins as jenkins
from .jenkins import griffin_describing_function as griffin_describing_function
from .unilateral import Unilateral as Unilateral, unilateral as unilateral
from .regularised import TanhFriction as TanhFriction, tanh_friction as tanh_friction
from .multipoly import MultiPolynomial as MultiPolynomial, polynomial as polynomial
from .contact2d import Contact2D as Contact2D, contact as contact
from .contact3d import Contact3D as Contact3D, contact3d as contact3d
from .iwan import iwan as iwan, iwan_dissipation as iwan_dissipation
from .liftoff import liftoff_fraction as liftoff_fraction

from .._deprecated import forward as _forward  # noqa: E402

__getattr__ = _forward(globals(), {
    "jenkins_aft": ("hbjax.elements.jenkins._aft", "hbjax.elements.jenkins"),
    "jenkins_base": ("hbjax.elements.jenkins._base", "hbjax.elements.jenkins"),
})
