"""The fabric library and fabric files.

``get("cotton")`` returns a library fabric; ``get("my/fabric.toml")`` (or ``.json``) reads a
user's file; ``get("lab.toml#twill")`` picks one entry of a multi-fabric file. ``names()``
lists the library. A file holds either one entry at its top level, or a table ``fabrics``
of named entries (the library's own format, py/fabricdrape/data/fabrics.toml). Keys and
units are given by fabricdrape.fabric_schema; unknown keys, unknown units, non-numbers and
missing fields are refused with the file, the entry and the field named.
"""

from __future__ import annotations

import difflib
import json
import tomllib
from functools import lru_cache
from importlib import resources
from pathlib import Path
from typing import Any

from . import fabric_schema as schema
from .errors import InvalidInputError
from .fabric import Fabric

__all__ = ["get", "names", "load_file", "from_entry", "LIBRARY"]

#: The library file shipped with the package.
LIBRARY = "fabrics.toml"


def _read_table(path: Path) -> dict[str, Any]:
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InvalidInputError(f"fabric file {path}: no such file") from None
    except OSError as e:
        raise InvalidInputError(f"fabric file {path}: cannot read: {e.strerror}") from None
    try:
        if path.suffix.lower() == ".json":
            data = json.loads(text)
        else:
            data = tomllib.loads(text)
    except (tomllib.TOMLDecodeError, json.JSONDecodeError, UnicodeDecodeError) as e:
        kind = "JSON" if path.suffix.lower() == ".json" else "TOML"
        raise InvalidInputError(f"fabric file {path}: not valid {kind}: {e}") from None
    if not isinstance(data, dict):
        raise InvalidInputError(f"fabric file {path}: must hold a table/object at top level")
    return data


def _entries(data: dict[str, Any], where: str) -> dict[str, dict[str, Any]]:
    """Named entries of a parsed file: its ``fabrics`` table, or the file as one entry."""
    if "fabrics" in data:
        fabrics = data["fabrics"]
        if not isinstance(fabrics, dict) or not all(isinstance(v, dict) for v in fabrics.values()):
            raise InvalidInputError(f"{where}: 'fabrics' must be a table of named fabric tables")
        return fabrics
    name = data.get("name", Path(where).stem)
    return {str(name): {k: v for k, v in data.items() if k not in ("format", "version")}}


def from_entry(entry: dict[str, Any], *, name: str, where: str = "fabric") -> Fabric:
    """A Fabric from one parsed entry (see fabric_schema), converting units to SI.

    Raises InvalidInputError naming ``where``, the entry and every bad field."""
    context = f"{where}: fabric '{name}'"
    model = entry.get("model", "moduli")
    if model not in schema.MODELS:
        raise InvalidInputError(
            f"{context}: model = {model!r}: must be one of {', '.join(schema.MODELS)}")
    fields = schema.MODELS[model]
    problems: list[str] = []
    units = entry.get("units", {})
    if not isinstance(units, dict):
        problems.append(f"units = {units!r}: must be a table of field -> unit")
        units = {}
    if units and model == "kes":
        problems.append("units: KES entries use the fixed KES units (see `fabric schema`)")
    values: dict[str, Any] = {}
    for key, value in entry.items():
        if key in schema.META_KEYS:
            continue
        if key not in fields:
            close = difflib.get_close_matches(key, list(fields) + list(schema.META_KEYS), n=1)
            hint = f" (did you mean {close[0]!r}?)" if close else ""
            problems.append(f"{key}: unknown field for model '{model}'{hint}")
            continue
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            problems.append(f"{key} = {value!r}: must be a number")
            continue
        factor = 1.0
        if key in units:
            kind = fields[key].kind
            table = schema.UNITS.get(kind, {})
            if units[key] not in table:
                problems.append(f"units.{key} = {units[key]!r}: must be one of "
                                f"{', '.join(table) or schema.KES_UNITS.get(key, '?')}")
                continue
            factor = table[units[key]]
        values[key] = float(value) * factor
    for key in units:
        if key not in fields:
            problems.append(f"units.{key}: names no field of model '{model}'")
    for key, f in fields.items():
        if f.required and key not in entry:
            problems.append(f"{key} = missing: required ({f.doc})")
    if problems:
        n = len(problems)
        raise InvalidInputError(f"{context}: {n} problem{'s' if n > 1 else ''}\n  "
                                + "\n  ".join(problems))
    meta = {"name": name, "source": entry.get("source")}
    try:
        if model == "kes":
            return Fabric.from_kes(**meta, **values)
        if model == "bias":
            return Fabric.from_bias(**meta, **values)
        return Fabric(**meta, **values)
    except InvalidInputError as e:
        raise InvalidInputError(f"{context}: {e}") from None


def load_file(path: str | Path, entry: str | None = None) -> Fabric:
    """The fabric in ``path`` (TOML or JSON); ``entry`` picks one of several."""
    path = Path(path)
    entries = _entries(_read_table(path), str(path))
    if entry is None:
        if len(entries) != 1:
            raise InvalidInputError(
                f"fabric file {path}: holds {len(entries)} fabrics ({', '.join(entries)}); "
                f"pick one with '{path}#NAME'")
        entry = next(iter(entries))
    if entry not in entries:
        raise InvalidInputError(
            f"fabric file {path}: no fabric named {entry!r} (it has: {', '.join(entries)})")
    return from_entry(entries[entry], name=entry, where=str(path))


@lru_cache(maxsize=1)
def _library() -> dict[str, dict[str, Any]]:
    text = resources.files("fabricdrape.data").joinpath(LIBRARY).read_text(encoding="utf-8")
    return _entries(tomllib.loads(text), LIBRARY)


def names() -> list[str]:
    """Names of the library's fabrics, in file order."""
    return list(_library())


def describe(name: str) -> str:
    """The library entry's description and source."""
    e = _library()[name]
    return f"{e.get('description', '')} [{e.get('source', '')}]"


def get(name_or_path: str | Path) -> Fabric:
    """A library fabric by name, or a fabric file by path (``path#entry`` picks one entry).

    Raises InvalidInputError for an unknown name (with the closest names) or a bad file."""
    text = str(name_or_path)
    lib = _library()
    if text in lib:
        return from_entry(lib[text], name=text, where=LIBRARY)
    base, _, entry = text.partition("#")
    p = Path(base)
    if p.suffix.lower() in (".toml", ".json") or p.exists():
        return load_file(p, entry or None)
    close = difflib.get_close_matches(text, list(lib), n=3)
    hint = f"; did you mean {', '.join(close)}?" if close else ""
    raise InvalidInputError(
        f"fabric {text!r}: not a library fabric ({', '.join(lib)}) and not a "
        f".toml/.json file{hint}")
