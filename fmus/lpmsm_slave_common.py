"""FMI guard shared by the sampled pythonfmu slaves (controller and observer).

One source file, shipped into each FMU that uses it under a module name of
that FMU's own (``lpmsm_controller_slave``, ``lpmsm_observer_slave``; see
``FmuSource.shared`` in :mod:`lpmsm.fmus.build`): pythonfmu FMUs share the host
interpreter's ``sys.modules``, so two FMUs shipping a module of the same name
would run each other's copy.  Numpy-free; needs only pythonfmu.

:class:`SampledSlave` holds what the two sampled slaves do alike:

- ``exit_initialization_mode`` builds the model from the parameters and
  publishes a preview of sample 0; an invalid parameter is logged then and
  again at every step (pythonfmu cannot return an error from that callback,
  and a raise would be fmi2Fatal);
- ``do_step(t, h)`` refuses ``h`` other than the model's ``Ts`` (relative
  tolerance :data:`STEP_RTOL`), retunes the model when a parameter was set
  since the last step, refuses a non-finite input, computes the sample, and
  turns any refusal or exception into a logged message (status error) and
  ``False``, which pythonfmu returns as fmi2Discard.

A parameter set during the run is noticed by comparing the parameter values
each step with those last applied.  (Custom setter closures on the pythonfmu
variables were tried first: with them the host interpreter crashed at exit in
about half the runs when started without its site module.)  Nothing here logs
from ``__init__``: ``self.log()`` there can crash the process at free time.

The plant's guard is not here: it checks its own clock, takes partial steps
of any length and refuses with fmi2Discard status, so little of it is alike.
"""
from __future__ import annotations

import math
from abc import abstractmethod
from operator import attrgetter

from pythonfmu import Fmi2Slave
from pythonfmu.enums import Fmi2Status

__all__ = ["STEP_RTOL", "SampledSlave"]

#: Relative tolerance [1] of the check ``|h - Ts| <= STEP_RTOL * Ts`` on the communication step.
STEP_RTOL = 1e-6


def _values_getter(names: tuple[str, ...]):
    """Function of an object returning the tuple of its attributes ``names``."""
    get = attrgetter(*names)
    return get if len(names) > 1 else (lambda obj: (get(obj),))


class SampledSlave(Fmi2Slave):
    """Base of a slave that runs a sampled model at exactly its sample period ``Ts``.

    A subclass sets :attr:`model_class`, :attr:`parameter_names` and
    :attr:`input_names`, and implements :meth:`_params` and :meth:`_publish`;
    the model is ``self._model`` (``None`` before initialization).  The model
    must offer ``params.Ts`` (sample period in s), ``retune(params)`` and
    ``step(*inputs, commit=...)``.  Messages are logged as
    ``"<class name>: <reason>"``.

    Attributes
    ----------
    model_class : type
        Called with the parameters returned by :meth:`_params` to build the model.
    parameter_names : tuple of str
        Attributes of the slave whose change during the run triggers a retune.
    input_names : tuple of str
        The model's inputs, in the order of its ``step`` arguments; each must be finite.
    """

    model_class: type
    parameter_names: tuple[str, ...]
    input_names: tuple[str, ...]

    def __init_subclass__(cls, **kwargs):
        super().__init_subclass__(**kwargs)
        for names, getter in (("parameter_names", "_parameter_values"), ("input_names", "_input_values")):
            if names in cls.__dict__:
                setattr(cls, getter, staticmethod(_values_getter(tuple(cls.__dict__[names]))))

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self._model = None
        self._applied = None  # parameter values the model was built or retuned with
        self._error = None    # initialization failure, reported again at every step

    @abstractmethod
    def _params(self):
        """The model's parameters object, built from the slave's parameter variables."""

    @abstractmethod
    def _publish(self, u: tuple, *, commit: bool) -> str | None:
        """Compute and set the outputs of the sample with finite inputs ``u``; return a reason when refused.

        ``commit=False`` is a preview that does not advance the model's state.
        """

    def _sample(self, *, commit: bool) -> str | None:
        """Check the inputs and publish the current sample; return a reason when refused."""
        u = self._input_values(self)
        for name, value in zip(self.input_names, u):
            if not math.isfinite(value):
                return f"input {name} is not finite ({value!r})"
        return self._publish(u, commit=commit)

    def _fail(self, reason: str) -> bool:
        self.log(f"{type(self).__name__}: {reason}", Fmi2Status.error)
        return False

    def exit_initialization_mode(self):
        try:
            self._model = self.model_class(self._params())
            self._applied = self._parameter_values(self)
            self._error = None
            self._sample(commit=False)
        except Exception as exc:  # reported here and again on every do_step (pythonfmu cannot return an error)
            self._error = f"initialization failed: {exc}"
            self._fail(self._error)

    def do_step(self, current_time, step_size):
        try:
            if self._error is not None:
                return self._fail(self._error)
            Ts = self._model.params.Ts
            if abs(step_size - Ts) > STEP_RTOL * Ts:
                return self._fail(f"communication step {step_size!r} s at t={current_time!r} s differs from "
                                  f"the sample period Ts={Ts!r} s the filters are discretized for")
            if self._parameter_values(self) != self._applied:  # a parameter was set since the last step
                self._model.retune(self._params())
                self._applied = self._parameter_values(self)
            reason = self._sample(commit=True)
            if reason is not None:
                return self._fail(f"{reason} at t={current_time!r} s")
            return True
        except Exception as exc:
            return self._fail(f"{type(exc).__name__}: {exc} at t={current_time!r} s")
