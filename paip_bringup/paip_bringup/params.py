"""Typed, documented, range-checked ROS parameters, declared from one table per node.

generate_parameter_library gives ros2_controllers one place that says what each parameter is
and what values it accepts; this is the same idea for rclpy. A node lists its parameters as
``ParamSpec`` rows, ``declare_parameters`` declares them with their descriptions, types and
ranges, and rclpy itself then refuses wrong types and out-of-range values, both at start-up
(from --params-file or -p) and later (parameter services). Start-up refusals are turned into
``ParameterError`` with a message that names the parameter, the value and what is allowed.
"""
from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from types import SimpleNamespace
from typing import Any

import yaml
from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
from rclpy.exceptions import (
    InvalidParameterTypeException,
    InvalidParameterValueException,
    ParameterException,
)
from rclpy.node import Node
from rclpy.parameter import Parameter

ParamValue = bool | int | float | str | list


class ParameterError(ValueError):
    """A parameter value given to a node was refused."""


@dataclass(frozen=True)
class ParamSpec:
    """One parameter: name, default (its type is the parameter's type), meaning and range."""

    name: str
    default: ParamValue
    description: str
    min: float | int | None = None
    max: float | int | None = None
    choices: Sequence[str] = ()
    read_only: bool = False

    def descriptor(self) -> ParameterDescriptor:
        """The descriptor rclpy enforces: type, range and read-only flag."""
        text = self.description
        if self.choices:
            text += f' One of: {", ".join(self.choices)}.'
        descriptor = ParameterDescriptor(
            name=self.name, description=text, read_only=self.read_only,
            type=Parameter.Type.from_parameter_value(self.default).value)
        if self.min is not None or self.max is not None:
            if isinstance(self.default, bool) or not isinstance(self.default, (int, float)):
                raise TypeError(f'{self.name}: a range needs a numeric default')
            if isinstance(self.default, int):
                descriptor.integer_range = [IntegerRange(
                    from_value=int(self.min if self.min is not None else -2**63),
                    to_value=int(self.max if self.max is not None else 2**63 - 1), step=0)]
            else:
                descriptor.floating_point_range = [FloatingPointRange(
                    from_value=float(self.min if self.min is not None else -1e308),
                    to_value=float(self.max if self.max is not None else 1e308), step=0.0)]
        return descriptor

    def allowed(self) -> str:
        """Human-readable statement of the accepted values."""
        kind = type(self.default).__name__
        if self.choices:
            return f'a {kind} in {list(self.choices)}'
        if self.min is not None or self.max is not None:
            return f'a {kind} in [{self.min}, {self.max}]'
        return f'a {kind}'


def declare_parameters(node: Node, specs: Sequence[ParamSpec]) -> SimpleNamespace:
    """Declare every spec on the node and return their start-up values as attributes.

    Raises ParameterError, naming the parameter and the allowed values, when a value given
    at start-up has the wrong type, lies out of range or is not one of the choices.
    """
    values: dict[str, Any] = {}
    for spec in specs:
        try:
            value = node.declare_parameter(spec.name, spec.default, spec.descriptor()).value
        except (InvalidParameterTypeException, InvalidParameterValueException,
                ParameterException) as error:
            raise ParameterError(
                f"parameter '{spec.name}' refused: {error}. Expected {spec.allowed()}.") from None
        if spec.choices and value not in spec.choices:
            raise ParameterError(
                f"parameter '{spec.name}' refused: {value!r} is not {spec.allowed()}.")
        values[spec.name] = value
    return SimpleNamespace(**values)


def recorded_parameters(specs: Sequence[ParamSpec], document: dict, node_name: str,
                        overrides: Sequence[str] = ()) -> SimpleNamespace:
    """A node's values as an episode ran it, without a node: for offline replays of a bag.

    The table's defaults, the node's section of a parameters document (an episode's
    ``params.yaml``) over them, and ``NAME=VALUE`` overrides (YAML values) over that; an
    override naming no parameter of the table is refused (ParameterError).
    """
    values = {spec.name: spec.default for spec in specs}
    recorded = (document or {}).get(node_name, {}).get('ros__parameters', {})
    values.update({k: v for k, v in recorded.items() if k in values})
    for item in overrides:
        name, _, text = item.partition('=')
        if name not in values:
            raise ParameterError(f'{item}: {node_name} has no parameter {name!r}')
        values[name] = yaml.safe_load(text)
    return SimpleNamespace(**values)
