"""The half car: body bounce and pitch on two axles (lessons 05 and 06, report chapter 4).

::

                 a                     b
        |<-------------->|<-------------------->|
   Zsf  +----------------x----------------------+  Zsr     body Mb, Iyy about the CG x
  (front)|               CG  ---> Zb (up),       |(rear)    theta nose up: front rises
         Ksf  Cdf             theta (nose up)   Ksr  Cdr
         |                                       |
       +---+  Muf ---> Zuf                     +---+  Mur ---> Zur
         Ktf                                     Ktr
   ======Hf=====                             =====Hr======  road under each wheel

Kinematics of the rigid body (the corners above the axles):

    Zsf = Zb + a sin(theta),    Zsr = Zb - b sin(theta)

Forces read from the free-body diagrams (up positive, springs unloaded when
every coordinate is zero):

    suspension on the body   Fsf = Ksf (Zuf - Zsf) + Cdf (Zuf' - Zsf'),  Fsr likewise
    tire on the wheel        Ftf = Ktf (Hf - Zuf),  Ftr = Ktr (Hr - Zur)
    weights                  Mb g at the CG, Muf g and Mur g at the wheels

    body, Newton    Mb Zb''     = Fsf + Fsr - Mb g
    body, Euler     Iyy theta'' = a cos(theta) Fsf - b cos(theta) Fsr   (about the CG)
    front wheel     Muf Zuf''   = Ftf - Fsf - Muf g
    rear wheel      Mur Zur''   = Ftr - Fsr - Mur g

These are the nonlinear equations (:meth:`HalfCar.nonlinear_equations`). Their
first-order Taylor expansion about the unloaded, level rest state (every
coordinate, velocity and road height zero) is the linear model
(:meth:`HalfCar.equations`): sin(theta) -> theta and cos(theta) -> 1 come out
of the expansion, they are not typed in. The linear model is a
:class:`~suspension._linear.LinearModel`.

Gravity: the weights are in the equations. ``simulate(gravity=True)`` applies
them at t = 0 to the car on unloaded springs, as the report's Simulink model
did, so the car first sags to its static equilibrium. ``gravity=False``
(default) measures every motion from static equilibrium: for the linear model
this is the response without the weights (superposition). For the nonlinear
model it is the car whose spring preloads hold the body level at equilibrium;
because the preloads balance the weights in force and in moment
(a Fsf0 = b Fsr0), they cancel from all four equations even with cos(theta),
which leaves the equations with g = 0.
"""

from __future__ import annotations

import dataclasses
import functools
import math

import numpy as np
import sympy as sm

from . import _engine as _nl
from ._linear import Derivation
from .declaration import Body, Dashpot, Declaration, DeclaredModel, Spring, Tire, simulate_with_parts
from ._model import check_value, parameter
from ._engine.sampling import separate_breakpoints
from .constants import GRAVITY
from .parts import BumpStop, Damper
from .results import FrequencyResponse, Mode, NonlinearResult, RideSignals, SimulationResult
from .roads import DistanceProfile, delayed, level

__all__ = ["HalfCar", "GRAVITY", "linearize"]

_NAMES = ("Mb", "Iyy", "a", "b", "Muf", "Mur", "Ksf", "Ksr", "Cdf", "Cdr", "Ktf", "Ktr")


