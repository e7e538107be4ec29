"""FMI 3.0 build of ``ParameterIdentifier`` (model ``ParameterIdentifier3``), made as ``fmus/plant/lpmsm_plant3_fmu.py`` says.

The package ``lpmsm_identifier3`` also holds the observer's model module, at its path in ``fmus/``.
"""
from pythonfmu3 import Fmi3Slave

from lpmsm_identifier3.identifier.lpmsm_identifier_fmu import ParameterIdentifier
from lpmsm_identifier3.lpmsm_slave_common import IndependentTime


class ParameterIdentifier3(IndependentTime, ParameterIdentifier, Fmi3Slave):
    """ParameterIdentifier as an FMI 3.0 co-simulation slave."""
