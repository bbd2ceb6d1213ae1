"""The numeric parameter vector is read by name, never by dataclass field order.

A model's fields may list its parameters in any order; the derivation's
symbols decide the order of the lambdified matrices. Each model's numeric
matrices are checked against its symbolic matrices with every symbol
substituted by the field of the same name (SymPy ``subs``, no lambdify).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import sympy as sm

from suspension import HalfCar, Oscillator, QuarterCar, SeatQuarterCar
from suspension._linear import Derivation, LinearModel
from suspension._model import parameter
from suspension.half_car_report import ReportHalfCar
from suspension.seat_quarter_car import ReportSeatQuarterCar


def _distinct(model):
    """The model with every parameter scaled by its own factor: no two coincide by chance."""
    factors = 1.0 + 0.013 * np.arange(1, len(model.parameter_names()) + 1)
    return model.replace(**{name: value * f if value else 37.0 * f
                            for (name, value), f in zip(model.parameters().items(), factors)})


MODELS = [QuarterCar.seed().replace(bu=150.0), SeatQuarterCar.seed(), ReportSeatQuarterCar.seed(),
          HalfCar.seed(), ReportHalfCar.seed(), Oscillator.seed()]


@pytest.mark.parametrize("model", [_distinct(m) for m in MODELS],
                         ids=lambda m: type(m).__name__)
def test_numeric_matrices_are_the_symbolic_ones_by_name(model):
    d = model.derivation()
    assert set(d.parameters) == set(model.parameter_names())
    by_name = {symbol: getattr(model, name) for name, symbol in d.parameters.items()}
    numeric = model.matrices() + model.input_matrices()
    for symbolic, value in zip(model.symbolic_matrices(), numeric):
        expected = np.array(symbolic.subs(by_name), dtype=float).reshape(value.shape)
        np.testing.assert_allclose(value, expected, rtol=1e-13, atol=0)


@dataclasses.dataclass(frozen=True)
class _Shuffled(LinearModel):
    """A one-mass oscillator whose fields are in another order than its derivation's."""

    k: float = parameter("N/m", "spring stiffness")
    b: float = parameter("N s/m", "damping coefficient", allow_zero=True)
    m: float = parameter("kg", "mass")

    coordinates = ("x",)

    @classmethod
    def _derive(cls) -> Derivation:
        t = sm.symbols("t")
        m, k, b = sm.symbols("m k b", positive=True)
        x = sm.Function("x")(t)
        newton = sm.Eq(m * x.diff(t, 2), -k * x - b * x.diff(t))
        return Derivation(t=t, coordinates=(x,), parameters={"m": m, "k": k, "b": b},
                          inputs=(), gravity=None, equations=(newton,))


def test_fields_in_another_order_than_the_derivation_get_the_right_matrices():
    model = _Shuffled(k=2.0, b=3.0, m=800.0)
    M, C, K = model.matrices()
    assert (M[0, 0], C[0, 0], K[0, 0]) == (800.0, 3.0, 2.0)
    np.testing.assert_allclose(model.natural_frequencies(), [np.sqrt(2.0 / 800.0) / (2 * np.pi)],
                               rtol=1e-14)
    # The same oscillator as the course's own model, whose fields are in derivation order.
    reference = Oscillator(m=800.0, k=2.0, b=3.0)
    np.testing.assert_allclose(model.eigenvalues(), reference.eigenvalues(), rtol=1e-14)


@dataclasses.dataclass(frozen=True)
class _Misnamed(LinearModel):
    """A model whose derivation names a parameter it has no field for."""

    m: float = parameter("kg", "mass")
    k: float = parameter("N/m", "spring stiffness")

    coordinates = ("x",)

    @classmethod
    def _derive(cls) -> Derivation:
        t = sm.symbols("t")
        m, stiffness = sm.symbols("m K", positive=True)
        x = sm.Function("x")(t)
        return Derivation(t=t, coordinates=(x,), parameters={"m": m, "K": stiffness},
                          inputs=(), gravity=None,
                          equations=(sm.Eq(m * x.diff(t, 2), -stiffness * x),))


def test_a_derivation_naming_a_missing_field_fails_loudly():
    with pytest.raises(ValueError, match=r"_Misnamed: the derivation's parameters \('m', 'K'\)"):
        _Misnamed(m=1.0, k=2.0).matrices()
