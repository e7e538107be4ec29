"""FMI 3.0 build of ``LpmsmDqPlant`` (model ``LpmsmDqPlant3``), made as ``lpmsm_plant3_fmu.py`` says.

The package ``lpmsm_dq_plant3`` also holds the rigid plant's script and model, which the dq plant builds on.
"""
from pythonfmu3 import Fmi3Slave

from lpmsm_dq_plant3.plant.lpmsm_dq_plant_fmu import LpmsmDqPlant
from lpmsm_dq_plant3.lpmsm_slave_common import IndependentTime


class LpmsmDqPlant3(IndependentTime, LpmsmDqPlant, Fmi3Slave):
    """LpmsmDqPlant as an FMI 3.0 co-simulation slave."""
