"""fmpy adapter: one FMI 2.0 or 3.0 co-simulation FMU behind the master's :class:`~lpmsm.orchestrator.master.Unit` protocol.

Two parts:

- :func:`describe` reads a model description into plain data (:class:`FmuInfo`),
  used to check a scenario before anything is instantiated;
- :class:`FmuUnit` instantiates and initializes the FMU and gives the master
  ``bind`` / ``outputs`` / ``step`` / ``set_value``.

The fast path: value references are resolved and ctypes arrays allocated once in
``bind``; values are exchanged in one batched call per FMI type through fmpy's raw
function pointers (``fmu._functions["fmi2SetReal"]``, bound with
:func:`functools.partial`), so a step is three ctypes calls for an all-Real unit.
Return codes are compared with ``> Warning`` inline; every status above Warning,
from any call, becomes an :class:`~lpmsm.orchestrator.errors.FmuError` in one place,
:meth:`FmuUnit._fail`, carrying unit, function, status and time (except an FMU's request
to end the simulation, a :class:`~lpmsm.orchestrator.errors.TerminationRequest` that the
master turns into a normal end).  A non-finite
Real output is found with one ``sum`` per step and reported by variable.
"""
from __future__ import annotations

import ctypes
import hashlib
import itertools
import math
import shutil
import tempfile
from collections import deque
from dataclasses import dataclass
from fractions import Fraction
from functools import partial
from pathlib import Path
from typing import Any, Sequence

from lpmsm.orchestrator.errors import FmuError, ScenarioError, TerminationRequest

__all__ = ["VariableInfo", "FmuInfo", "describe", "FmuUnit", "KINDS", "STATUS"]

STATUS = ("OK", "Warning", "Discard", "Error", "Fatal", "Pending")
KINDS = ("real", "integer", "boolean", "string")

_KIND_OF_TYPE = {"Real": "real", "Float64": "real", "Float32": "real",
                 "Integer": "integer", "Enumeration": "integer", "Int8": "integer", "UInt8": "integer",
                 "Int16": "integer", "UInt16": "integer", "Int32": "integer", "UInt32": "integer",
                 "Int64": "integer", "UInt64": "integer", "Boolean": "boolean", "String": "string"}


@dataclass(frozen=True, slots=True, kw_only=True)
class VariableInfo:
    """One model variable as the master sees it.

    ``depends_on`` (outputs only): names of the inputs the output depends on directly;
    ``None`` when the model description declares no dependencies, which FMI defines as
    depending on all inputs.
    """

    name: str
    vr: int
    type: str
    kind: str | None
    causality: str
    variability: str
    start: str | None
    unit: str | None
    description: str
    depends_on: tuple[str, ...] | None = None
    array: bool = False

    def type_text(self) -> str:
        """The declared type as a message shows it (``Float64``, ``Float64 array``)."""
        return f"{self.type} array" if self.array else self.type


@dataclass(frozen=True, slots=True, kw_only=True)
class FmuInfo:
    """What the master needs of a model description, plus the file's checksum.

    ``step_multiple_of`` (seconds) and ``step_parameter``: the FMU takes only communication
    steps that are whole multiples of the parameter ``step_parameter`` (default value
    ``step_multiple_of``), from the vendor annotation ``<Tool name="lpmsm-cosim">
    <CommunicationStep multipleOf=... parameter=.../>`` (FMI 3.0: ``<Annotation type="lpmsm-cosim">``,
    :func:`_step_annotation`); None when
    the model description has none.
    """

    path: Path
    fmi_version: str
    model_name: str
    guid: str
    model_identifier: str
    generation_tool: str
    sha256: str
    variables: dict[str, VariableInfo]
    can_handle_variable_step: bool
    only_once_per_process: bool
    needs_execution_tool: bool
    step_multiple_of: Fraction | None = None
    step_parameter: str | None = None

    def inputs(self) -> list[str]:
        return [v.name for v in self.variables.values() if v.causality == "input"]

    def outputs(self) -> list[str]:
        return [v.name for v in self.variables.values() if v.causality == "output"]

    def feedthrough(self, output: str) -> tuple[str, ...]:
        """Inputs that ``output`` depends on directly (all inputs if undeclared)."""
        deps = self.variables[output].depends_on
        return tuple(self.inputs()) if deps is None else deps