@dataclasses.dataclass(frozen=True)
class HalfCar(DeclaredModel):
    """Half car (bicycle model): body bounce and pitch, two wheels.

        Mb   body (sprung) mass [kg]
        Iyy  body pitch moment of inertia about the center of gravity [kg m^2]
        a    distance of the front axle ahead of the center of gravity [m]
        b    distance of the rear axle behind the center of gravity [m]
        Muf  front unsprung mass [kg]          Mur  rear unsprung mass [kg]
        Ksf  front suspension stiffness [N/m]  Ksr  rear suspension stiffness [N/m]
        Cdf  front suspension damping [N s/m]  Cdr  rear suspension damping [N s/m]
             (0 allowed)
        Ktf  front tire stiffness [N/m]        Ktr  rear tire stiffness [N/m]

    ``HalfCar.seed()`` is the car of the report's section 4.1
    (``data/half_car.json``; the report's single Kt = 180000 N/m for both tires).

    Coordinates ``("Zb", "theta", "Zuf", "Zur")``: body center-of-gravity height
    [m], pitch angle [rad] (nose up positive), wheel heights [m]. Inputs
    ``("Hf", "Hr")``: road height under the front and rear wheel [m].
    Results also carry ``Zsf``, ``Zsr`` (body corners above the axles) with
    ``_dot`` and ``_ddot``, ``suspension_deflection_front`` = Zsf - Zuf and
    ``_rear`` [m] (positive: extended), ``suspension_force_front`` and
    ``_rear`` [N] (force of the suspension on the body, up positive),
    ``tire_deflection_front`` = Zuf - Hf and ``_rear`` [m] (negative:
    compressed, as the quarter car's ``tire_deflection``),
    ``tire_force_front`` = Ktf (Hf - Zuf) and ``_rear`` [N], and
    ``body_acceleration`` = Zb'' [m/s^2]. With ``gravity=True`` the forces are
    totals including the static loads, otherwise their dynamic parts.
    """

    Mb: float = parameter("kg", "body (sprung) mass")
    Iyy: float = parameter("kg m^2", "body pitch moment of inertia about the CG")
    a: float = parameter("m", "distance of the front axle from the CG")
    b: float = parameter("m", "distance of the rear axle from the CG")
    Muf: float = parameter("kg", "front unsprung mass")
    Mur: float = parameter("kg", "rear unsprung mass")
    Ksf: float = parameter("N/m", "front suspension stiffness")
    Ksr: float = parameter("N/m", "rear suspension stiffness")
    Cdf: float = parameter("N s/m", "front suspension damping coefficient", allow_zero=True)
    Cdr: float = parameter("N s/m", "rear suspension damping coefficient", allow_zero=True)
    Ktf: float = parameter("N/m", "front tire stiffness")
    Ktr: float = parameter("N/m", "rear tire stiffness")

    SEED = "half_car"
    ride_signals = RideSignals("body_acceleration", ("tire_force_front", "tire_force_rear"),
                               ("suspension_deflection_front", "suspension_deflection_rear"),
                               wheels=("_front", "_rear"), delayed_axle=True)
    coordinates = ("Zb", "theta", "Zuf", "Zur")
    angle_coordinates = ("theta",)
    inputs = ("Hf", "Hr")
    # Read off the declaration (small angles in the linear model; at any angle, with
    # sin and cos, in a run of the large-angle equations).
    signal_spec = {
        "Zsf": ("height", "corner_front"), "Zsr": ("height", "corner_rear"),
        "suspension_deflection_front": ("deflection", "spring_front"),
        "suspension_deflection_rear": ("deflection", "spring_rear"),
        "suspension_force_front": ("force", "corner_front", ("spring_front", "damper_front")),
        "suspension_force_rear": ("force", "corner_rear", ("spring_rear", "damper_rear")),
        "tire_deflection_front": ("deflection", "tire_front"),
        "tire_deflection_rear": ("deflection", "tire_rear"),
        "tire_force_front": ("force", "wheel_front", ("tire_front",)),
        "tire_force_rear": ("force", "wheel_rear", ("tire_rear",)),
        "body_acceleration": ("acceleration", "body"),
    }

    # --- symbolic -------------------------------------------------------------
    part_suffixes = {"damper_front": "_front", "damper_rear": "_rear",
                     "tire_front": "_front", "tire_rear": "_rear"}

    @classmethod
    def _declare(cls) -> Declaration:
        return _declaration()

    @classmethod
    def nonlinear_derivation(cls) -> Derivation:
        """The free-body-diagram equations with sin(theta) and cos(theta) kept."""
        return _cached_nonlinear(cls)

    @classmethod
    def nonlinear_equations(cls) -> list:
        """Newton (bounce, wheels) and Euler (pitch about the CG), large angles."""
        return list(cls.nonlinear_derivation().equations)

    @classmethod
    def _derive_nonlinear(cls) -> Derivation:
        # A subclass with other equations (the report's printed ones) overrides this.
        return _nonlinear_derivation()

    @classmethod
    def _derive(cls) -> Derivation:
        d = cls.nonlinear_derivation()
        variables = _state_functions(d)
        # The linear model is the first-order Taylor expansion of each side about
        # the unloaded, level rest state; the inertia side is linear already.
        # Grouped per spring and damper so that each force reads as in the diagram.
        forces = [d.parameters[n] for n in ("Ksf", "Cdf", "Ksr", "Cdr", "Ktf", "Ktr")]
        eqs = tuple(sm.Eq(eq.lhs, sm.collect(linearize(eq.rhs, variables, d.t), forces,
                                             func=sm.factor))
                    for eq in d.equations)
        return dataclasses.replace(d, equations=eqs)

    # --- geometry and statics ---------------------------------------------------
    @property
    def wheelbase(self) -> float:
        """Distance between the axles a + b [m]."""
        return self.a + self.b

    def wheelbase_delay(self, speed: float) -> float:
        """Time (a + b) / speed [s] after which the rear wheel meets the front's road.

        speed  forward speed of the car [m/s], positive
        """
        speed = check_value("HalfCar", "speed", speed, "m/s")
        return self.wheelbase / speed

    def corner_masses(self) -> tuple[float, float]:
        """Static share of the body mass on each axle, ``(Mb b/(a+b), Mb a/(a+b))`` [kg]."""
        return self.Mb * self.b / self.wheelbase, self.Mb * self.a / self.wheelbase

    def dynamic_index(self) -> float:
        """Dynamic index Iyy / (Mb a b) [-]; 1 decouples front and rear corners."""
        return self.Iyy / (self.Mb * self.a * self.b)

    def static_equilibrium(self, g: float = GRAVITY) -> dict:
        """The car at rest under its weights, measured from the unloaded springs.

        g  gravitational acceleration [m/s^2]
        Returns the coordinates (solved from the derived ``K q = G g``) and the
        corner heights ``Zsf``, ``Zsr`` [m], suspension and tire deflections
        ``suspension_deflection_front``/``_rear``, ``tire_deflection_front``/``_rear``
        [m] (negative: compressed), and the static ``suspension_force_*`` and
        ``tire_force_*`` [N]. Small-angle (linear) values: the nonlinear car
        has the same corner heights, forces and Zsf, Zsr, with
        theta = asin((Zsf - Zsr)/(a + b)).
        """
        q = super().static_equilibrium(g)
        zero = {name: 0.0 for name in self.coordinates}
        flat = {name: 0.0 for name in self.inputs}
        extra = self._extra_signals(q, zero, zero, flat, flat)
        out = dict(q)
        for name in ("Zsf", "Zsr", "suspension_deflection_front", "suspension_deflection_rear",
                     "suspension_force_front", "suspension_force_rear",
                     "tire_force_front", "tire_force_rear"):
            out[name] = float(extra[name][0])
        for name in ("tire_deflection_front", "tire_deflection_rear"):
            out[name] = float(extra[name][0])   # the road is flat: the wheel heights
        return out

    # --- modes ------------------------------------------------------------------
    def mode_kind(self, mode: Mode) -> str:
        """"bounce", "pitch", "front wheel hop", "rear wheel hop", or for a
        wheel mode shared by both wheels "wheel hop (in phase)" or
        "wheel hop (antiphase)".

        By the mode's kinetic energy (mass-weighted shape): a wheel mode has
        most of it in the wheels, usually in one of them; when the other wheel
        has at least a third of that one's share (axles alike, e.g. a
        symmetric car), the mode belongs to both and is named by their phase.
        A body mode is "bounce" when the body's vertical share Mb Zb^2 exceeds
        the pitch share Iyy theta^2, else "pitch". With a dynamic index near 1
        the two body modes are really front-corner and rear-corner modes (see
        :meth:`pitch_center`), and the bounce/pitch label only says which
        share is larger.
        """
        s = mode.shape
        energy = {"bounce": self.Mb * s["Zb"] ** 2, "pitch": self.Iyy * s["theta"] ** 2,
                  "front wheel hop": self.Muf * s["Zuf"] ** 2,
                  "rear wheel hop": self.Mur * s["Zur"] ** 2}
        body = energy["bounce"] + energy["pitch"]
        front, rear = energy["front wheel hop"], energy["rear wheel hop"]
        if max(front, rear) > body:
            if min(front, rear) >= max(front, rear) / 3:
                return "wheel hop (in phase)" if s["Zuf"] * s["Zur"] > 0 else "wheel hop (antiphase)"
            return "front wheel hop" if front >= rear else "rear wheel hop"
        return "bounce" if energy["bounce"] >= energy["pitch"] else "pitch"

    def pitch_center(self, mode: Mode) -> float:
        """Position of the body point that stays still in ``mode`` [m ahead of the CG].

        x = -Zb / theta from the mode shape (Z(x) = Zb + x theta): ``inf`` for pure
        bounce (theta = 0), 0 for pure pitch. x = -b (rear axle) means the
        rear corner stands still, x = a the front corner.
        """
        zb, th = mode.shape["Zb"], mode.shape["theta"]
        if th == 0:
            return math.inf
        return -zb / th

    # --- responses ----------------------------------------------------------------
    def roads(self, front, rear=None, *, speed=None):
        """``{"Hf": front, "Hr": rear}`` road profiles as :meth:`simulate` uses them.

        With ``speed`` [m/s] and no ``rear``, the rear road is ``front``
        delayed by (a + b) / speed; with neither, the rear road is flat.
        ``front`` may also be a road along distance
        (:class:`~suspension.roads.DistanceProfile`, e.g. ``roads.bump``) when
        ``speed`` is given: the front wheel passes its x = 0 at t = 0.
        """
        if rear is not None and speed is not None:
            raise ValueError(f"HalfCar.simulate: give either rear (a road profile) or "
                             f"speed = {speed!r} [m/s] (the rear wheel then meets the "
                             f"front road (a+b)/speed later), not both")
        for name, road in (("Hf", front), ("Hr", rear)):
            if isinstance(road, DistanceProfile) and (speed is None or name == "Hr"):
                raise ValueError(f"HalfCar.simulate: road {name} = {road!r} is a road along "
                                 f"distance [m]; give it as front with speed [m/s] (or pass "
                                 f"road.at_speed(speed), a function of time)")
        if isinstance(front, DistanceProfile):
            front = front.at_speed(speed)
        if speed is not None:
            rear = delayed(front, self.wheelbase_delay(speed))
        elif rear is None:
            rear = level()
        for name, road in (("Hf", front), ("Hr", rear)):
            if not callable(road):
                raise ValueError(f"HalfCar.simulate: road {name} must be a function of "
                                 f"time t [s] giving the road height [m], got {road!r}")
        return {"Hf": front, "Hr": rear}

    def simulate(self, front, rear=None, *, speed=None, t_end: float, dt: float = 1e-3,
                 gravity: bool = False, nonlinear: bool = False, damper=None, bump_stop=None,
                 tire_lift_off: bool = False, signals=None) -> SimulationResult:
        """Response from rest to the road under the front (and rear) wheel.

        front      road height under the front wheel [m], a vectorized function of
                   time t [s] (e.g. ``suspension.roads.step(0.15)``)
        rear       road under the rear wheel [m] (default: flat, or the front road
                   delayed when ``speed`` is given); not together with ``speed``
        speed      forward speed [m/s]: the rear wheel meets the front's road
                   (a + b)/speed later
        t_end      duration [s], a multiple of dt;  dt  output sample interval [s]
        gravity    False: motion measured from static equilibrium. True: the
                   weights act from t = 0 on the car resting on unloaded springs
                   (the report's set-up), so the response includes the static sag
                   and the forces are totals
        nonlinear  False: the linear (small-angle) model, solved exactly by the
                   matrix exponential (exact for roads piecewise linear between
                   samples and the roads' breakpoints). True: the equations with
                   sin(theta) and cos(theta), integrated by DOP853 (rtol 1e-10)
                   between the roads' breakpoints

        damper     a :class:`~suspension.parts.Damper` for both suspensions, or a
                   pair ``(front, rear)`` (None in a pair: that axle keeps Cdf/Cdr)
        bump_stop  a :class:`~suspension.parts.BumpStop` for both, or a pair
        tire_lift_off  True: the tires only push and may leave the road
        signals    names of the signals to compute (default None: all of them); a
                   sweep over many designs that reads a few saves most of the work

        Returns every coordinate with ``_dot`` and ``_ddot``, ``Hf``, ``Hr`` with
        ``_dot``, and the signals of the class docstring, at ``.t`` [s].

        With any of damper, bump_stop, tire_lift_off the car starts at rest in
        static equilibrium under gravity (``gravity=True`` is not allowed then)
        and the result, a :class:`~suspension.results.NonlinearResult`, also
        has per axle ``damper_force_front``/``_rear`` and
        ``bump_stop_force_front``/``_rear`` [N] (on the body, up positive),
        ``tire_contact_force_front``/``_rear`` [N] (total, static axle load
        included), ``in_contact_front``/``_rear`` (bool) and ``.events``
        (parts named ``tire_front``, ``bump_stop_rear``, ``damper_front``, ...);
        ``suspension_force_*`` is then spring + damper + bump stop and
        ``tire_force_*`` the actual dynamic part (contact force minus static load).
        """
        if not isinstance(gravity, (bool, np.bool_)):
            raise ValueError(f"HalfCar.simulate: gravity = {gravity!r} must be True or False")
        if not isinstance(nonlinear, (bool, np.bool_)):
            raise ValueError(f"HalfCar.simulate: nonlinear = {nonlinear!r} must be True or False")
        roads = self.roads(front, rear, speed=speed)
        t = self.time_grid(t_end, dt)
        corners = [bp for road in roads.values() for bp in getattr(road, "breakpoints", ())]
        if damper is not None or bump_stop is not None or (
                _nl.check_lift_off(tire_lift_off, "HalfCar")):
            if gravity:
                raise ValueError("HalfCar.simulate: gravity=True (the weights applied to the "
                                 "car on unloaded springs) cannot be combined with damper, "
                                 "bump_stop or tire_lift_off, which start from static "
                                 "equilibrium with gravity acting")
            return self._select(self._simulate_parts(roads, t, corners, nonlinear, damper,
                                                     bump_stop, tire_lift_off), signals)
        g = GRAVITY if gravity else 0.0
        if nonlinear:
            # The integrator's segments may end anywhere, also next to a sample.
            return self._select(self._simulate_nonlinear(roads, t, g, separate_breakpoints(
                corners, t, drop_near_samples=False)), signals)
        # (_simulate_linear separates the corners from the samples itself.)
        return self._simulate_linear(roads, t, gravity=g, breakpoints=corners, signals=signals)

    def frequency_response(self, f, *, speed=None) -> FrequencyResponse:
        """Steady-state response to a harmonic road ``Re(exp(2 pi i f t))`` [m].

        f      frequencies [Hz], 1-D, non-negative
        speed  None: only the front road moves (rear flat). A speed [m/s]: the
               rear road is the front one delayed by (a + b)/speed, amplitude
               exp(-2 pi i f (a + b)/speed)
        Complex amplitudes per meter of road, named as in :meth:`simulate`.
        """
        f = np.asarray(f, dtype=float)
        front = np.ones(f.shape, dtype=complex)
        if speed is None:
            rear = np.zeros(f.shape, dtype=complex)
        else:
            rear = np.exp(-2j * np.pi * f * self.wheelbase_delay(speed))
        return self._frequency_response(f, {"Hf": front, "Hr": rear})

    # --- nonlinear parts ---------------------------------------------------------------
    def _simulate_parts(self, roads, t, corners, nonlinear, damper, bump_stop, lift_off):
        if type(self)._derive_nonlinear.__func__ is not HalfCar._derive_nonlinear.__func__:
            raise ValueError(f"{type(self).__name__}.simulate: damper, bump_stop and "
                             f"tire_lift_off need the derived equations (HalfCar); these are "
                             f"the report's printed ones")
        if not nonlinear:
            # Small angles: the links are the declared dashpots and tires.
            return simulate_with_parts(self, roads, t, corners, damper=damper,
                                       bump_stop=bump_stop, tire_lift_off=lift_off)
        dampers = _nl.per_suspension(damper, 2, "damper", Damper, "HalfCar")
        bump_stops = _nl.per_suspension(bump_stop, 2, "bump_stop", BumpStop, "HalfCar")
        # About static equilibrium: the spring preloads cancel the weights at any angle.
        system = self._large_angle_system(0.0, dampers, bump_stops, bool(lift_off))
        run = _nl.simulate(system, roads, self.inputs, t,
                           separate_breakpoints(corners, t, drop_near_samples=False))
        _, signals, units = self._nonlinear_signals(run, 0.0)
        for name, (values, unit) in _nl.law_signals(system, run).items():
            signals[name], units[name] = values, unit
        tires = [law for law in system.laws if law.part == "tire"]
        for axle, tire in zip(("_front", "_rear"), tires):
            signals["tire_force" + axle] = signals["tire_contact_force" + axle] - tire.preload
            spring = -(self.Ksf if axle == "_front" else self.Ksr) * \
                signals["suspension_deflection" + axle]
            signals["suspension_force" + axle] = (spring + signals["damper_force" + axle]
                                                  + signals.get("bump_stop_force" + axle, 0.0))
        return NonlinearResult(t, signals, units, run.events)

    # --- the nonlinear model ---------------------------------------------------------
    def _large_angle_system(self, g, dampers, bump_stops, lift_off):
        """The :class:`~suspension._engine.system.System` of the equations with sin and cos.

        The base equations are the lambdified :meth:`nonlinear_equations` (with
        gravity g [m/s^2]); the suspensions are links along the declared dampers
        at any angle, Delta_s = Zb + x sin(theta) - Zu (x = a, -b, from the
        declaration), so a part acts through the lever arm x cos(theta), as in
        the Euler equation; the tires are the declared ones (vertical at any angle).
        """
        rhs = _nonlinear_rhs(type(self))
        # By name, in the order the nonlinear equations were lambdified in.
        p = [getattr(self, name) for name in self.nonlinear_derivation().parameters]
        n = len(self.coordinates)

        def base(q, qd, u, ud):
            return rhs(np.concatenate([q, qd]), u[0], u[1], p, g)[n:]

        links = [self._large_angle_link(f"damper{suffix}", suffix)
                 for suffix in ("_front", "_rear")]
        return _nl.linear_model_system(
            self, suspensions=[("_front", None, self.Cdf), ("_rear", None, self.Cdr)],
            tires=self._tire_links(),
            dampers=dampers, bump_stops=bump_stops, lift_off=lift_off, gravity=GRAVITY,
            links=links, base=base)

    def _simulate_nonlinear(self, roads, t, g, breakpoints) -> SimulationResult:
        system = self._large_angle_system(g, [None, None], [None, None], False)
        run = _nl.simulate(system, roads, self.inputs, t, breakpoints)
        return self._nonlinear_signals(run, g)[0]

    def _nonlinear_signals(self, run, g):
        """The result of a large-angle run with the corners from the exact kinematics."""
        linear = self._result(run.t, run.q, run.qd, run.qdd, run.u, run.ud, g)
        signals = dict(linear)
        maps = [{nm: x[i] for i, nm in enumerate(names)} for x, names in
                ((run.q, self.coordinates), (run.qd, self.coordinates),
                 (run.qdd, self.coordinates), (run.u, self.inputs), (run.ud, self.inputs))]
        for name, (values, _unit) in self._large_angle_signals(*maps).items():
            signals[name] = values
        return SimulationResult(run.t, signals, linear.units), signals, dict(linear.units)


