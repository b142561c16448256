"""Every exception contact_rs raises, in one place (as ``polars.exceptions``).

The classes are also top-level names of :mod:`contact_rs`. All derive from
:class:`ContactError`; a bad value is a :class:`ConfigError` (a ``ValueError``), a file that
cannot be written or read a :class:`RecordingError` (an ``OSError``)::

    ContactError
    |-- ConfigError (ValueError)
    |   |-- NonFiniteError, NegativeError, NotPositiveError, OutOfRangeError, UnorderedError
    |   |-- ImproperError, OrderTooHighError, AboveNyquistError, SingularError
    |   |-- UnknownNameError
    |   |   `-- UnknownFieldError (AttributeError)
    |   |-- FieldTypeError (TypeError)
    |   `-- ArrayError
    |       |-- DtypeError
    |       `-- ShapeError
    |-- RecordingError (OSError)
    `-- ChunkError (RuntimeError)
"""

from __future__ import annotations

from ._contact_rs import (
    AboveNyquistError,
    ArrayError,
    ConfigError,
    ContactError,
    DtypeError,
    FieldTypeError,
    ImproperError,
    NegativeError,
    NonFiniteError,
    NotPositiveError,
    OrderTooHighError,
    OutOfRangeError,
    RecordingError,
    ShapeError,
    SingularError,
    UnknownFieldError,
    UnknownNameError,
    UnorderedError,
)
from ._executor import ChunkError

__all__ = [
    "AboveNyquistError",
    "ArrayError",
    "ChunkError",
    "ConfigError",
    "ContactError",
    "DtypeError",
    "FieldTypeError",
    "ImproperError",
    "NegativeError",
    "NonFiniteError",
    "NotPositiveError",
    "OrderTooHighError",
    "OutOfRangeError",
    "RecordingError",
    "ShapeError",
    "SingularError",
    "UnknownFieldError",
    "UnknownNameError",
    "UnorderedError",
]
