"""FMI guard shared by the project's pythonfmu slaves (plant, controller and observer).

One source file, shipped into each FMU under a module name of that FMU's own
(``lpmsm_plant_slave``, ``lpmsm_controller_slave``, ``lpmsm_observer_slave``;
see ``FmuSource.shared`` in :mod:`lpmsm.fmus.build`): pythonfmu FMUs share the
host interpreter's ``sys.modules``, so two FMUs shipping a module of the same
name would run each other's copy.  Numpy-free; needs only pythonfmu.

:class:`GuardedSlave`, the base of every slave, owns the FMI variability rule
for parameters (FMI 2.0, section 2.2.7): a parameter declared ``fixed`` may be
set only before the end of initialization, a ``tunable`` one also during the
run.  Which is which comes from the variables' declared variability, nothing
else.  At ``exit_initialization_mode`` the slave remembers the fixed values;
:meth:`GuardedSlave._fixed_change` names every fixed parameter set since, and
the slave refuses each step while one differs (logged with status error, the
step returns ``False``, which pythonfmu returns as fmi2Discard; the state does
not advance, so setting the value back lets the run go on).
:meth:`GuardedSlave._tunables_changed` tells when a tunable parameter was set
since its values were last applied.  Both comparisons run only when
:meth:`GuardedSlave._parameters_pending`: after an ``fmi2Set*`` call that can
reach a parameter (a batch naming one, any Integer, Boolean or String set, a
restored FMU state), until a step found them in order; a step between two
such calls skips them, and decides the same.

pythonfmu 0.7.0 cannot refuse the set call itself: it ignores what
``set_real`` returns, and an exception there becomes fmi2Fatal.  So a change is
noticed by comparing values at the next step.  (Custom setter closures on the
pythonfmu variables were tried first: with them the host interpreter crashed
at exit in about half the runs when started without its site module.)
Nothing here logs from ``__init__``: ``self.log()`` there can crash the
process at free time.

:class:`SampledSlave` adds what the two sampled slaves (controller and
observer) do alike:

- ``exit_initialization_mode`` builds the model from the parameters and
  publishes a preview of sample 0; an invalid parameter is logged then and
  again at every step (pythonfmu cannot return an error from that callback,
  and a raise would be fmi2Fatal);
- ``do_step(t, h)`` refuses a fixed parameter set during the run, refuses
  ``h`` that is not a whole multiple ``n Ts`` (n >= 1) of the model's ``Ts``
  (within :data:`STEP_RTOL` of ``Ts``), retunes the model when a tunable
  parameter was set since the last step, refuses a non-finite input, computes
  the ``n`` samples at ``t, t + Ts, ..., t + (n-1) Ts`` with the inputs held
  (exactly what ``n`` steps of ``Ts`` with unchanged inputs compute; the
  outputs are those of the last sample), and turns any refusal or exception
  into a logged message (status error) and ``False``, with the state and the
  outputs as before the call;
- the model description says what steps it takes, in FMI 2.0 terms
  (:meth:`SampledSlave.to_xml`): ``canHandleVariableCommunicationStepSize =
  false`` (FMI 2.0 has no "multiples of Ts"; with false a master keeps one
  constant step, and does not shorten the last one), ``DefaultExperiment
  stepSize`` = the default ``Ts``, and the vendor annotation
  ``<Tool name="lpmsm-cosim"><CommunicationStep multipleOf="0.001"
  parameter="Ts"/></Tool>`` (:data:`STEP_ANNOTATION_TOOL`): every step must be a
  whole multiple of the parameter ``Ts``, whose default is ``multipleOf``.

The plant's step is its own (it checks its own clock and takes partial steps
of any length), on :class:`GuardedSlave`.

FMI 2.0 or 3.0: the module builds on pythonfmu's ``Fmi2Slave``, or, when it is shipped in the
package of an FMI 3.0 build whose ``__init__`` says ``FMI_VERSION = 3`` (``lpmsm.fmus.build``),
on pythonfmu3's ``Fmi3Slave``; it exports that API's variable types and enumerations under
version-free names (``Real`` is ``Float64`` and ``Integer`` ``Int32`` in FMI 3.0, ``Causality``,
``Variability``, ``Initial``, ``Status``), which the slave scripts declare their variables with,
so one script serves both.  :class:`IndependentTime` adds FMI 3.0's ``time`` variable.
"""
from __future__ import annotations

import copy
import math
from abc import abstractmethod
from operator import attrgetter

try:  # the FMI 3.0 builds ship this module inside a package of their own, whose __init__ says FMI_VERSION = 3
    from . import FMI_VERSION
