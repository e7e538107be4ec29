"""Read scenario files: YAML, includes, merging and ``--set`` overrides, recording where each key was set.

The only module that reads the YAML text; :mod:`~lpmsm.orchestrator.scenario_parse` maps
the merged mapping it returns onto the scenario dataclasses.

``include`` (a path or a list of paths, relative to the including file) merges
base scenarios first, in order, then the including file on top:

- mappings merge key by key, recursively;
- any other value (number, string, list) replaces the base value whole;
- a key set to ``null`` removes that key from the merged result.

While merging, the file that set each key path is recorded (the origins, see
:class:`~lpmsm.orchestrator.problems.Origins`), once, for every later check to name.
"""
from __future__ import annotations

import copy
import re
from pathlib import Path
from typing import Any, Iterable

import yaml

from lpmsm.orchestrator.errors import ScenarioError, short, suggest
from lpmsm.orchestrator.problems import KeyPath, Problems, key_text as _key_text, longest_prefix

__all__ = ["read_yaml", "parse_yaml", "merge", "merge_tracked", "load_merged", "apply_overrides"]


class _Loader(yaml.SafeLoader):
    """YAML 1.1 safe loader that also reads ``2e-4`` and ``1E3`` as floats (YAML 1.2 does; 1.1
    wants a dot, so PyYAML would otherwise hand such numbers on as strings)."""


_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9][0-9_]*)(?:\.[0-9_]*)?[eE][-+]?[0-9]+$"),
    list("-+0123456789"))


def read_yaml(path: Path) -> Any:
    """Parse one YAML file (UTF-8, every mapping key once).

    Raises
    ------
    ScenarioError
        One line for a file that cannot be read, is not UTF-8 (naming the byte and its
        offset) or is not valid YAML; one line per key given twice in the same mapping.
    """
    try:
        raw = path.read_bytes()
    except FileNotFoundError:
        raise ScenarioError(f"{path}: scenario file not found") from None
    except OSError as exc:
        raise ScenarioError(f"{path}: cannot read scenario file ({exc.strerror})") from None
    return parse_yaml(decode_utf8(raw, path), path)


def parse_yaml(text: str, path: Path) -> Any:
    """Parse YAML ``text`` read from ``path`` (a file, or the file holding it), as :func:`read_yaml` does."""
    loader = None
    try:
        loader = _Loader(text)
        node = loader.get_single_node()
        if node is None:
            return None
        duplicates = list(_duplicate_keys(node, (), set()))
        if duplicates:
            lines = [f"{path}: {_key_text(key)}: duplicate key, set "
                     f"{f'twice at line {first}' if first == again else f'at line {first} and again at line {again}'}; "
                     "give each key once" for key, first, again in duplicates]
            raise ScenarioError("\n".join(lines), problems=lines)
        return loader.construct_document(node)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        if isinstance(exc, yaml.reader.ReaderError):  # a control character: no mark, a position
            line = text.count("\n", 0, exc.position) + 1
            raise ScenarioError(f"{path}: invalid YAML at line {line}: unacceptable character "
                                f"#x{exc.character:04x}: special characters are not allowed") from None
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        raise ScenarioError(f"{path}: invalid YAML{where}: {problem}") from None
    except ValueError as exc:  # an integer literal beyond Python's digit limit
        if isinstance(exc, ScenarioError):
            raise
        raise ScenarioError(f"{path}: invalid YAML: {str(exc).splitlines()[0]}") from None
    except RecursionError:
        raise ScenarioError(f"{path}: invalid YAML: nested too deeply") from None
    finally:
        if loader is not None:
            loader.dispose()


def decode_utf8(raw: bytes, path: Path) -> str:
    """``raw`` decoded as UTF-8; else a one-line :class:`ScenarioError` naming the first bad byte and its offset."""
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = raw.count(b"\n", 0, exc.start) + 1
        raise ScenarioError(f"{path}: not UTF-8 text: byte 0x{raw[exc.start]:02x} at offset {exc.start} "
                            f"(line {line}) cannot be decoded; save the file as UTF-8") from None


_MERGE = "tag:yaml.org,2002:merge"


def _duplicate_keys(node: yaml.Node, path: KeyPath, seen: set[int]):
    """Yield (key path, first line, repeated line) for every key given twice in one mapping of ``node``'s tree."""
    if id(node) in seen:  # an alias: its node was walked where the anchor is
        return
    seen.add(id(node))
    if isinstance(node, yaml.MappingNode):
        lines: dict[tuple[str, str], int] = {}
        for key, value in node.value:
            if key.tag == _MERGE or not isinstance(key, yaml.ScalarNode):
                continue
            sub = (*path, key.value)
            line = key.start_mark.line + 1
            if (key.tag, key.value) in lines:
                yield sub, lines[key.tag, key.value], line
            lines.setdefault((key.tag, key.value), line)
            yield from _duplicate_keys(value, sub, seen)
    elif isinstance(node, yaml.SequenceNode):
        for i, item in enumerate(node.value):
            yield from _duplicate_keys(item, (*path, str(i)), seen)


def merge(base: Any, over: Any) -> Any:
    """Deep-merge ``over`` onto ``base`` (rules in the module docstring); the inputs are not changed."""
    return _merge(base, {(): Path()}, over, {(): Path()})[0]


