"""FMU state snapshots and their byte form (plain JSON, never pickle).

A :class:`Snapshot` is what ``fmi2GetFMUstate`` hands out: deep copies of everything the
next ``doStep`` depends on (parameters, inputs, integrator state incl. solver history and
the applied forces, each held once).
``fmi2SerializeFMUstate`` turns it into UTF-8 JSON::

    {"format": "ancf-fmu-state", "version": 1,
     "model": {"model_identifier": ..., "element": ..., "n_elements": ...
               (, "cells": "<nx>x<ny>" of a plate)},
     "slave": {...}, "integrator": {...} | null}

Arrays are stored as ``{"__ndarray__": dtype, "shape": [...], "data": [...]}``; floats are
written with ``repr`` precision, so a round trip is bit exact.  :func:`decode` only parses
JSON and checks types and shapes - nothing in the bytes is executed or imported - and
raises :class:`StateError` with the reason for anything it does not recognise.
"""
from __future__ import annotations

import json
import math
from dataclasses import dataclass
from typing import Any, Optional

import numpy as np

FORMAT = "ancf-fmu-state"
#: 2: the applied forces only in the integrator state (version 1 also had slave.applied);
#: 3: ``slave.hold``, the root hold of a carried build (null otherwise); 4: the
#: integrator state holds the surface loads (``ancf_model.GeneralizedAlpha/2``)
VERSION = 4
#: hard cap of a serialized state [bytes], whatever the caller's bound; real states are a
#: few kB (see :func:`max_bytes`: 64 MiB is a beam of ~30,000 3D elements)
MAX_BYTES = 64 * 2**20
#: bytes of one number at most: repr of a double is at most 24 characters
#: ("-2.2250738585072014e-308"; 64-bit counters have 19 digits), plus ", " (the default
#: separator of json.dumps; :meth:`Snapshot.to_bytes` writes ",")
NUMBER_BYTES = 26
#: bytes of a name at most beyond its own length: quotes, ": " and slack
NAME_BYTES = 6
#: keys, format strings, identity and array records of a state: ~1.2 kB (measured on
#: beam2d/beam3d states written with json.dumps' default separators); 2 kB leaves room
#: for a longer model identifier
FIXED_BYTES = 2048
_MAX_DEPTH = 6
_DTYPES = {"float64": np.float64, "int64": np.int64, "bool": np.bool_}
_ARRAY_KEYS = {"__ndarray__", "shape", "data"}
_TOP_KEYS = {"format", "version", "model", "slave", "integrator"}
_SLAVE_KEYS = {"initialized", "parameters", "inputs", "start_time", "hold"}
_MODEL_KEYS = {"model_identifier", "element", "n_elements"}
#: the types of the JSON scalars, which :func:`_decode` returns as they are
_SCALARS = frozenset((type(None), bool, int, float, str))
#: the scalar types an array's data may hold, per dtype
_ARRAY_SCALARS = {np.bool_: frozenset((bool,)), np.int64: frozenset((int,)),
                  np.float64: frozenset((int, float))}


class StateError(ValueError):
    """A serialized or in-memory FMU state that cannot be applied."""


@dataclass
class Snapshot:
    """Complete FMU state (plain data; arrays are private copies).

    Attributes
    ----------
    model : dict
        Identity of the FMU that made it: ``model_identifier``, ``element``, ``n_elements``.
    slave : dict
        ``initialized`` (bool), ``parameters`` (name -> value), ``inputs`` (list of float,
        the input vector of ``layout``), ``start_time`` [s], ``hold`` (the root hold of a
        carried build as a list of float, ``ancf_model.FirstOrderHold.get_state``, or
        None).
    integrator : dict or None
        ``ancf_model.GeneralizedAlpha.get_state()`` (with the forces it holds) or None
        before initialisation.
    """

    model: dict
    slave: dict
    integrator: Optional[dict]

    def copy(self) -> "Snapshot":
        """Deep copy (arrays copied)."""
        return Snapshot(dict(self.model), _copy(self.slave), _copy(self.integrator))

    def to_bytes(self) -> bytes:
        """Serialize to UTF-8 JSON (see the module docstring)."""
        doc = {"format": FORMAT, "version": VERSION, "model": self.model,
               "slave": _encode(self.slave), "integrator": _encode(self.integrator)}
        return json.dumps(doc, separators=(",", ":")).encode("utf-8")


