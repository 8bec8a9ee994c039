"""Model constructors over the generic system (``hb.models``)."""

from .duffing import duffing as duffing
from .ring import ring as ring
from .griffin import griffin as griffin
from .tmd import tuned_mass_damper as tuned_mass_damper
from .cyclic import cyclic as cyclic, CyclicModel as CyclicModel, Coupling as Coupling, NodalHill as NodalHill
from .bladed_disk import bladed_disk as bladed_disk
from .beam import beam as beam, beam_element as beam_element, BeamFE as BeamFE
from .friction_beam import friction_beam as friction_beam
from .lap_joint import lap_joint as lap_joint, lap_joint_dofs as lap_joint_dofs