def _sha256(path: Path) -> str:
    digest = hashlib.sha256()
    with open(path, "rb") as fh:
        for chunk in iter(lambda: fh.read(1 << 20), b""):
            digest.update(chunk)
    return digest.hexdigest()


def _fmi_version(path: Path) -> str | None:
    """The ``fmiVersion`` attribute of the model description, or None if unreadable."""
    import xml.etree.ElementTree as ET
    import zipfile

    try:
        with zipfile.ZipFile(path) as zf:
            return ET.fromstring(zf.read("modelDescription.xml")).get("fmiVersion")
    except (OSError, KeyError, zipfile.BadZipFile, ET.ParseError):
        return None


#: ``name`` of the vendor annotation tool whose ``CommunicationStep`` declares the step rule.
STEP_ANNOTATION_TOOL = "lpmsm-cosim"


def _step_annotation(path: Path) -> tuple[Fraction | None, str | None]:
    """``(multipleOf, parameter)`` of the FMU's ``CommunicationStep`` vendor annotation, or (None, None).

    FMI 2.0 puts it in ``VendorAnnotations/Tool[@name]``, FMI 3.0 in ``Annotations/Annotation[@type]``.
    """
    import xml.etree.ElementTree as ET
    import zipfile

    try:
        with zipfile.ZipFile(path) as zf:
            root = ET.fromstring(zf.read("modelDescription.xml"))
    except (OSError, KeyError, zipfile.BadZipFile, ET.ParseError):
        return None, None
    tools = [(tool, tool.get("name")) for tool in root.iterfind("VendorAnnotations/Tool")]
    tools += [(tool, tool.get("type")) for tool in root.iterfind("Annotations/Annotation")]
    for tool, tool_name in tools:
        step = tool.find("CommunicationStep") if tool_name == STEP_ANNOTATION_TOOL else None
        if step is not None:
            try:
                multiple = Fraction(step.get("multipleOf", ""))
            except (ValueError, ZeroDivisionError):
                return None, None
            return (multiple if multiple > 0 else None), step.get("parameter") or None
    return None, None


def describe(path: Path | str, *, name: str = "") -> FmuInfo:
    """Read the model description of the FMU file ``path``.

    Raises
    ------
    ScenarioError
        The file is missing, is not an FMU, is FMI 1.0, or has no co-simulation interface.
    """
    from fmpy import read_model_description

    path = Path(path)
    who = f"FMU {name!r}: " if name else ""
    if not path.is_file():
        raise ScenarioError(f"{who}FMU file {path} not found")
    version = _fmi_version(path)
    if version is not None and not version.startswith(("2.", "3.")):
        raise ScenarioError(f"{who}{path} is FMI {version}; the master runs FMI 2.0 and 3.0 co-simulation FMUs")
    try:
        md = read_model_description(str(path), validate=False)
    except Exception as exc:  # fmpy raises plain Exception for bad archives / XML
        raise ScenarioError(f"{who}{path} is not a readable FMU ({str(exc).splitlines()[0] if str(exc) else type(exc).__name__})") from None
    if md.fmiMajorVersion not in (2, 3):
        raise ScenarioError(f"{who}{path} is FMI {md.fmiVersion}; the master runs FMI 2.0 and 3.0 co-simulation FMUs")
    if md.coSimulation is None:
        raise ScenarioError(f"{who}{path} has no co-simulation interface (Model Exchange only); the master runs co-simulation FMUs")
    deps: dict[str, tuple[str, ...] | None] = {}
    for unknown in md.outputs:
        if unknown.dependencies is None:
            deps[unknown.variable.name] = None
        else:
            deps[unknown.variable.name] = tuple(v.name for v in unknown.dependencies if v.causality == "input")
    variables = {}
    for v in md.modelVariables:
        unit = v.unit or (v.declaredType.unit if v.declaredType is not None and hasattr(v.declaredType, "unit") else None)
        kind = _KIND_OF_TYPE.get(v.type)
        if v.dimensions:
            kind = None  # arrays are not exchanged by this master
        variables[v.name] = VariableInfo(name=v.name, vr=v.valueReference, type=v.type, kind=kind,
                                         causality=v.causality or "local", variability=v.variability or "continuous",
                                         start=v.start, unit=unit or None, description=v.description or "",
                                         depends_on=deps.get(v.name) if v.causality == "output" else None,
                                         array=bool(v.dimensions))
    cs = md.coSimulation
    multiple_of, step_parameter = _step_annotation(path)
    return FmuInfo(path=path.resolve(), fmi_version=md.fmiVersion, model_name=md.modelName or "",
                   guid=md.guid or "", model_identifier=cs.modelIdentifier, generation_tool=md.generationTool or "",
                   sha256=_sha256(path), variables=variables,
                   can_handle_variable_step=bool(cs.canHandleVariableCommunicationStepSize),
                   only_once_per_process=bool(cs.canBeInstantiatedOnlyOncePerProcess),
                   needs_execution_tool=bool(cs.needsExecutionTool),
                   step_multiple_of=multiple_of, step_parameter=step_parameter)


