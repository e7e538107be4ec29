"""The ``ParameterIdentifier`` FMU: the observer's identifier run ahead of the controller within the sample."""
