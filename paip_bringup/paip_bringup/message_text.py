"""Messages as YAML-like text and type names as classes, without rosidl_runtime_py.

rosidl_runtime_py (what ``ros2 topic echo`` uses) is not on PyPI; this is the small part of it
the ``paip`` command needs: any installed message type from its name, and a message as nested
plain data that prints the way ``ros2 topic echo`` prints it.
"""
from __future__ import annotations

import array
import importlib
from typing import Any

import numpy
import yaml


def message_class(type_name: str) -> type:
    """Return the class of ``pkg/msg/Name`` (or ``pkg/Name``); ValueError if unknown."""
    parts = type_name.split('/')
    if len(parts) == 2:
        parts = [parts[0], 'msg', parts[1]]
    if len(parts) != 3 or not all(parts):
        raise ValueError(f"'{type_name}' is not a message type name (pkg/msg/Name)")
    package, kind, name = parts
    try:
        module = importlib.import_module(f'{package}.{kind}')
        return getattr(module, name)
    except (ImportError, AttributeError):
        raise ValueError(f"message type '{type_name}' is not installed") from None


def to_plain(value: Any, no_arrays: bool = False) -> Any:
    """Convert a message (or a field value) into dicts, lists and scalars."""
    if hasattr(value, 'get_fields_and_field_types'):
        return {field: to_plain(getattr(value, field), no_arrays)
                for field in value.get_fields_and_field_types()}
    if isinstance(value, (numpy.ndarray, array.array, list, tuple)):
        if no_arrays:
            return f'<sequence of length {len(value)}>'
        return [to_plain(item, no_arrays) for item in value]
    if isinstance(value, numpy.generic):
        return value.item()
    if isinstance(value, bytes):
        return list(value)
    return value


def select_field(msg: Any, path: str) -> Any:
    """Return ``msg.a.b`` for ``path`` 'a.b'; ValueError naming the missing part."""
    value = msg
    for part in path.split('.'):
        if not hasattr(value, part):
            raise ValueError(f"no field '{part}' in '{path}'")
        value = getattr(value, part)
    return value


def to_yaml(value: Any, no_arrays: bool = False) -> str:
    """YAML text of a message or field value, block style as ``ros2 topic echo`` prints it."""
    return yaml.safe_dump(to_plain(value, no_arrays), default_flow_style=False,
                          sort_keys=False, width=1000)