except ImportError:  # an FMI 2.0 FMU (a top-level module), or the project's lpmsm.fmus
    FMI_VERSION = 2

if FMI_VERSION == 3:
    from pythonfmu3 import Boolean, DefaultExperiment
    from pythonfmu3 import Fmi3Causality as Causality
    from pythonfmu3 import Fmi3Initial as Initial
    from pythonfmu3 import Fmi3Slave as Slave
    from pythonfmu3 import Fmi3Status as Status
    from pythonfmu3 import Fmi3Variability as Variability
    from pythonfmu3 import Float64 as Real
    from pythonfmu3 import Int32 as Integer
else:
    from pythonfmu import Boolean, DefaultExperiment, Integer, Real
    from pythonfmu import Fmi2Causality as Causality
    from pythonfmu import Fmi2Initial as Initial
    from pythonfmu import Fmi2Slave as Slave
    from pythonfmu import Fmi2Variability as Variability
    from pythonfmu.enums import Fmi2Status as Status

__all__ = ["STEP_RTOL", "STEP_ANNOTATION_TOOL", "FMI_VERSION", "GuardedSlave", "SampledSlave", "samples_in",
           "parameter_table", "declare_no_feedthrough", "IndependentTime",
           "Boolean", "Causality", "DefaultExperiment", "Initial", "Integer", "Real", "Status", "Variability"]

#: Tolerance [1] of the check ``|h - n Ts| <= STEP_RTOL * Ts`` on the communication step.
STEP_RTOL = 1e-6
#: ``name`` of the vendor annotation ``<Tool>`` that declares the step rule (read by lpmsm's ``check``).
STEP_ANNOTATION_TOOL = "lpmsm-cosim"


def samples_in(step_size: float, Ts: float) -> int | None:
    """Number ``n >= 1`` of sample periods ``Ts`` in ``step_size`` (both in s), or None if not a whole multiple.

    The step is accepted when ``|step_size - n Ts| <= STEP_RTOL * Ts``, so a master that
    computes its steps as differences of float time points (fmpy) is not refused for rounding.
    """
    n = round(step_size / Ts) if math.isfinite(step_size) else 0
    return n if n >= 1 and abs(step_size - n * Ts) <= STEP_RTOL * Ts else None


#: FMI type of a model's parameter table (its type names) and the Python type a value is cast to.
_TYPES = {"Real": Real, "Integer": Integer, "Boolean": Boolean}
_CASTS = {Real: float, Integer: int, Boolean: bool}


def parameter_table(rows, names=None, texts=None) -> tuple:
    """(name, FMI type, description, variability) of a model's parameter rows (name, type name, description, tunable).

    ``names``: keep only these (in the rows' order); ``texts``: descriptions that replace the rows' ones.
    """
    texts = texts or {}
    return tuple((name, _TYPES[kind], texts.get(name, text), Variability.tunable if tunable else Variability.fixed)
                 for name, kind, text, tunable in rows if names is None or name in names)


def _values_getter(names: tuple[str, ...]):
    """Function of an object returning the tuple of its attributes ``names``."""
    if not names:
        return lambda obj: ()
    get = attrgetter(*names)
    return get if len(names) > 1 else (lambda obj: (get(obj),))