# ----------------------------------------------------------------------------- the adapter

#: Model-description type -> (suffix of the fmi2Get/fmi2Set functions, C type of a value).
_ACCESS2 = {"Real": ("Real", ctypes.c_double), "Integer": ("Integer", ctypes.c_int),
            "Enumeration": ("Integer", ctypes.c_int), "Boolean": ("Boolean", ctypes.c_int),
            "String": ("String", ctypes.c_char_p)}
#: The same for FMI 3.0, where an Enumeration is exchanged with the Int64 functions (FMI 3.0, 2.4.7.4).
_ACCESS3 = {"Float64": ("Float64", ctypes.c_double), "Float32": ("Float32", ctypes.c_float),
            "Int8": ("Int8", ctypes.c_int8), "UInt8": ("UInt8", ctypes.c_uint8),
            "Int16": ("Int16", ctypes.c_int16), "UInt16": ("UInt16", ctypes.c_uint16),
            "Int32": ("Int32", ctypes.c_int32), "UInt32": ("UInt32", ctypes.c_uint32),
            "Int64": ("Int64", ctypes.c_int64), "UInt64": ("UInt64", ctypes.c_uint64),
            "Enumeration": ("Int64", ctypes.c_int64), "Boolean": ("Boolean", ctypes.c_bool),
            "String": ("String", ctypes.c_char_p)}


# FMI 2.0 log messages. fmpy's C proxy (fmpy.logging.addLoggerProxy) formats the variadic
# message and forwards it to ONE process-wide Python callback (a static in its library):
# the last one registered. A callback per unit would leave that static dangling once the
# unit is gone, so there is a single callback, created once and never freed, which routes
# each message by the componentEnvironment the unit passed to fmi2Instantiate.
_ENV_IDS = itertools.count(1)
_MESSAGES: dict[int, deque] = {}
_LOGGER = None


def _keep(messages: deque, status: int, message: bytes | None) -> None:
    text = " ".join((message or b"").decode("utf-8", "replace").split())  # one line
    messages.append(f"[{STATUS[status] if 0 <= status < 6 else status}] {text}")


def _route(env, instance, status, category, message) -> None:
    messages = _MESSAGES.get(env or 0)
    if messages is not None:
        _keep(messages, status, message)
    else:  # an FMU instantiated by other fmpy code with fmpy's default callbacks
        from fmpy.fmi1 import printLogMessage

        printLogMessage(env, instance, status, category, message)


def _fmi2_logger():
    """The process-wide FMI 2.0 logger callback (created on first use, kept for the process)."""
    global _LOGGER
    if _LOGGER is None:
        from fmpy.fmi2 import fmi2CallbackLoggerTYPE

        _LOGGER = fmi2CallbackLoggerTYPE(_route)
    return _LOGGER


