"""Quarter car with a seat-and-driver mass: the source report's appendix A model.

::

        +-----------+
        |    Mse    |  ---> Zse   seat with driver
        +-----------+
          |       |
         Kse     bse             seat cushion and its damping
          |       |
        +-----------+
        |    Ms     |  ---> Zs    sprung mass (a quarter of the body)
        +-----------+
          |       |
          Ks      bs             suspension spring and damper
          |       |
        +-----------+
        |    Mu     |  ---> Zu    unsprung mass (wheel, hub, brake)
        +-----------+
              |
              Ku                 tire (a spring, no damper in this model)
              |
        ======+======    ---> Zr  road

All displacements are upward. :meth:`SeatQuarterCar._derive` includes the
weights, so the coordinates are measured from the positions with every spring
at its free length; the matrices ``M, C, K`` do not contain gravity, so a
simulation with ``gravity=0`` (what :meth:`simulate` does) is the motion about
static equilibrium, which is how the report writes its equations.

The report prints three equations of motion with typos. They are kept here as
:func:`report_equations` (exactly as printed, as SymPy) and as the model
:class:`ReportSeatQuarterCar` built from them, so that what the typos would do
can be simulated next to the correct model. :func:`report_typos` lists each
typo and the term it changes.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from typing import NamedTuple

import numpy as np
import sympy as sm

from ._linear import Derivation, LinearModel
from .declaration import (Body, Dashpot, Declaration, DeclaredModel, Spring, Tire,
                          simulate_with_parts)
from ._model import check_value, parameter
from .roads import time_profile
from .results import FrequencyResponse, RideSignals, SimulationResult

__all__ = ["SeatQuarterCar", "ReportSeatQuarterCar", "report_equations", "report_typos",
           "Typo"]


@functools.cache
def _symbols():
    """Time, coordinates, road, parameters and gravity, shared by both models."""
    t = sm.symbols("t")
    Zse, Zs, Zu, Zr = (sm.Function(name)(t) for name in ("Z_se", "Z_s", "Z_u", "Z_r"))
    # Symbol names follow the report's printed equations (k_se, b_se, ...).
    names = {"Mse": "M_se", "Ms": "M_s", "Mu": "M_u", "Kse": "k_se", "bse": "b_se",
             "Ks": "k_s", "bs": "b_s", "Ku": "k_u"}
    params = {field: sm.Symbol(sym, positive=True) for field, sym in names.items()}
    g = sm.Symbol("g", positive=True)
    return t, (Zse, Zs, Zu), Zr, params, g


@dataclasses.dataclass(frozen=True)
class _SeatCarBase(LinearModel):
    """Fields, simulation and frequency response shared by the derived and the printed model
    (each model has its own signals: the declaration's, or the printed equations')."""

    Mse: float = parameter("kg", "seat and driver mass")
    Ms: float = parameter("kg", "sprung mass")
    Mu: float = parameter("kg", "unsprung mass")
    Kse: float = parameter("N/m", "seat stiffness")
    bse: float = parameter("N s/m", "seat damping coefficient", allow_zero=True)
    Ks: float = parameter("N/m", "suspension stiffness")
    bs: float = parameter("N s/m", "suspension damping coefficient", allow_zero=True)
    Ku: float = parameter("N/m", "tire stiffness")

    SEED = "seat_quarter_car"
    coordinates = ("Zse", "Zs", "Zu")
    inputs = ("Zr",)

    # --- responses -----------------------------------------------------------
    def simulate(self, road, t_end: float, dt: float = 1e-3, *, speed=None, damper=None,
                 bump_stop=None, tire_lift_off: bool = False, signals=None) -> SimulationResult:
        """Exact response from rest at static equilibrium to a road profile.

        road   road height Zr [m] as a vectorized function of time [s], e.g.
               ``roads.step(0.3)``; its ``breakpoints`` (if any) keep jumps exact
        t_end  duration [s] (a multiple of ``dt``); dt  sample interval [s]
        speed  forward speed [m/s], for a road along distance
               (:class:`~suspension.roads.DistanceProfile`); refused with a road in time
        signals  names of the signals to compute (default None: all of them); a
                 sweep over many designs that reads a few saves most of the work

        The matrix-exponential (first-order-hold) solution of the base class is
        exact at the samples for steps and piecewise-linear roads. This model
        has no tire damper, so a road step only makes the wheel's acceleration
        jump (by Ku h / Mu); no velocity jumps. Signals: every coordinate with
        ``_dot`` and ``_ddot``, ``Zr``, ``Zr_dot``, and the names of
        :meth:`_extra_signals`.

        Nonlinear parts, keyword only, as in :meth:`QuarterCar.simulate
        <suspension.QuarterCar.simulate>`: ``damper`` (a
        :class:`~suspension.parts.Damper` in place of bs), ``bump_stop`` (a
        :class:`~suspension.parts.BumpStop`), both on the suspension between
        body and wheel (the seat stays linear), and ``tire_lift_off``. With any
        of them the car starts in static equilibrium under gravity and the
        result also has ``damper_force``, ``bump_stop_force``,
        ``tire_contact_force`` [N] (static load (Mse + Ms + Mu) g included),
        ``in_contact`` and ``.events``; ``tire_force`` is then the actual
        dynamic part.
        """
        road = time_profile(road, speed, owner=f"{type(self).__name__}.simulate")
        t = self.time_grid(t_end, dt)
        breakpoints = getattr(road, "breakpoints", ())
        if damper is None and bump_stop is None and not tire_lift_off:
            return self._simulate_linear({"Zr": road}, t, breakpoints=breakpoints,
                                         signals=signals)
        if not isinstance(self, SeatQuarterCar):
            raise ValueError(f"{type(self).__name__}.simulate: damper, bump_stop and "
                             f"tire_lift_off need the derived model SeatQuarterCar (the printed "
                             f"equations' typos do not place a suspension between body and wheel)")
        # The links (suspension, tire) are the declared elements' deflections.
        result = simulate_with_parts(self, {"Zr": road}, t, breakpoints, damper=damper,
                                     bump_stop=bump_stop, tire_lift_off=tire_lift_off)
        return self._select(result, signals)

    def frequency_response(self, f, *, speed=None) -> FrequencyResponse:
        """Complex steady-state response per meter of road at frequencies ``f`` [Hz].

        Same names as :meth:`simulate`: ``fr["Zse"]`` [m/m], ``fr["seat_acceleration"]``
        [m/s^2 per m], ``fr["tire_force"]`` [N/m], ...
        speed  forward speed [m/s]: the call every model shares; it changes nothing
               here (one wheel track, no wheelbase delay)
        """
        if speed is not None:
            check_value(f"{type(self).__name__}.frequency_response", "speed", speed, "m/s")
        f = np.asarray(f, dtype=float)
        return self._frequency_response(f, {"Zr": np.ones(f.shape, dtype=complex)})

    # --- characteristic values ------------------------------------------------
    @property
    def seat_natural_frequency(self) -> float:
        """Natural frequency [Hz] of the seat on a body that does not move, sqrt(Kse/Mse)/2 pi."""
        return math.sqrt(self.Kse / self.Mse) / (2 * math.pi)

    @property
    def seat_damping_ratio(self) -> float:
        """Damping ratio [-] of the seat on a body that does not move, bse / (2 sqrt(Kse Mse))."""
        return self.bse / (2 * math.sqrt(self.Kse * self.Mse))

    def seat_mode(self):
        """The mode of the coupled model that is most a motion of the seat on the body.

        That is the mode whose strain energy sits most in the seat spring,
        Kse (Zse - Zs)^2 / (q^T K q) over its undamped shape (a measure that does
        not depend on how the shape is scaled). Returns a
        :class:`~suspension.results.Mode` (natural frequency [Hz], damping ratio,
        ...); its damping ratio comes from the coupled model's eigenvalues, while
        :attr:`seat_damping_ratio` is the fixed-body estimate.
        """
        _, _, K = self.matrices()

        def seat_share(mode):
            q = np.array([mode.shape[name] for name in self.coordinates])
            return self.Kse * (q[0] - q[1]) ** 2 / float(q @ K @ q)

        return max(self.modes(), key=seat_share)


@dataclasses.dataclass(frozen=True)
class SeatQuarterCar(DeclaredModel, _SeatCarBase):
    """Three-mass quarter car: seat with driver on the body, body on the wheel, wheel on the road.

        Mse  seat and driver mass [kg]            Kse  seat stiffness [N/m]
        Ms   sprung mass [kg]                     bse  seat damping coefficient [N s/m]
        Mu   unsprung mass [kg]                   Ks   suspension stiffness [N/m]
                                                  bs   suspension damping coefficient [N s/m]
                                                  Ku   tire stiffness [N/m]

    ``coordinates == ("Zse", "Zs", "Zu")`` (up, [m]); road input ``"Zr"`` [m].
    ``SeatQuarterCar.seed()`` gives the report's appendix A values
    (``data/seat_quarter_car.json``; the road step there, Zr = 0.3 m, is not a
    model parameter). bse and bs may be zero; the other parameters must be
    positive. There is no tire damper in this model (the report has none).

    Result signals besides the coordinates: ``suspension_deflection`` = Zs - Zu,
    ``tire_deflection`` = Zu - Zr, ``tire_force`` = Ku (Zr - Zu) (dynamic part),
    ``body_acceleration`` = Zs'', ``seat_deflection`` = Zse - Zs,
    ``seat_acceleration`` = Zse''.
    """

    ride_signals = RideSignals("seat_acceleration", ("tire_force",), ("suspension_deflection",),
                               extra={"seat_travel_rms": "seat_deflection"})
    # Read off the declaration (see DeclaredModel); the names every quarter car shares.
    signal_spec = {
        "suspension_deflection": ("deflection", "spring"),
        "tire_deflection": ("deflection", "tire"),
        "tire_force": ("force", "wheel", ("tire",)),
        "body_acceleration": ("acceleration", "body"),
        "seat_deflection": ("deflection", "seat_spring"),
        "seat_acceleration": ("acceleration", "seat"),
    }
    # The suspension's damper and the tire take lesson 09's nonlinear parts (the seat stays linear).
    part_suffixes = {"damper": "", "tire": ""}

    @classmethod
    def _declare(cls) -> Declaration:
        """The seat, body and wheel, and the parts between them (:mod:`suspension.declaration`)."""
        return _declaration()

    @classmethod
    def equations_about_equilibrium(cls) -> list:
        """The derived equations measured from static equilibrium (the weights drop out).

        The equations are linear, so moving the origin to the static
        equilibrium removes the weights and the static spring forces together:
        the result is the derived equations with g = 0. This is the form the
        report prints (divided by the mass).
        """
        d = cls.derivation()
        return [eq.subs(d.gravity, 0) for eq in d.equations]


@functools.cache
def _declaration() -> Declaration:
    names = {"Mse": "M_se", "Ms": "M_s", "Mu": "M_u", "Kse": "k_se", "bse": "b_se",
             "Ks": "k_s", "bs": "b_s", "Ku": "k_u", "Zse": "Z_se", "Zs": "Z_s", "Zu": "Z_u",
             "Zr": "Z_r"}    # symbol names as in the report's printed equations
    return Declaration(
        parameters=SeatQuarterCar.parameter_names(),
        bodies=(Body("seat", "Mse", "Zse"), Body("body", "Ms", "Zs"), Body("wheel", "Mu", "Zu")),
        points={"seat": ("seat", "0", "0"), "body": ("body", "0", "0"),
                "wheel": ("wheel", "0", "0"), "road": "Zr"},
        elements=(Spring("seat_spring", "seat", "body", "Kse"),
                  Dashpot("seat_damper", "seat", "body", "bse"),
                  Spring("spring", "body", "wheel", "Ks"),
                  Dashpot("damper", "body", "wheel", "bs"),
                  Tire("tire", "wheel", "road", "Ku")),
        inputs=SeatQuarterCar.inputs, symbols=names)


# --- the report's printed equations ---------------------------------------------


def report_equations() -> list:
    """The three equations of appendix A exactly as printed, typos included.

    ``[Eq(Zse'', ...), Eq(Zs'', ...), Eq(Zu'', ...)]`` in the report's
    notation (accelerations on the left, divided by the mass), about static
    equilibrium (no weights).
    """
    t, (Zse, Zs, Zu), Zr, p, _ = _symbols()
    d = sm.Derivative
    Mse, Ms, Mu = p["Mse"], p["Ms"], p["Mu"]
    kse, bse, ks, bs = p["Kse"], p["bse"], p["Ks"], p["bs"]
    # Transcribed term by term from the printed appendix A.
    seat = sm.Eq(d(Zse, t, 2),
                 (-kse * (Zse - Zs) - bse * (d(Zse, t) - d(Zs, t))) / Mse)
    body = sm.Eq(d(Zs, t, 2),
                 (kse * (Zse - Zs) + bse * (d(Zse, t) - d(Zs, t))
                  - ks * (Zs - Zu) - bse * (d(Zs, t) - d(Zu, t))) / Ms)
    wheel = sm.Eq(d(Zu, t, 2),
                  (ks * (Zs - Zu) + bs * (d(Zse, t) - Zu) - ks * (Zu - Zr)) / Mu)
    return [seat, body, wheel]


class Typo(NamedTuple):
    """One typo of the printed equations.

    equation  which equation (0 seat, 1 body, 2 wheel)
    printed   the printed term (SymPy)
    correct   the term it should be (SymPy)
    what      a short description of the error
    effect    what it does to the model, physically
    """

    equation: int
    printed: sm.Expr
    correct: sm.Expr
    what: str
    effect: str


def report_typos() -> list[Typo]:
    """The typos of the printed equations, each as printed and as it should be.

    Terms are forces on the mass of their equation (the printed numerator).
    The seat equation is printed correctly.
    """
    t, (Zse, Zs, Zu), Zr, p, _ = _symbols()
    d = sm.Derivative
    bse, ks, bs, ku = p["bse"], p["Ks"], p["bs"], p["Ku"]
    return [
        Typo(1, -bse * (d(Zs, t) - d(Zu, t)), -bs * (d(Zs, t) - d(Zu, t)),
             "suspension damper on the body uses the seat damping b_se instead of b_s",
             "the body feels the suspension damper with b_se instead of b_s, so the "
             "damper no longer pushes the body and the wheel equally and oppositely: "
             "C is not symmetric"),
        Typo(2, bs * (d(Zse, t) - Zu), bs * (d(Zs, t) - d(Zu, t)),
             "suspension damper on the wheel reads b_s (Z_se' - Z_u): the seat's "
             "velocity instead of the body's, and the wheel's displacement instead of "
             "its velocity (the term mixes m/s and m)",
             "the wheel loses its damping; b_s Z_u acts as a spring of b_s N/m from the "
             "wheel to a fixed point; and a force b_s Z_se', proportional to the seat's "
             "velocity, acts on the wheel although nothing connects the two. That force can "
             "feed energy in: with the report's other values the printed model is unstable "
             "for a seat damping below about 2200 N s/m (the report's is 3200)"),
        Typo(2, -ks * (Zu - Zr), -ku * (Zu - Zr),
             "tire spring uses the suspension stiffness k_s instead of the tire stiffness k_u",
             "the tire is k_u/k_s times too soft, which lowers the wheel-hop frequency"),
    ]


@dataclasses.dataclass(frozen=True)
class ReportSeatQuarterCar(_SeatCarBase):
    """The appendix A model as the report prints it, typos and all (for comparison only).

    Same parameters as :class:`SeatQuarterCar` (same units, same seed). Its
    equations are :func:`report_equations` multiplied by each mass; M, C, K
    are extracted from them the same way. C is not symmetric and the tire
    stiffness is Ks, so ``tire_force`` here is Ks (Zr - Zu). Check
    :meth:`is_stable` before trusting a simulation: an unstable model grows
    without bound. The undamped natural frequencies use K and M, which the
    typos leave symmetric.
    """

    @classmethod
    def _derive(cls) -> Derivation:
        t, coords, Zr, p, _ = _symbols()
        masses = (p["Mse"], p["Ms"], p["Mu"])
        eqs = tuple(sm.Eq(m * eq.lhs, sm.expand(m * eq.rhs))
                    for m, eq in zip(masses, report_equations()))
        return Derivation(t=t, coordinates=coords, parameters=dict(p), inputs=(Zr,),
                          gravity=None, equations=eqs)

    def _extra_signals(self, q, qd, qdd, u, ud) -> dict:
        # The printed equations are not a declaration: the same names as SeatQuarterCar's,
        # with the printed tire stiffness Ks (all linear in q and u).
        return {
            "suspension_deflection": (q["Zs"] - q["Zu"], "m"),
            "tire_deflection": (q["Zu"] - u["Zr"], "m"),
            "tire_force": (self.Ks * (u["Zr"] - q["Zu"]), "N"),
            "body_acceleration": (qdd["Zs"], "m/s^2"),
            "seat_deflection": (q["Zse"] - q["Zs"], "m"),
            "seat_acceleration": (qdd["Zse"], "m/s^2"),
        }

    def natural_frequencies(self) -> np.ndarray:
        M, _, K = self.matrices()
        if not (np.allclose(K, K.T) and np.allclose(M, M.T)):
            raise ValueError("ReportSeatQuarterCar: K or M is not symmetric; "
                             "use eigenvalues() instead")
        return super().natural_frequencies()