def merge_tracked(base: Any, base_files: dict[KeyPath, Path], over: Any,
                  over_files: dict[KeyPath, Path]) -> tuple[Any, dict[KeyPath, Path]]:
    """:func:`merge`, also merging the files that set each key path (as :func:`load_merged` returns them)."""
    return _merge(base, base_files, over, over_files)


def _lookup(origins: dict[KeyPath, Path], path: KeyPath) -> Path:
    head = longest_prefix(origins, path)
    return Path() if head is None else origins[head]


def _merge(base: Any, base_origins: dict[KeyPath, Path], over: Any, over_origins: dict[KeyPath, Path],
           path: KeyPath = ()) -> tuple[Any, dict[KeyPath, Path]]:
    """Merge and track which file each key path came from."""
    origins = dict(base_origins)
    if isinstance(base, dict) and isinstance(over, dict):
        result = dict(base)
        for key, value in over.items():
            sub = (*path, str(key))
            if value is None:
                result.pop(key, None)
                origins = {k: v for k, v in origins.items() if k[:len(sub)] != sub}
            elif key in result:
                result[key], origins = _merge(result[key], origins, value, over_origins, sub)
            else:
                result[key] = copy.deepcopy(value)
                origins = {k: v for k, v in origins.items() if k[:len(sub)] != sub}
                origins[sub] = _lookup(over_origins, sub)
                origins.update({k: v for k, v in over_origins.items() if k[:len(sub)] == sub})
        return result, origins
    origins = {k: v for k, v in origins.items() if k[:len(path)] != path or not path}
    origins[path] = _lookup(over_origins, path)
    origins.update({k: v for k, v in over_origins.items() if k[:len(path)] == path and path})
    return copy.deepcopy(over), origins


def load_merged(path: Path, chain: tuple[Path, ...] = ()) -> tuple[dict, dict[KeyPath, Path]]:
    """Load ``path`` with its includes merged.

    Returns
    -------
    data : dict
        The merged mapping (``include`` removed).
    files : dict of key path to Path
        The file that set each key path (``()``: ``path`` itself), for
        :class:`~lpmsm.orchestrator.problems.Origins`.

    Raises
    ------
    ScenarioError
        At the first file that cannot be read, is not a mapping, or includes in a circle.
    """
    path = path.resolve()
    if path in chain:
        cycle = " -> ".join(p.name for p in (*chain, path))
        raise ScenarioError(f"{chain[-1]}: include: circular include {cycle}")
    if chain and not path.is_file():
        raise ScenarioError(f"{chain[-1]}: include: included scenario {path} not found")
    data = read_yaml(path)
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise ScenarioError(f"{path}: (top level): expected a mapping of scenario keys, got {type(data).__name__}")
    includes = data.get("include", [])
    if isinstance(includes, str):
        includes = [includes]
    if not isinstance(includes, list) or not all(isinstance(i, str) and i.isprintable() for i in includes):
        raise ScenarioError(f"{path}: include: expected a file name or a list of file names, got {short(includes)}")
    merged: dict = {}
    origins: dict[KeyPath, Path] = {(): path}
    for inc in includes:
        base, base_origins = load_merged(path.parent / inc, (*chain, path))
        merged, origins = _merge(merged, origins, base, base_origins)
    own = {k: v for k, v in data.items() if k != "include"}
    merged, origins = _merge(merged, origins, own, {(): path})
    return merged, origins


def apply_overrides(data: dict, overrides: Iterable[str], problems: Problems) -> tuple[dict, dict[KeyPath, str]]:
    """Apply ``--set fmu.param=value`` overrides to the merged mapping (start values).

    Returns
    -------
    data : dict
        A copy of ``data`` with the start values set.
    options : dict of key path to str
        The option that set each start value (``("fmus", "plant", "start", "M")`` ->
        ``"--set plant.M"``), for :class:`~lpmsm.orchestrator.problems.Origins`.
    """
    data = copy.deepcopy(data)
    options: dict[KeyPath, str] = {}
    fmus = data.get("fmus") if isinstance(data.get("fmus"), dict) else {}
    for item in overrides:
        where = (f"--set {item}",)  # reported as the option was written, like wiring's "--set fmu.var"
        name, sep, text = item.partition("=")
        unit, dot, var = name.strip().partition(".")
        if not sep or not dot or not unit or not var:
            problems.add(where, "expected FMU.VARIABLE=VALUE, e.g. plant.M=13.65")
            continue
        if unit not in fmus:
            problems.add(where, f"no FMU named {short(unit)} in the scenario{suggest(unit, fmus)}")
            continue
        try:
            value = yaml.load(text, Loader=_Loader) if text.strip() else None
        except yaml.YAMLError:
            value = text
        if value is None or isinstance(value, (list, dict)):
            problems.add(where, f"expected a number, boolean or string value, got {short(text)}")
            continue
        spec = fmus[unit] if isinstance(fmus[unit], dict) else {}
        start = spec.setdefault("start", {})
        if isinstance(start, dict):
            start[var] = value
            options["fmus", unit, "start", var] = f"--set {unit}.{var}"
    return data, options