class _Group:
    """Preallocated arrays and bound calls for the variables of one FMI type."""

    __slots__ = ("kind", "names", "positions", "values", "call", "fname")

    def __init__(self, kind: str, names: list[str], positions: list[int], values, call, fname: str) -> None:
        self.kind = kind
        self.names = names
        self.positions = positions
        self.values = values
        self.call = call
        self.fname = fname


def _encode(kind: str, value: Any) -> Any:
    if kind == "string":
        return str(value).encode("utf-8")
    if kind == "boolean":
        return bool(value)
    return value


def _decode(kind: str, value: Any) -> Any:
    if kind == "string":
        return (value or b"").decode("utf-8")
    if kind == "boolean":
        return bool(value)
    return value


def _release_pythonfmu_state(fmu) -> None:
    """Release the interpreter state of a pythonfmu library before its instance is freed.

    pythonfmu's wrapper (0.7.0) keeps a static ``shared_ptr`` that its exit-time destructor
    function releases a second time after the C++ exit handlers freed it, corrupting the
    heap of any process that exits with the library loaded (fmpy's ``dlclose`` leaves the
    first copy of each library loaded): an abort at exit ("corrupted double-linked list")
    in a run of many instantiations.  ``finalizePythonInterpreter``, the function that
    destructor calls, empties the pointer; called here, at every free, the exit handlers
    find it empty and there is nothing to release twice.  In a Python host it only deletes
    the wrapper's small state object (the interpreter is the host's; the next instance
    makes a new one).  The project's own FMUs carry a corrected binary
    (``lpmsm.fmus.pythonfmu_patch``); this keeps the engine immune for other pythonfmu FMUs.
    """
    dll = getattr(fmu, "dll", None)
    release = getattr(dll, "finalizePythonInterpreter", None) if dll is not None else None
    if release is not None:
        release.restype = None
        release.argtypes = []
        release()