def _copy(value):
    if isinstance(value, np.ndarray):
        return value.copy()
    if isinstance(value, dict):
        return {k: _copy(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_copy(v) for v in value]
    return value


def _encode(value: Any) -> Any:
    """Plain-data value -> JSON-compatible value."""
    if value is None or isinstance(value, (bool, str)):
        return value
    if isinstance(value, (int, np.integer)) and not isinstance(value, np.bool_):
        return int(value)
    if isinstance(value, (float, np.floating)):
        return float(value)
    if isinstance(value, np.bool_):
        return bool(value)
    if isinstance(value, np.ndarray):
        name = str(value.dtype)
        if name not in _DTYPES:
            raise StateError(f"cannot serialize an array of dtype {name}")
        return {"__ndarray__": name, "shape": list(value.shape),
                "data": value.ravel().tolist()}
    if isinstance(value, dict):
        return {str(k): _encode(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_encode(v) for v in value]
    raise StateError(f"cannot serialize a value of type {type(value).__name__}")


def _decode_array(doc: dict, where: str) -> np.ndarray:
    dtype = _DTYPES.get(doc["__ndarray__"]) if isinstance(doc["__ndarray__"], str) else None
    shape, data = doc["shape"], doc["data"]
    if dtype is None:
        raise StateError(f"{where}: unsupported array dtype {doc['__ndarray__']!r}")
    if (not isinstance(shape, list) or not all(type(n) is int and n >= 0 for n in shape)
            or not isinstance(data, list) or math.prod(shape) != len(data)):
        raise StateError(f"{where}: array shape {shape!r} does not match its data")
    if not set(map(type, data)) <= _ARRAY_SCALARS[dtype]:
        raise StateError(f"{where}: array data must be {doc['__ndarray__']} numbers")
    try:
        return np.array(data, dtype=dtype).reshape(shape)
    except OverflowError:  # an integer beyond int64 or a float beyond the double range
        raise StateError(f"{where}: array data out of the {doc['__ndarray__']} range") \
            from None


def _decode(value: Any, where: str, depth: int = 0) -> Any:
    """JSON value -> plain-data value; refuses anything unexpected."""
    if depth > _MAX_DEPTH:
        raise StateError(f"{where}: nested too deeply")
    if value is None or type(value) in (bool, int, float, str):
        return value
    if isinstance(value, list):
        if _scalars(value, depth):  # the common case, at once (no name per entry)
            return list(value)
        return [_decode(v, f"{where}[{i}]", depth + 1) for i, v in enumerate(value)]
    if isinstance(value, dict):
        if "__ndarray__" in value:
            if set(value) != _ARRAY_KEYS:
                raise StateError(f"{where}: malformed array record")
            return _decode_array(value, where)
        if _scalars(value.values(), depth):
            return dict(value)
        return {k: _decode(v, f"{where}.{k}", depth + 1) for k, v in value.items()}
    raise StateError(f"{where}: unexpected value of type {type(value).__name__}")


def _scalars(values, depth: int) -> bool:
    """Whether :func:`_decode` at ``depth + 1`` returns each of ``values`` as it is
    (JSON scalars, not nested too deeply)."""
    return depth < _MAX_DEPTH and set(map(type, values)) <= _SCALARS


def _check_slave(slave: Any) -> dict:
    if not isinstance(slave, dict) or set(slave) != _SLAVE_KEYS:
        raise StateError(f"'slave' must be an object with the keys {sorted(_SLAVE_KEYS)}")
    if type(slave["initialized"]) is not bool:
        raise StateError("'slave.initialized' must be true or false")
    if not isinstance(slave["parameters"], dict) or not all(
            type(v) in (int, float) for v in slave["parameters"].values()):
        raise StateError("'slave.parameters' must map names to numbers")
    vec = slave["inputs"]
    if not isinstance(vec, list) or not all(type(x) in (int, float) for x in vec):
        raise StateError("'slave.inputs' must be a list of numbers")
    hold = slave["hold"]
    if hold is not None and (not isinstance(hold, list)
                             or not all(type(x) in (int, float) for x in hold)):
        raise StateError("'slave.hold' must be null or a list of numbers")
    if type(slave["start_time"]) is not float or not math.isfinite(slave["start_time"]):
        raise StateError(f"'slave.start_time' must be a finite number [s], got "
                         f"{slave['start_time']!r}"[:120])
    return slave


def max_bytes(n_numbers: int, names) -> int:
    """Largest serialized state with this many numbers and these names [bytes].

    Parameters
    ----------
    n_numbers : int
        Numbers in the state (vector entries, scalars, counters, array shapes).
    names : iterable of str
        Names of variable length (e.g. the parameter names).
    """
    return NUMBER_BYTES * n_numbers + sum(len(n) + NAME_BYTES for n in names) + FIXED_BYTES


def check_size(size: int, limit: Optional[int] = None) -> None:
    """Refuse (:class:`StateError`) a serialized state larger than ``limit`` bytes.

    ``limit`` is the largest size this FMU's own states can have (:func:`max_bytes`),
    never more than :data:`MAX_BYTES`.
    """
    limit = MAX_BYTES if limit is None else min(int(limit), MAX_BYTES)
    if size > limit:
        raise StateError(f"serialized state of {size} bytes is larger than the "
                         f"{limit} bytes a state of this FMU can have")


def decode(data: bytes, limit: Optional[int] = None) -> Snapshot:
    """Parse serialized state bytes.

    The size is checked before anything is decoded, so refusing a large blob costs
    nothing.

    Parameters
    ----------
    data : bytes
        Output of :meth:`Snapshot.to_bytes`.
    limit : int, optional
        Largest size this FMU's own states can have [bytes] (:func:`max_bytes`); never
        more than :data:`MAX_BYTES`.

    Returns
    -------
    Snapshot

    Raises
    ------
    StateError
        If the bytes are not a state of this format and version (the message says why).
    """
    check_size(len(data), limit)
    try:
        doc = json.loads(bytes(data).decode("utf-8"))
    except (ValueError, RecursionError) as exc:  # incl. UnicodeDecodeError, JSONDecodeError
        raise StateError(f"not an ancf-fmu state (not UTF-8 JSON: {exc})") from None
    if not isinstance(doc, dict) or doc.get("format") != FORMAT:
        raise StateError(f"not an ancf-fmu state (no \"format\": \"{FORMAT}\" header)")
    if doc.get("version") != VERSION:
        raise StateError(f"state format version {doc.get('version')!r} is not supported "
                         f"(expected {VERSION})")
    if set(doc) != _TOP_KEYS:
        raise StateError(f"state must have exactly the keys {sorted(_TOP_KEYS)}")
    model = doc["model"]
    if not isinstance(model, dict) or set(model) - {"cells"} != _MODEL_KEYS or not all(
            type(v) in (int, str) for v in model.values()):
        raise StateError(f"'model' must be an object of strings and integers with the keys "
                         f"{sorted(_MODEL_KEYS)} (and a plate's 'cells')")
    slave = _check_slave(_decode(doc["slave"], "slave"))
    integrator = doc["integrator"]
    if integrator is not None:
        if not isinstance(integrator, dict):
            raise StateError("'integrator' must be an object or null")
        integrator = _decode(integrator, "integrator")
    return Snapshot(model, slave, integrator)