class GuardedSlave(Slave):
    """Base of the project's slaves: the FMI rule on fixed and tunable parameters, from declared variability.

    A subclass calls :meth:`_freeze_parameters` at the end of initialization
    (``exit_initialization_mode``), then in every ``do_step`` refuses the step
    when :meth:`_fixed_change` returns a reason, and, when
    :meth:`_tunables_changed` is true, applies its tunable parameters and calls
    :meth:`_tunables_applied` (not when the model refused them, so that a
    refused value is refused again at the next step).
    """

    #: Model-description attributes a slave declares on its class.
    _CLASS_ATTRIBUTES = ("author", "license", "version", "copyright", "description", "default_experiment")

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        if FMI_VERSION == 3:  # pythonfmu3's __init__ sets them all to None on the instance, hiding the class's
            for name in self._CLASS_ATTRIBUTES:
                for cls in type(self).__mro__:
                    if name in cls.__dict__:
                        setattr(self, name, cls.__dict__[name])
                        break
        self._fixed_names: tuple[str, ...] = ()
        self._fixed_values: tuple = ()
        self._fixed_getter = _values_getter(())
        self._tunable_getter = _values_getter(())
        self._tunable_applied: tuple | None = None
        self._real_getters: dict[tuple[int, ...], object] = {}
        self._real_setters: dict[tuple[int, ...], tuple[tuple[str, ...], bool] | None] = {}
        self._parameters_set = True   # a parameter may have been set since the last check (see _parameters_pending)

    # pythonfmu's fmi2GetReal/fmi2SetReal callbacks call one getter or setter closure per variable;
    # these do the same for a whole batch with one attrgetter, built once per value-reference list.
    # Only for plain attributes with pythonfmu's default accessors (every variable of our slaves);
    # anything else goes the standard way, with its checks and errors.
    def get_real(self, vrs):
        key = tuple(vrs)
        getter = self._real_getters.get(key)
        if getter is None:
            getter = self._real_getters[key] = self._batch_getter(key)
        return getter(self)

    def set_real(self, vrs, values):
        key = tuple(vrs)
        batch = self._real_setters.get(key, False)
        if batch is False:
            names = self._batch_names(key, setter=True)
            batch = self._real_setters[key] = None if names is None else (names, self._has_parameter(key))
        if batch is None:
            self._parameters_set = True
            return self._standard_set_real(vrs, values)
        names, parameters = batch
        if parameters:
            self._parameters_set = True
        for name, value in zip(names, values):
            setattr(self, name, value)

    # FMI 3.0 names of the same calls (pythonfmu3's fmi3GetFloat64/fmi3SetFloat64 callbacks)
    get_float64 = get_real
    set_float64 = set_real

    # Every other way an FMI host can change a parameter marks the parameters as set.
    def set_integer(self, vrs, values):
        self._parameters_set = True
        return super().set_integer(vrs, values)

    def set_int32(self, vrs, values):   # FMI 3.0
        self._parameters_set = True
        return super().set_int32(vrs, values)

    def set_int64(self, vrs, values):   # FMI 3.0
        self._parameters_set = True
        return super().set_int64(vrs, values)

    def set_boolean(self, vrs, values):
        self._parameters_set = True
        return super().set_boolean(vrs, values)

    def set_string(self, vrs, values):
        self._parameters_set = True
        return super().set_string(vrs, values)

    def _set_fmu_state(self, state):
        self._parameters_set = True
        return super()._set_fmu_state(state)

    def _standard_set_real(self, vrs, values):
        """pythonfmu's own setter of Real (FMI 3.0: Float64) variables, with its checks and errors."""
        return (Slave.set_float64 if FMI_VERSION == 3 else Slave.set_real)(self, vrs, values)

    def _has_parameter(self, vrs: tuple[int, ...]) -> bool:
        """True when one of the variables ``vrs`` is a parameter."""
        return any(self.vars[vr].causality == Causality.parameter for vr in vrs)

    def _parameters_pending(self) -> bool:
        """True when a parameter may have been set since :meth:`_parameters_checked` was last called.

        The step guard runs :meth:`_fixed_change` and :meth:`_tunables_changed` only then: between two
        steps that set no parameter both would find nothing (every fmi2Set* call that can reach a
        parameter, and fmi2SetFMUstate, sets the flag).
        """
        return self._parameters_set

    def _parameters_checked(self) -> None:
        """The fixed parameters were found unchanged and the tunable ones applied: nothing pending."""
        self._parameters_set = False

    def _batch_names(self, vrs: tuple[int, ...], *, setter: bool) -> tuple[str, ...] | None:
        """Attribute names of Real variables ``vrs``, or None where the standard path must serve."""
        names = []
        for vr in vrs:
            var = self.vars.get(vr)
            if not isinstance(var, Real) or "." in var.name or (setter and var.setter is None):
                return None
            names.append(var.local_name)
        return tuple(names)

    def _batch_getter(self, vrs: tuple[int, ...]):
        names = self._batch_names(vrs, setter=False)
        if names is None or not names:
            standard = Slave.get_float64 if FMI_VERSION == 3 else Slave.get_real
            return lambda obj: standard(obj, list(vrs))
        get = attrgetter(*names)
        if len(names) == 1:
            return lambda obj: [float(get(obj))]
        return lambda obj: list(map(float, get(obj)))   # map in C: no comprehension frame per call

    def to_xml(self, model_options=None):
        """Model description; in an FMI 3.0 build with ``canHandleVariableCommunicationStepSize="true"``.

        pythonfmu3 0.3.4 writes that attribute from the wrong option (always ``false``); true is
        what pythonfmu declares for FMI 2.0 and what the slaves' own step checks decide
        (:class:`SampledSlave` declares false).
        """
        root = super().to_xml({} if model_options is None else model_options)
        if FMI_VERSION == 3:
            root.find("CoSimulation").set("canHandleVariableCommunicationStepSize", "true")
        return root

    def _declare_parameters(self, table, defaults) -> None:
        """Set each parameter of ``table`` (:func:`parameter_table`) to its field in ``defaults``, and register it."""
        for name, kind, text, variability in table:
            setattr(self, name, getattr(defaults, name))
            self.register_variable(kind(name, description=text, causality=Causality.parameter, variability=variability))

    def _parameter_values(self, table) -> dict:
        """The value of each parameter of ``table`` (:func:`parameter_table`), cast by its FMI type."""
        return {name: _CASTS[kind](getattr(self, name)) for name, kind, *_ in table}

    def _parameters_of(self, variability: Variability) -> tuple[str, ...]:
        """Names of the registered parameters declared with ``variability``, in registration order."""
        return tuple(v.name for v in self.vars.values()
                     if v.causality == Causality.parameter and v.variability == variability)

    def _freeze_parameters(self) -> None:
        """End of initialization: remember the fixed parameters' values and the tunable ones' as applied."""
        self._fixed_names = self._parameters_of(Variability.fixed)
        self._fixed_getter = _values_getter(self._fixed_names)
        self._fixed_values = self._fixed_getter(self)
        self._tunable_getter = _values_getter(self._parameters_of(Variability.tunable))
        self._tunable_applied = self._tunable_getter(self)

    def _fixed_change(self) -> str | None:
        """A reason naming every fixed parameter set since initialization with another value, else None."""
        now = self._fixed_getter(self)
        if now == self._fixed_values:
            return None
        changed = ", ".join(f"{name} ({old!r} -> {new!r})" for name, old, new
                            in zip(self._fixed_names, self._fixed_values, now) if not old == new)
        return (f"fixed parameter set after initialization: {changed}; a fixed parameter may change only "
                "before the end of initialization (FMI 2.0), so the step is refused until it is set back")

    def _tunables_changed(self) -> bool:
        """True when a tunable parameter holds another value than when :meth:`_tunables_applied` was last called."""
        return self._tunable_getter(self) != self._tunable_applied

    def _tunables_applied(self) -> None:
        """Record the tunable parameters' current values as applied (after the model accepted them)."""
        self._tunable_applied = self._tunable_getter(self)


