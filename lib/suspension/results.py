"""Containers for simulation and frequency-response results.

Both behave as read-only mappings from a signal name to a NumPy array, so a
result reads like the model's own notation: ``res["Zs"]``, ``res["Zs_ddot"]``.
Every array is in SI units; ``units[name]`` says which.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

__all__ = ["SimulationResult", "FrequencyResponse"]


class _Signals(Mapping):
    _axis_name = "axis"

    def __init__(self, axis, signals: dict, units: dict | None = None):
        self._axis = np.asarray(axis, dtype=float)
        self._axis.setflags(write=False)
        self._signals = {}
        for name, values in signals.items():
            arr = np.asarray(values)
            if arr.shape != self._axis.shape:
                raise ValueError(f"signal {name!r} has shape {arr.shape}, "
                                 f"{self._axis_name} has {self._axis.shape}")
            arr.setflags(write=False)
            self._signals[name] = arr
        self.units = dict(units or {})

    @classmethod
    def _of_rows(cls, axis: np.ndarray, arrays: tuple, rows: dict, units: dict):
        """A result whose signals are rows of 2-D float arrays of the axis's length
        (checked once, and made read-only before their rows are taken).

        arrays  the arrays the signals are rows of, e.g. ``(out, V)``
        rows    ``{name: (array number, row)}`` in the result's order
        """
        axis = np.asarray(axis, dtype=float)
        for array in arrays:
            if array.ndim != 2 or array.shape[1:] != axis.shape:
                raise ValueError(f"signals of shape {array.shape[1:]}, "
                                 f"{cls._axis_name} has {axis.shape}")
            array.setflags(write=False)    # (views taken after this are read-only too)
        self = cls.__new__(cls)
        self._axis = axis
        axis.setflags(write=False)
        views = [list(array) for array in arrays]   # (every row view at once)
        self._signals = {name: views[a][i] for name, (a, i) in rows.items()}
        self.units = dict(units)
        return self

    def __getitem__(self, name):
        try:
            return self._signals[name]
        except KeyError:
            raise KeyError(f"no signal {name!r}; available: {list(self._signals)}") from None

    def __iter__(self):
        return iter(self._signals)

    def __len__(self):
        return len(self._signals)

    def __repr__(self):
        n = self._axis.size
        return f"{type(self).__name__}({n} samples; {', '.join(self._signals)})"


class SimulationResult(_Signals):
    """Time histories: ``.t`` [s] and one array per signal, indexed by name."""

    _axis_name = "t"

    @property
    def t(self) -> np.ndarray:
        """Sample times [s]."""
        return self._axis


class FrequencyResponse(_Signals):
    """Complex responses per unit input: ``.f`` [Hz] and one array per signal."""

    _axis_name = "f"

    @property
    def f(self) -> np.ndarray:
        """Frequencies [Hz]."""
        return self._axis