def _state_functions(d: Derivation) -> list:
    """Coordinates, their first two derivatives and the inputs: the Taylor variables."""
    t = d.t
    out = [q.diff(t, 2) for q in d.coordinates] + [q.diff(t) for q in d.coordinates]
    out += list(d.coordinates) + [u.diff(t) for u in d.inputs] + list(d.inputs)
    return out


def linearize(expr, variables, t):
    """First-order Taylor expansion of ``expr`` about ``variables = 0``.

    expr       a SymPy expression in functions of ``t`` and their derivatives
    variables  those functions/derivatives (highest derivatives first)
    Returns expr(0) + sum_i d expr/d x_i (0) x_i, written in the functions again.
    """
    xs = sm.symbols(f"x0:{len(variables)}")
    # A structural replacement, outermost first: q'' is replaced as a whole and
    # never read as (q')'.
    e = expr.xreplace(dict(zip(variables, xs)))
    at0 = {x: sm.S.Zero for x in xs}
    lin = e.xreplace(at0) + sum(e.diff(x).xreplace(at0) * x for x in xs)
    return sm.expand(lin).xreplace(dict(zip(xs, variables)))


@functools.cache
def _declaration() -> Declaration:
    """The half car's bodies, points and force elements (:mod:`suspension.declaration`):
    the body pitches (any angle: its corners are at Zb + x sin(theta)), each wheel
    only heaves; springs and dampers join the corners to the wheels, tires the
    wheels to the road."""
    return Declaration(
        parameters=_NAMES,
        bodies=(Body("body", "Mb", "Zb", pitch="theta", pitch_inertia="Iyy"),
                Body("wheel_front", "Muf", "Zuf"), Body("wheel_rear", "Mur", "Zur")),
        points={"body": ("body", "0", "0"),
                "corner_front": ("body", "a", "0"), "corner_rear": ("body", "-b", "0"),
                "wheel_front": ("wheel_front", "0", "0"), "wheel_rear": ("wheel_rear", "0", "0"),
                "road_front": "Hf", "road_rear": "Hr"},
        elements=(Spring("spring_front", "corner_front", "wheel_front", "Ksf"),
                  Dashpot("damper_front", "corner_front", "wheel_front", "Cdf"),
                  Spring("spring_rear", "corner_rear", "wheel_rear", "Ksr"),
                  Dashpot("damper_rear", "corner_rear", "wheel_rear", "Cdr"),
                  Tire("tire_front", "wheel_front", "road_front", "Ktf"),
                  Tire("tire_rear", "wheel_rear", "road_rear", "Ktr")),
        inputs=("Hf", "Hr"),
        symbols={"Mb": "M_b", "Iyy": "I_yy", "Muf": "M_uf", "Mur": "M_ur", "Ksf": "K_sf",
                 "Ksr": "K_sr", "Cdf": "C_df", "Cdr": "C_dr", "Ktf": "K_tf", "Ktr": "K_tr",
                 "Zb": "Z_b", "Zuf": "Z_uf", "Zur": "Z_ur", "Hf": "H_f", "Hr": "H_r"})


