"""Pitch inertia, radius of gyration and the dynamic index (lesson 02).

::

        front axle            CG            rear axle
            Mf o--------------x--------------o Mr
               |<---- l1 ---->|<---- l2 ---->|

Lumping the body into two point masses over the axles, with the center of
gravity between them (Mf l1 = Mr l2, Mf + Mr = M), gives

    Iyy = Mf l1^2 + Mr l2^2 = M l1 l2,   k = sqrt(Iyy / M) = sqrt(l1 l2),

and a dynamic index k^2 / (l1 l2) of exactly 1.

A real body's k differs from sqrt(l1 l2); the dynamic index measures by how
much, and :func:`initial_axle_accelerations` shows what that means: how the
two axle points of a body at rest start to move when one of them is pushed.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import sympy as sm

from ._model import check_value

__all__ = ["pitch_inertia", "radius_of_gyration", "dynamic_index", "axle_loads",
           "initial_axle_accelerations", "two_mass_inertia_derivation",
           "InertiaDerivation"]


def _body(owner: str, M, l1, l2) -> tuple[float, float, float]:
    """Validate a body mass and its two lever arms, naming ``owner`` in errors."""
    return (check_value(owner, "M", M, "kg"),
            check_value(owner, "l1", l1, "m"),
            check_value(owner, "l2", l2, "m"))


def _split(M: float, l1: float, l2: float) -> tuple[float, float]:
    # Mf + Mr = M and the moment balance about the CG, Mf l1 = Mr l2.
    return M * l2 / (l1 + l2), M * l1 / (l1 + l2)


def axle_loads(M: float, l1: float, l2: float) -> tuple[float, float]:
    """Masses ``(Mf, Mr)`` [kg] carried by the front and rear axle.

        M   body mass [kg]
        l1  distance from the center of gravity to the front axle [m]
        l2  distance from the center of gravity to the rear axle [m]

    Moment balance about the center of gravity: Mf l1 = Mr l2.
    """
    return _split(*_body("axle_loads", M, l1, l2))


def pitch_inertia(M: float, l1: float, l2: float) -> float:
    """Pitch moment of inertia of the two-point-mass body, M l1 l2 [kg m^2].

        M   body mass [kg]
        l1  distance from the center of gravity to the front axle [m]
        l2  distance from the center of gravity to the rear axle [m]

    Computed as the sum of the two point masses' contributions,
    Mf l1^2 + Mr l2^2, which the moment balance reduces to M l1 l2.
    """
    M, l1, l2 = _body("pitch_inertia", M, l1, l2)
    Mf, Mr = _split(M, l1, l2)
    return Mf * l1 ** 2 + Mr * l2 ** 2


def radius_of_gyration(I: float, M: float) -> float:
    """Radius of gyration k = sqrt(I / M) [m].

        I  moment of inertia about the axis [kg m^2]
        M  mass [kg]
    """
    I = check_value("radius_of_gyration", "I", I, "kg m^2")
    M = check_value("radius_of_gyration", "M", M, "kg")
    return math.sqrt(I / M)


def dynamic_index(k: float, l1: float, l2: float) -> float:
    """Dynamic index k^2 / (l1 l2) [-].

        k   radius of gyration in pitch [m]
        l1  distance from the center of gravity to the front axle [m]
        l2  distance from the center of gravity to the rear axle [m]

    At 1, a vertical force at one axle does not move the other axle at the
    first instant (each axle is the other's center of percussion), so the
    front and rear of the body respond independently.
    """
    k = check_value("dynamic_index", "k", k, "m")
    l1 = check_value("dynamic_index", "l1", l1, "m")
    l2 = check_value("dynamic_index", "l2", l2, "m")
    return k ** 2 / (l1 * l2)


def initial_axle_accelerations(F: float, M: float, I: float, l1: float,
                               l2: float) -> tuple[float, float]:
    """Vertical accelerations ``(a_front, a_rear)`` [m/s^2] of the axle points.

        F   vertical force at the front axle point [N] (up positive, any sign)
        M   body mass [kg]
        I   pitch moment of inertia about the center of gravity [kg m^2]
        l1  distance from the center of gravity to the front axle [m]
        l2  distance from the center of gravity to the rear axle [m]

    The body is a free rigid body at rest (no angular velocity, so no
    centripetal terms): the force lifts the center of gravity at F / M and
    turns the body nose-up at F l1 / I. The front point gains the rotation's
    share l1 F l1 / I, the rear point, on the other side of the center of
    gravity, loses l2 F l1 / I:

        a_front = F / M + F l1^2 / I
        a_rear  = F / M - F l1 l2 / I = (F / M) (1 - 1 / DI),  DI = I / (M l1 l2)
    """
    F = check_value("initial_axle_accelerations", "F", F, "N", allow_negative=True)
    M, l1, l2 = _body("initial_axle_accelerations", M, l1, l2)
    I = check_value("initial_axle_accelerations", "I", I, "kg m^2")
    bounce = F / M
    alpha = F * l1 / I  # pitch acceleration, nose-up positive [rad/s^2]
    return bounce + alpha * l1, bounce - alpha * l2


@dataclass(frozen=True)
class InertiaDerivation:
    """The two-point-mass derivation, as SymPy objects (all symbols positive).

        M, l1, l2, Mf, Mr  the symbols [kg, m, m, kg, kg]
        equations          (Mf + Mr = M, Mf l1 = Mr l2): mass and CG conditions
        masses             {Mf: ..., Mr: ...} solved from ``equations``
        Iyy                Mf l1^2 + Mr l2^2 with the masses substituted [kg m^2]
        k                  sqrt(Iyy / M) [m]
        dynamic_index      k^2 / (l1 l2) [-]
    """

    M: sm.Symbol
    l1: sm.Symbol
    l2: sm.Symbol
    Mf: sm.Symbol
    Mr: sm.Symbol
    equations: tuple
    masses: dict
    Iyy: sm.Expr
    k: sm.Expr
    dynamic_index: sm.Expr


@functools.cache
def two_mass_inertia_derivation() -> InertiaDerivation:
    """Derive Mf, Mr, Iyy, k and the dynamic index of the two-point-mass body.

    Nothing is typed in as a final formula: the masses come from solving the
    mass sum and the moment balance about the center of gravity, and the
    inertia from the point masses' contributions m r^2.
    """
    M, l1, l2, Mf, Mr = sm.symbols("M l_1 l_2 M_f M_r", positive=True)
    equations = (sm.Eq(Mf + Mr, M),        # the two lumps carry the whole mass
                 sm.Eq(Mf * l1, Mr * l2))  # their center of gravity is the body's
    masses = sm.solve(equations, (Mf, Mr), dict=True)[0]
    # Each point mass contributes m r^2, r its distance from the CG.
    Iyy = sm.factor((Mf * l1 ** 2 + Mr * l2 ** 2).subs(masses))
    k = sm.sqrt(Iyy / M)
    return InertiaDerivation(M=M, l1=l1, l2=l2, Mf=Mf, Mr=Mr, equations=equations,
                             masses=masses, Iyy=Iyy, k=sm.simplify(k),
                             dynamic_index=sm.simplify(k ** 2 / (l1 * l2)))
