"""The bound's argument errors: the package's own :class:`~contact_rs.ConfigError` classes (all
``ValueError``), with ``field`` naming the bad argument and ``value`` holding it."""

from __future__ import annotations

from typing import Any, Literal

from ..exceptions import ConfigError, FieldTypeError, OutOfRangeError, UnknownNameError

Kind = Literal["range", "type", "name"]

_CLASSES: dict[str, type[ConfigError]] = {
    "range": OutOfRangeError,
    "type": FieldTypeError,
    "name": UnknownNameError,
}


def argument_error(field: str, value: Any, message: str, kind: Kind = "range") -> ConfigError:
    """The error for argument ``field`` of value ``value``: an
    :class:`~contact_rs.OutOfRangeError` (``kind="range"``), a
    :class:`~contact_rs.FieldTypeError` (``"type"``, also a ``TypeError``) or an
    :class:`~contact_rs.UnknownNameError` (``"name"``)."""
    err = _CLASSES[kind](message)
    err.field, err.value = field, value
    return err