def _nonlinear_derivation() -> Derivation:
    # Newton for the CG and Euler about it, with the lever arms x cos(theta)
    # of the corner forces; the weight acts at the CG and has none.
    return _declaration().newton_euler(large_angles=True)


@functools.cache
def _cached_nonlinear(cls) -> Derivation:
    d = cls._derive_nonlinear()
    # Parameter values are read by name, so only the set of names must match.
    if set(d.parameters) != set(cls.parameter_names()):
        raise ValueError(f"{cls.__name__}: derivation parameters {tuple(d.parameters)} "
                         f"are not the fields {cls.parameter_names()}")
    return d


@functools.cache
def _nonlinear_rhs(cls):
    """``rhs(y, Hf, Hr, p, g)`` -> y' for the state y = (q, q') of the nonlinear model."""
    d = cls.nonlinear_derivation()
    t = d.t
    n = len(d.coordinates)
    qs = sm.symbols(f"q0:{n}")
    vs = sm.symbols(f"v0:{n}")
    acc = sm.symbols(f"a0:{n}")
    us = sm.symbols("hf hr")
    subs = {}
    for q, a_ in zip(d.coordinates, acc):
        subs[q.diff(t, 2)] = a_
    residual = sm.Matrix([eq.lhs - eq.rhs for eq in d.equations]).subs(subs)
    residual = residual.subs({q.diff(t): v for q, v in zip(d.coordinates, vs)})
    residual = residual.subs(dict(zip(d.coordinates, qs)) | dict(zip(d.inputs, us)))
    # The residual is linear in the accelerations: M(q) a = f(q, v, u).
    Mq = residual.jacobian(acc)
    force = -residual.subs({a_: 0 for a_ in acc})
    accel = Mq.LUsolve(force)
    p = list(d.parameters.values())
    fn = sm.lambdify((qs, vs, us, p, d.gravity), list(accel), modules="numpy", cse=True)

    def rhs(y, hf, hr, p_vals, g):
        out = np.empty(2 * n)
        out[:n] = y[n:]
        out[n:] = fn(y[:n], y[n:], (hf, hr), p_vals, g)
        return out

    return rhs
