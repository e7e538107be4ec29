"""FMI 3.0 build of ``LpmsmPlant``: the same slave on pythonfmu3, model ``LpmsmPlant3``.

Declares nothing of its own but FMI 3.0's independent variable ``time``
(``IndependentTime``).  The variables (names, causality, variability, start values,
descriptions) and every callback are those of the FMI 2.0 script ``lpmsm_plant_fmu.py``,
which this FMU ships, with the pure model and the shared slave module, inside a package
of its own, ``lpmsm_plant3``, laid out as the project's ``lpmsm.fmus`` (built by
``lpmsm.fmus.build``): the package's ``__init__`` says ``FMI_VERSION = 3``, so its
``lpmsm_slave_common`` is built on pythonfmu3's FMI 3.0 slave.  Every module of this FMU is
under ``lpmsm_plant3`` (or is this script), so it can run beside the FMI 2.0 build in one
interpreter (pythonfmu FMUs share ``sys.modules``).  The base ``Fmi3Slave`` is named
again below because pythonfmu3 finds the slave class by that name in the class statement.
"""
from pythonfmu3 import Fmi3Slave

from lpmsm_plant3.plant.lpmsm_plant_fmu import LpmsmPlant
from lpmsm_plant3.lpmsm_slave_common import IndependentTime


class LpmsmPlant3(IndependentTime, LpmsmPlant, Fmi3Slave):
    """LpmsmPlant as an FMI 3.0 co-simulation slave."""
