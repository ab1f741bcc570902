"""Strict loading of configuration mappings (YAML files, ROS parameters) into frozen dataclasses.

Every configuration of the project goes through `from_mapping`, so that an unknown key, a missing
key or a value of the wrong type is reported once, with its dotted path
(``command.max_tilt_deg: expected a number, got 'twenty'``), instead of surfacing later as an odd
flight. No library in Debian or our requirements does strict dataclass loading with key paths
(pydantic would be a heavy new dependency for this), so it is written here, small.

A dataclass may define ``validate(self)`` to check value ranges; it raises `ConfigError` with a
path relative to itself, which the loader prefixes.
"""

from __future__ import annotations

import dataclasses
import enum
import math
import os
import types
import typing
from collections.abc import Mapping
from typing import Any, TypeVar

import yaml

T = TypeVar("T")
# `X | Y` annotations are types.UnionType from Python 3.10; ROS Noetic on Ubuntu 20.04 has 3.8.
_UNION_TYPES = (typing.Union, getattr(types, "UnionType", typing.Union))


class ConfigError(ValueError):
    """A configuration value is missing, unknown or invalid; `path` names it (dotted)."""

    def __init__(self, path: str, message: str):
        self.path = path
        self.message = message
        super().__init__(f"{path}: {message}" if path else message)

    def prefixed(self, prefix: str) -> ConfigError:
        return ConfigError(_join(prefix, self.path), self.message)


def require(condition: bool, path: str, message: str) -> None:
    """Raise ConfigError(path, message) unless condition holds (for `validate` methods)."""
    if not condition:
        raise ConfigError(path, message)


def _join(prefix: str, name: str) -> str:
    if not prefix:
        return name
    if not name:
        return prefix
    return f"{prefix}.{name}" if not name.startswith("[") else f"{prefix}{name}"


def _describe(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def from_mapping(cls: type[T], data: Any, path: str = "") -> T:
    """Build dataclass `cls` from a mapping, rejecting unknown, missing and mistyped keys."""
    if not dataclasses.is_dataclass(cls):
        raise TypeError(f"{cls!r} is not a dataclass")
    if not isinstance(data, Mapping):
        raise ConfigError(path, f"expected a mapping of keys, got {_describe(data)}")
    fields = {f.name: f for f in dataclasses.fields(cls) if f.init}
    for key in data:
        if key not in fields:
            allowed = ", ".join(sorted(fields))
            raise ConfigError(_join(path, str(key)), f"unknown key (allowed here: {allowed})")
    hints = typing.get_type_hints(cls)
    values = {}
    for name, field in fields.items():
        if name in data:
            values[name] = _convert(hints[name], data[name], _join(path, name))
        elif field.default is dataclasses.MISSING and field.default_factory is dataclasses.MISSING:
            raise ConfigError(_join(path, name), "missing required key")
    obj = cls(**values)
    validate = getattr(obj, "validate", None)
    if callable(validate):
        try:
            validate()
        except ConfigError as err:
            raise err.prefixed(path) from None
    return obj


def _convert(tp: Any, value: Any, path: str) -> Any:
    origin = typing.get_origin(tp)
    args = typing.get_args(tp)
    if origin in _UNION_TYPES:
        if value is None and type(None) in args:
            return None
        options = [a for a in args if a is not type(None)]
        errors = []
        for option in options:
            try:
                return _convert(option, value, path)
            except ConfigError as err:
                errors.append(err.message)
        raise ConfigError(path, " or ".join(errors))
    if tp is Any:
        return value
    if origin is typing.Literal:
        if value not in args:
            raise ConfigError(path, f"expected one of {', '.join(map(repr, args))}, got {_describe(value)}")
        return value
    if origin is tuple:
        if not isinstance(value, (list, tuple)):
            raise ConfigError(path, f"expected a list, got {_describe(value)}")
        if len(args) == 2 and args[1] is Ellipsis:
            return tuple(_convert(args[0], v, f"{path}[{i}]") for i, v in enumerate(value))
        if len(value) != len(args):
            raise ConfigError(path, f"expected a list of {len(args)} values, got {len(value)}")
        return tuple(_convert(a, v, f"{path}[{i}]") for i, (a, v) in enumerate(zip(args, value)))
    if origin in (dict, Mapping):
        if not isinstance(value, Mapping):
            raise ConfigError(path, f"expected a mapping, got {_describe(value)}")
        key_type, value_type = args or (str, Any)
        return {_convert(key_type, k, path): _convert(value_type, v, _join(path, str(k))) for k, v in value.items()}
    if dataclasses.is_dataclass(tp):
        return from_mapping(tp, value, path)
    if isinstance(tp, type) and issubclass(tp, enum.Enum):
        for member in tp:
            if value == member.value or value == member.name:
                return member
        allowed = ", ".join(repr(m.value) for m in tp)
        raise ConfigError(path, f"expected one of {allowed}, got {_describe(value)}")
    if tp is bool:
        if not isinstance(value, bool):
            raise ConfigError(path, f"expected true or false, got {_describe(value)}")
        return value
    if tp is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ConfigError(path, f"expected an integer, got {_describe(value)}")
        return value
    if tp is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ConfigError(path, f"expected a number, got {_describe(value)}")
        if not math.isfinite(value):
            raise ConfigError(path, f"expected a finite number, got {value}")
        return float(value)
    if tp is str:
        if not isinstance(value, str):
            raise ConfigError(path, f"expected a string, got {_describe(value)}")
        return value
    raise TypeError(f"{path}: unsupported configuration type {tp!r}")


def read_yaml_mapping(path: str | os.PathLike) -> dict:
    """Read a YAML file that must hold a mapping; errors name the file."""
    name = os.fspath(path)
    try:
        with open(name, encoding="utf-8") as stream:
            data = yaml.safe_load(stream)
    except FileNotFoundError:
        raise ConfigError(name, "file not found") from None
    except OSError as err:
        raise ConfigError(name, f"cannot read: {err.strerror}") from None
    except yaml.YAMLError as err:
        raise ConfigError(name, f"not valid YAML: {err}") from None
    if not isinstance(data, dict):
        raise ConfigError(name, f"expected a mapping at the top level, got {_describe(data)}")
    return data


def load_yaml(cls: type[T], path: str | os.PathLike) -> T:
    """Load dataclass `cls` from a YAML file; errors read ``file: key.path: message``."""
    data = read_yaml_mapping(path)
    try:
        return from_mapping(cls, data)
    except ConfigError as err:
        raise ConfigError(os.fspath(path), str(err)) from None