class SampledSlave(GuardedSlave):
    """Base of a slave that runs a sampled model at exactly its sample period ``Ts``.

    A subclass sets :attr:`model_class` and :attr:`input_names`, and
    implements :meth:`_params` and :meth:`_publish`; the model is
    ``self._model`` (``None`` before initialization).  The model must offer
    ``params.Ts`` (sample period in s), ``retune(params)`` (a change of the
    tunable parameters only) and ``step(*inputs, commit=...)``.  Messages are
    logged as ``"<class name>: <reason>"``.

    Attributes
    ----------
    model_class : type
        Called with the parameters returned by :meth:`_params` to build the model.
    input_names : tuple of str
        The model's inputs, in the order of its ``step`` arguments; each must be finite.
    """

    model_class: type
    input_names: tuple[str, ...]

    def __init_subclass__(cls, **kwargs):
        super().__init_subclass__(**kwargs)
        if "input_names" in cls.__dict__:
            cls._input_values = staticmethod(_values_getter(tuple(cls.__dict__["input_names"])))

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self._model = None
        self._error = None    # initialization failure, reported again at every step
        self._step_h = None   # the last accepted communication step [s] and its number of samples
        self._step_n = 0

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
        if not math.isfinite(sum(u)):  # a non-finite input makes the sum inf or nan (so may an overflow): look closer
            reason = self._input_problem(u)
            if reason is not None:
                return reason
        return self._publish(u, commit=commit)

    def _input_problem(self, u: tuple) -> str | None:
        """The reason naming the first non-finite input in ``u``, or None when all are finite."""
        for name, value in zip(self.input_names, u):
            if not math.isfinite(value):
                return f"input {name} is not finite ({value!r})"
        return None

    def _fail(self, reason: str) -> bool:
        self.log(f"{type(self).__name__}: {reason}", Status.error)
        return False

    def exit_initialization_mode(self):
        try:
            self._freeze_parameters()
            self._parameters_checked()
            self._step_h = None
            self._model = self.model_class(self._params())
            self._error = None
            self._sample(commit=False)
        except Exception as exc:  # reported here and again on every do_step (pythonfmu cannot return an error)
            self._error = f"initialization failed: {exc}"
            self._fail(self._error)

    def do_step(self, current_time, step_size):
        try:
            if self._error is not None:
                return self._fail(self._error)
            pending = self._parameters_pending()
            if pending:
                reason = self._fixed_change()
                if reason is not None:
                    return self._fail(f"{reason} (at t={current_time!r} s)")
            if step_size == self._step_h:  # the step of last time: the same number of samples (Ts is fixed)
                n = self._step_n
            else:
                Ts = self._model.params.Ts
                n = samples_in(step_size, Ts)
                if n is None:
                    return self._fail(f"communication step {step_size!r} s at t={current_time!r} s is not a whole "
                                      f"multiple of the sample period Ts={Ts!r} s the filters are discretized for")
                self._step_h, self._step_n = step_size, n
            if pending:
                if self._tunables_changed():
                    self._model.retune(self._params())
                    self._tunables_applied()
                self._parameters_checked()
            if n == 1:  # _sample(commit=True), inlined: one Python call less per step
                u = self._input_values(self)
                reason = None if math.isfinite(sum(u)) else self._input_problem(u)
                if reason is None:
                    reason = self._publish(u, commit=True)
            else:
                reason = self._samples(n)
            if reason is not None:
                return self._fail(f"{reason} at t={current_time!r} s")
            return True
        except Exception as exc:
            return self._fail(f"{type(exc).__name__}: {exc} at t={current_time!r} s")

    def _samples(self, n: int) -> str | None:
        """Compute ``n`` samples with the inputs held; on a refusal restore the model and outputs, return the reason."""
        model = copy.deepcopy(self._model)
        outputs = {name: getattr(self, name) for name in self._output_names()}
        reason, done = None, False
        try:
            for _ in range(n):
                reason = self._sample(commit=True)
                if reason is not None:
                    break
            else:
                done = True
        finally:
            if not done:  # refused, or an exception: as if the step had not been asked
                self._model = model
                for name, value in outputs.items():
                    setattr(self, name, value)
        return reason

    def _output_names(self) -> tuple[str, ...]:
        return tuple(v.name for v in self.vars.values() if v.causality == Causality.output)

    def to_xml(self, model_options=None):
        """Model description declaring the step rule (whole multiples of ``Ts``).

        ``canHandleVariableCommunicationStepSize="false"`` and the vendor annotation
        ``<Tool name="lpmsm-cosim"><CommunicationStep multipleOf=<default Ts> parameter="Ts"/>``,
        placed where FMI 2.0 puts ``VendorAnnotations`` (after ``DefaultExperiment``); in an
        FMI 3.0 build the same element in ``<Annotations><Annotation type="lpmsm-cosim">``, where
        FMI 3.0 puts it.
        """
        from xml.etree.ElementTree import Element, SubElement

        root = super().to_xml({} if model_options is None else model_options)
        root.find("CoSimulation").set("canHandleVariableCommunicationStepSize", "false")
        if FMI_VERSION == 3:
            annotations = Element("Annotations")
            tool = SubElement(annotations, "Annotation", type=STEP_ANNOTATION_TOOL)
        else:
            annotations = Element("VendorAnnotations")
            tool = SubElement(annotations, "Tool", name=STEP_ANNOTATION_TOOL)
        SubElement(tool, "CommunicationStep", multipleOf=repr(float(self.Ts)), parameter="Ts")
        if FMI_VERSION == 3:  # FMI 3.0: the last child
            root.append(annotations)
        else:
            children = list(root)
            root.insert(children.index(root.find("ModelVariables")), annotations)
        return root


def declare_no_feedthrough(root) -> None:
    """Declare ``dependencies=""`` (no direct feedthrough) on every output of model description ``root``.

    FMI 2.0 lists the outputs as ``ModelStructure/Outputs/Unknown``, FMI 3.0 as ``ModelStructure/Output``.
    """
    path = "ModelStructure/Output" if FMI_VERSION == 3 else "ModelStructure/Outputs/Unknown"
    for unknown in root.iterfind(path):
        unknown.set("dependencies", "")


class IndependentTime:
    """FMI 3.0's independent variable ``time`` [s], for the FMI 3.0 builds (put first among the bases).

    FMI 3.0 requires exactly one variable of causality ``independent`` (FMI 2.0 has it implicitly);
    its value is the end of the last accepted step (the start time before the first step).
    """

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.time = 0.0
        self.register_variable(Real("time", causality=Causality.independent, variability=Variability.continuous,
                                    description="Simulation time [s]: the end of the last accepted step"))

    def do_step(self, current_time, step_size):
        accepted = super().do_step(current_time, step_size)
        if accepted:
            self.time = current_time + step_size
        return accepted