class FmuUnit:
    """An instantiated, initialized FMU that the master can step.

    Parameters
    ----------
    name : str
        Instance name (used in every message).
    info : FmuInfo
        From :func:`describe`.
    start : sequence of (str, value)
        Start values set before initialization.
    inputs : sequence of (str, value)
        Input values at the start time, set in initialization mode.
    stop_time : float
        Passed to ``setupExperiment`` / ``enterInitializationMode`` (seconds).
    """

    def __init__(self, name: str, info: FmuInfo, start: Sequence[tuple[str, Any]] = (), *,
                 inputs: Sequence[tuple[str, Any]] = (), stop_time: float | None = None) -> None:
        import fmpy

        self.name = name
        self.info = info
        self.version = 3 if info.fmi_version.startswith("3") else 2
        self.messages: deque[str] = deque(maxlen=20)
        self._env = next(_ENV_IDS)
        _MESSAGES[self._env] = self.messages
        self.time = 0.0
        self._dead = False
        self._fmu = None
        self._dir = tempfile.mkdtemp(prefix=f"lpmsm_{name}_")
        try:
            fmpy.extract(str(info.path), unzipdir=self._dir)
            self._instantiate(stop_time, start, inputs)
        except BaseException:
            self.close()
            raise

    # --------------------------------------------------------------- life cycle
    def _instantiate(self, stop_time: float | None, start: Sequence[tuple[str, Any]],
                     inputs: Sequence[tuple[str, Any]]) -> None:
        """Instantiate; set ``start`` values, enter initialization mode, set ``inputs``
        (their values at the start time, as FMI prescribes for inputs), exit it."""
        from fmpy.fmi1 import FMICallException

        kwargs = dict(guid=self.info.guid, unzipDirectory=self._dir, modelIdentifier=self.info.model_identifier,
                      instanceName=self.name)
        try:
            if self.version == 2:
                from fmpy.fmi2 import FMU2Slave, fmi2CallbackFunctions, defaultCallbacks
                from fmpy.logging import addLoggerProxy

                fmu = FMU2Slave(**kwargs)
                self._callbacks = fmi2CallbackFunctions()
                self._callbacks.logger = _fmi2_logger()
                self._callbacks.allocateMemory = defaultCallbacks.allocateMemory
                self._callbacks.freeMemory = defaultCallbacks.freeMemory
                self._callbacks.componentEnvironment = self._env
                addLoggerProxy(ctypes.byref(self._callbacks))
                self._fmu = fmu
                fmu.instantiate(callbacks=self._callbacks, loggingOn=True)
            else:
                from fmpy.fmi3 import FMU3Slave

                fmu = FMU3Slave(**kwargs)
                self._fmu = fmu
                fmu.instantiate(loggingOn=True, logMessage=self._log3)
        except FMICallException as exc:
            self._fail(exc.function, exc.status, 0.0)
        except Exception as exc:
            raise FmuError(f"FMU {self.name!r}: cannot instantiate {self.info.path.name}: {exc}", unit=self.name,
                           function="instantiate", time=0.0) from None
        self._c = fmu.component
        self._f = fmu._functions
        self._bind_out: list[_Group] = []
        self._bind_in: list[_Group] = []
        self._n_out = 0
        self._initialize(start, inputs, stop_time)

    def _initialize(self, start: Sequence[tuple[str, Any]], inputs: Sequence[tuple[str, Any]],
                    stop_time: float | None) -> None:
        """From the instantiated state: experiment, start values, initialization mode with ``inputs``."""
        fmu = self._fmu
        if self.version == 2:
            self._guard(lambda: fmu.setupExperiment(startTime=0.0, stopTime=stop_time), 0.0)
        for var, value in start:
            self.set_value(var, value, 0.0)
        self._guard(lambda: fmu.enterInitializationMode() if self.version == 2 else
                    fmu.enterInitializationMode(startTime=0.0, stopTime=stop_time), 0.0)
        for var, value in inputs:
            self.set_value(var, value, 0.0)
        self._guard(fmu.exitInitializationMode, 0.0)

    @property
    def alive(self) -> bool:
        """True while the instance exists and has not failed fatally (it may be reset)."""
        return self._fmu is not None and not self._dead

    def reset(self, start: Sequence[tuple[str, Any]] = (), *, inputs: Sequence[tuple[str, Any]] = (),
              stop_time: float | None = None) -> None:
        """Back to the state of a fresh instance initialized with ``start`` and ``inputs``:
        ``fmi2Reset``/``fmi3Reset``, then as :meth:`__init__` after instantiation.

        Raises
        ------
        FmuError
            If the FMU cannot reset or initialize again (the caller then loads a fresh instance).
        """
        if not self.alive:
            raise FmuError(f"FMU {self.name!r}: cannot reset a freed or failed instance", unit=self.name,
                           function="reset", time=self.time)
        self.messages.clear()
        self._guard(self._fmu.reset, self.time)
        self.time = 0.0
        self._initialize(start, inputs, stop_time)

    def _log3(self, env, status, category, message) -> None:
        _keep(self.messages, status, message)

    def _guard(self, fn, t: float):
        from fmpy.fmi1 import FMICallException

        try:
            return fn()
        except FMICallException as exc:
            self._fail(exc.function, exc.status, t)

    def _fail(self, function: str, status: int, t: float, variables: Sequence[str] = ()) -> None:
        """Raise the :class:`FmuError` for FMI ``function`` returning ``status`` at time ``t``.

        An ``fmi2DoStep`` returning Discard after which ``fmi2GetBooleanStatus(fmi2Terminated)``
        says true is the FMU asking to end the simulation (:meth:`_asks_to_terminate`):
        :class:`TerminationRequest` instead.
        """
        if status == 2 and function == "fmi2DoStep" and self._asks_to_terminate():
            self._terminated(t)
        label = STATUS[status] if 0 <= status < len(STATUS) else f"illegal status {status}"
        if status >= 4 or status < 0:
            self._dead = True
        what = f" ({', '.join(variables)})" if variables else ""
        last = f"; FMU says: {self.messages[-1]}" if self.messages else ""
        raise FmuError(f"FMU {self.name!r}: {function}{what} returned {label} at t = {t!r} s{last}",
                       unit=self.name, function=function, status=label, time=t)

    def _asks_to_terminate(self) -> bool:
        """After a Discard from ``fmi2DoStep``: does the FMU ask to end the simulation?

        Yes when ``fmi2GetBooleanStatus(fmi2Terminated)`` answers OK and true, unless the FMU's
        last log message has status Discard or worse: pythonfmu answers true after every
        ``do_step`` returning False, which is also how its FMUs refuse a step, with an error
        logged to say why; such a step stays an error.
        """
        if self.messages and self.messages[-1].startswith(("[Discard]", "[Error]", "[Fatal]")):
            return False
        value = ctypes.c_int(0)
        try:
            st = self._f["fmi2GetBooleanStatus"](self._c, 3, ctypes.byref(value))  # 3 = fmi2Terminated
        except Exception:  # noqa: BLE001 - an FMU without the function: a plain Discard
            return False
        return st == 0 and bool(value.value)

    def _terminated(self, t: float) -> None:
        last = f"; FMU says: {self.messages[-1]}" if self.messages else ""
        raise TerminationRequest(f"terminated by FMU {self.name!r} at t = {t!r} s{last}", unit=self.name, time=t)

    def close(self) -> None:
        """Terminate and free the instance (skipped after Fatal), remove the extracted files."""
        fmu, self._fmu = self._fmu, None
        if fmu is not None and not self._dead and getattr(fmu, "component", None):
            try:
                fmu.terminate()
            except Exception:  # noqa: BLE001 - cleanup after a failed run must not mask the first error
                pass
            _release_pythonfmu_state(fmu)
            try:
                fmu.freeInstance()
            except Exception:  # noqa: BLE001
                pass
        if self._dir:
            shutil.rmtree(self._dir, ignore_errors=True)
            self._dir = ""
        _MESSAGES.pop(self._env, None)

    # --------------------------------------------------------------- Unit protocol
    def _access(self, var: str, direction: str) -> tuple[str, str, Any]:
        """(kind, FMI function name, C type of a value) for getting or setting ``var``."""
        info = self.info.variables[var]
        suffix, ctype = (_ACCESS2 if self.version == 2 else _ACCESS3)[info.type]
        return info.kind, f"fmi{self.version}{direction}{suffix}", ctype

    def _groups(self, names: Sequence[str], direction: str) -> list[_Group]:
        by_access: dict[tuple, tuple[list[str], list[int]]] = {}
        for pos, var in enumerate(names):
            group_vars, group_positions = by_access.setdefault(self._access(var, direction), ([], []))
            group_vars.append(var)
            group_positions.append(pos)
        groups = []
        for (kind, fname, ctype), (vars_, positions) in by_access.items():
            n = len(vars_)
            vrs = (ctypes.c_uint * n)(*(self.info.variables[v].vr for v in vars_))
            values = (ctype * n)()
            fn = self._f[fname]
            call = partial(fn, self._c, vrs, n, values) if self.version == 2 else partial(fn, self._c, vrs, n, values, n)
            groups.append(_Group(kind, vars_, positions, values, call, fname))
        return groups

    def bind(self, inputs: Sequence[str], outputs: Sequence[str]) -> None:
        """Fix the inputs that :meth:`step` sets and the variables it returns, in these orders."""
        self._bind_in = self._groups(inputs, "Set")
        self._bind_out = self._groups(outputs, "Get")
        self._n_out = len(outputs)
        self._out_names = tuple(outputs)
        self.step = self._make_step()

    def _make_step(self):
        fail = self._fail
        do_step = self._do_step_call()
        ins, outs = self._bind_in, self._bind_out
        get_out = self.outputs
        if len(ins) <= 1 and len(outs) <= 1 and all(g.kind == "real" for g in (*ins, *outs)):
            gin = ins[0] if ins else None
            gout = outs[0] if outs else None
            set_in = gin.call if gin else None
            arr_in = gin.values if gin else None
            get = gout.call if gout else None
            arr_out = gout.values if gout else None
            check = self._check_finite

            def step(t: float, h: float, inputs: Sequence[float]) -> list[float]:
                if set_in is not None:
                    arr_in[:] = inputs
                    st = set_in()
                    if st > 1:
                        fail(gin.fname, st, t, gin.names)
                st = do_step(t, h, 1)
                if st > 1:
                    fail(f"fmi{self.version}DoStep", st, t)
                if get is None:
                    return []
                st = get()
                if st > 1:
                    fail(gout.fname, st, t + h, gout.names)
                vals = arr_out[:]
                s = sum(vals)
                if s - s != 0.0:
                    check(gout, vals, t + h)
                return vals

            return step

        def step_mixed(t: float, h: float, inputs: Sequence[Any]) -> list[Any]:
            for g in ins:
                for j, pos in enumerate(g.positions):
                    g.values[j] = _encode(g.kind, inputs[pos])
                st = g.call()
                if st > 1:
                    fail(g.fname, st, t, g.names)
            st = do_step(t, h, 1)
            if st > 1:
                fail(f"fmi{self.version}DoStep", st, t)
            return get_out(t + h)

        return step_mixed

    def _do_step_call(self):
        fn = self._f[f"fmi{self.version}DoStep"]
        c = self._c
        if self.version == 2:
            return partial(fn, c)  # called as do_step(t, h, 1)
        self._event = ctypes.c_bool()
        self._terminate = ctypes.c_bool()
        self._early = ctypes.c_bool()
        self._last = ctypes.c_double()
        refs = tuple(ctypes.byref(x) for x in (self._event, self._terminate, self._early, self._last))

        def do_step3(t: float, h: float, no_prior: int) -> int:
            st = fn(c, t, h, True, *refs)
            if st <= 2 and self._terminate.value:  # terminateSimulation, with OK, Warning or Discard
                self._terminated(t)
            return st

        return do_step3

    def step(self, t: float, h: float, inputs: Sequence[Any]) -> list[Any]:  # replaced in bind()
        raise RuntimeError("bind() first")

    def outputs(self, t: float = 0.0) -> list[Any]:
        """Current values of the bound outputs (in bind order)."""
        result: list[Any] = [None] * self._n_out
        for g in self._bind_out:
            st = g.call()
            if st > 1:
                self._fail(g.fname, st, t, g.names)
            vals = [_decode(g.kind, v) for v in g.values]
            if g.kind == "real":
                s = sum(vals)
                if s - s != 0.0:
                    self._check_finite(g, vals, t)
            for pos, v in zip(g.positions, vals):
                result[pos] = v
        return result

    def _check_finite(self, group: _Group, vals: Sequence[float], t: float) -> None:
        for var, v in zip(group.names, vals):
            if not math.isfinite(v):
                raise FmuError(f"FMU {self.name!r}: variable {var} is {v!r} (non-finite) at t = {t!r} s "
                               f"({group.fname} after fmi{self.version}DoStep)", unit=self.name,
                               function=group.fname, status="non-finite", time=t)

    def set_value(self, var: str, value: Any, t: float) -> None:
        """Set one variable (start value or event); typed by the model description."""
        kind, fname, ctype = self._access(var, "Set")
        vrs = (ctypes.c_uint * 1)(self.info.variables[var].vr)
        vals = (ctype * 1)(_encode(kind, value))
        fn = self._f[fname]
        st = fn(self._c, vrs, 1, vals) if self.version == 2 else fn(self._c, vrs, 1, vals, 1)
        if st > 1:
            self._fail(fname, st, t, (var,))

    def read(self, names: Sequence[str], t: float = 0.0) -> list[Any]:
        """Values of any variables by name (slow path, for checks and tests)."""
        saved = (self._bind_out, self._n_out)
        try:
            self._bind_out = self._groups(names, "Get")
            self._n_out = len(names)
            return self.outputs(t)
        finally:
            self._bind_out, self._n_out = saved
