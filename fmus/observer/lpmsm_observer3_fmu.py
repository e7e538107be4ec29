"""FMI 3.0 build of ``DisturbanceObserver`` (model ``DisturbanceObserver3``), made as ``fmus/plant/lpmsm_plant3_fmu.py`` says."""
from pythonfmu3 import Fmi3Slave

from lpmsm_observer3.observer.lpmsm_observer_fmu import DisturbanceObserver
from lpmsm_observer3.lpmsm_slave_common import IndependentTime


class DisturbanceObserver3(IndependentTime, DisturbanceObserver, Fmi3Slave):
    """DisturbanceObserver as an FMI 3.0 co-simulation slave."""
