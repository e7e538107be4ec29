"""FMI 3.0 build of ``TwoDofController`` (model ``TwoDofController3``), made as ``fmus/plant/lpmsm_plant3_fmu.py`` says."""
from pythonfmu3 import Fmi3Slave

from lpmsm_controller3.controller.lpmsm_controller_fmu import TwoDofController
from lpmsm_controller3.lpmsm_slave_common import IndependentTime


class TwoDofController3(IndependentTime, TwoDofController, Fmi3Slave):
    """TwoDofController as an FMI 3.0 co-simulation slave."""
