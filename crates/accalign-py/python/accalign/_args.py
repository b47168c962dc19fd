"""Argument checking and NumPy broadcasting for every vectorised function (written once).

Each public function describes its arguments as ``(name, value, core_shape)`` triples: a
scalar quantity has core shape ``()``, a vector ``(3,)``, an attitude matrix ``(3, 3)``, a
quaternion ``(4,)``. :func:`pack` checks each value (real dtype, trailing core shape, finite),
broadcasts the leading ("sample") shapes of all arguments together by NumPy's rules and hands
each argument over as an ``(N, w)`` float64 array — N samples of its ``w`` flattened core
values, a zero-copy ``numpy.broadcast_to`` view wherever NumPy can express one — which is what
the native functions of ``accalign._accalign`` take (a list of them, in order).
:class:`Packed` then reshapes the native ``(N, M)`` result back to the broadcast shape.
"""

from __future__ import annotations

import math
from typing import Any, Callable, List, Sequence, Tuple

import numpy as np

__all__ = ["Packed", "pack", "pack_and_call", "as_real", "check_choice"]

Spec = Tuple[str, Any, Tuple[int, ...]]


def _shape_text(core: tuple[int, ...]) -> str:
    if not core:
        return "a scalar or an array of any shape"
    inner = ", ".join(str(c) for c in core)
    single = f"({inner},)" if len(core) == 1 else f"({inner})"
    return f"shape {single} or (N, {inner})"


def as_real(
    name: str, value: Any, core: tuple[int, ...] = (), *, finite: bool = True
) -> np.ndarray:
    """``value`` as a float64 array whose trailing shape is ``core``.

    Raises ``TypeError`` (naming ``name``) unless ``value`` is a real number or an array of
    them (integer or floating dtypes that convert to float64 without loss of kind; not bool,
    complex, str, object), and ``ValueError`` for a wrong trailing shape or (unless
    ``finite`` is false) a non-finite value.
    """
    try:
        a = np.asarray(value)
    except Exception as e:  # ragged nested lists and the like
        raise ValueError(f"{name} is not a well-formed array: {e}") from None
    if a.dtype.kind not in "iuf" or not np.can_cast(a.dtype, np.float64, "same_kind"):
        raise TypeError(
            f"{name} must be a real number or an array of real numbers (float64), "
            f"got {type(value).__name__} of dtype {a.dtype}"
        )
    if a.dtype.kind == "f" and a.dtype.itemsize > 8:
        raise TypeError(f"{name} must be float64 at most, got dtype {a.dtype}")
    a = a.astype(np.float64, copy=False)
    n = len(core)
    if a.ndim < n or a.shape[a.ndim - n :] != tuple(core):
        raise ValueError(f"{name} must have {_shape_text(core)}, got shape {a.shape}")
    if not finite:
        return a
    # A finite sum proves every element finite (a NaN or an infinity makes it NaN or
    # infinite) without a boolean array per argument; only otherwise (a non-finite element,
    # or finite ones whose sum overflows) look element-wise.
    with np.errstate(over="ignore", invalid="ignore"):
        total = np.sum(a)
    if np.isfinite(total):
        return a
    finite = np.isfinite(a)
    if not finite.all():
        where = tuple(int(i) for i in np.argwhere(~finite)[0])
        index = where[0] if len(where) == 1 else where
        raise ValueError(
            f"{name} must be finite, got {name}[{index}] = {a[where]!r}"
            if a.ndim
            else f"{name} must be finite, got {float(a)!r}"
        )
    return a


def check_choice(name: str, value: Any, options: Sequence[str]) -> str:
    """``value`` if it is one of ``options`` (a ``str``), else ``TypeError``/``ValueError``."""
    if not isinstance(value, str):
        raise TypeError(f"{name} must be a str, one of {list(options)}, got {type(value).__name__}")
    if value not in options:
        raise ValueError(f"{name} must be one of {list(options)}, got {value!r}")
    return value


class Packed:
    """Arguments broadcast to ``columns`` (one ``(N, w)`` float64 array each); ``shape`` is
    the broadcast sample shape (``()`` when every argument is a single sample)."""

    __slots__ = ("columns", "shape")

    def __init__(self, columns: List[np.ndarray], shape: tuple[int, ...]) -> None:
        self.columns = columns
        self.shape = shape

    def scalar(self, out: np.ndarray, column: int = 0) -> Any:
        """Column ``column`` of a native result, shaped like the samples; a ``numpy.float64``
        when the inputs were single samples."""
        col = np.ascontiguousarray(out[:, column]).reshape(self.shape)
        return col[()] if col.ndim == 0 else col

    def vector(self, out: np.ndarray, start: int = 0, width: int = 3) -> np.ndarray:
        """Columns ``start:start + width`` of a native result, shape ``sample shape + (width,)``."""
        return np.ascontiguousarray(out[:, start : start + width]).reshape(self.shape + (width,))


def pack(*specs: Spec, finite: bool = True) -> Packed:
    """Checks, broadcasts and packs ``(name, value, core_shape)`` arguments (module doc);
    ``finite=False`` leaves out the finiteness check (see :func:`pack_and_call`)."""
    arrays = [
        (name, as_real(name, value, core, finite=finite), core) for name, value, core in specs
    ]
    leading = [a.shape[: a.ndim - len(core)] for _, a, core in arrays]
    try:
        shape = tuple(np.broadcast_shapes(*leading))
    except ValueError:
        described = ", ".join(
            f"{name} {a.shape[: a.ndim - len(core)]}" for name, a, core in arrays
        )
        raise ValueError(f"arguments cannot be broadcast together: {described}") from None
    n = math.prod(shape)
    columns = [
        np.broadcast_to(a, shape + tuple(core)).reshape(n, math.prod(core))
        for _, a, core in arrays
    ]
    return Packed(columns, shape)


def pack_and_call(specs: Sequence[Spec], call: Callable[[List[np.ndarray]], Any]) -> Tuple[Packed, Any]:
    """``pack(*specs)`` and ``call(columns)``, for a native function that refuses a value that
    is not finite by itself (``d_terms``): the arguments are then read once, by the native
    loop, instead of once more here for the check. Only when the native call raises
    ``ValueError`` are they checked here, so that the error names the argument and the element
    as :func:`as_real` does; any other ``ValueError`` is passed on."""
    p = pack(*specs, finite=False)
    try:
        return p, call(p.columns)
    except ValueError:
        pack(*specs)
        raise
