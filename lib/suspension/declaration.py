"""A model declared once: its bodies, the points where parts attach, its force elements.

Every lumped model of the course is the same kind of object: rigid bodies that
move up and down (heave) and may pitch and roll, joined to each other and to
the road by springs, dashpots, tires and anti-roll bars. A declaration states
exactly that, in the model's own parameter names, and everything else is
derived from it:

    Declaration
      bodies     Body("body", mass="Mb", heave="Zb", pitch="theta", pitch_inertia="Iyy")
      points     {"corner_front": ("body", "a", "0"), "wheel_front": ("wheel_front", "0", "0"),
                  "road_front": "Hf"}                  (body, x [m], y [m])  or a road input
      elements   Spring("spring_front", "corner_front", "wheel_front", "Ksf"), Dashpot(...),
                 Tire("tire_front", "wheel_front", "road_front", "Ktf"),
                 AntiRollBar("bar_front", ("corner_fl", "wheel_fl"), ("corner_fr", "wheel_fr"),
                             "Kbf", "tf")

Axes (ISO 8855): x forward, y to the left, z up. A body's pitch angle is
positive nose up and its roll angle positive left side up, so a point of the
body at (x, y) from its center of gravity is at the height

    z = Z + x sin(theta)            (a body that only pitches, any angle)
    z = Z + y sin(phi)              (a body that only rolls, any angle)
    z = Z + x theta + y phi         (a body that pitches and rolls: small angles)

Every force acts vertically. An element between an upper point P and a lower
point Q pushes P up when Q comes closer: a spring with k (z_Q - z_P), a
dashpot with c (z_Q' - z_P'); Q feels the reaction. Springs carry no load
when every coordinate and road height is zero; gravity acts at each body's
center of gravity.

Two independent derivations of the equations of motion:

* :meth:`Declaration.newton_euler`, the course's form: per body, Newton for the
  center of gravity and Euler about it, each vertical force F at a point
  giving the moment F x cos(theta) in pitch and F y cos(phi) in roll (the
  horizontal lever arms);
* :meth:`Declaration.lagrange`: the kinetic energy, the potential energy of
  every spring, tire, bar and weight, and the dashpot forces, put through
  ``sympy.physics.mechanics.LagrangesMethod`` with the bodies as
  ``RigidBody`` objects in rotated reference frames (exact 3-D kinematics).
  The tests compare the two.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, field
from typing import ClassVar

import numpy as np
import sympy as sm

from ._linear import Derivation, LinearModel

__all__ = ["Body", "Spring", "Dashpot", "Tire", "AntiRollBar", "Declaration", "DeclaredModel"]


@dataclass(frozen=True)
class Body:
    """A rigid body that heaves and may pitch and roll.

    name           the body's name (also the name of its center of gravity as a point)
    mass           parameter name of its mass [kg]
    heave          coordinate name of its center of gravity's height [m], up positive
    pitch, roll    coordinate names of its angles [rad] (None: the body does not
                   turn that way); pitch nose up, roll left side up
    pitch_inertia  parameter name of the moment of inertia about the y axis
                   through the center of gravity [kg m^2] (with ``pitch``)
    roll_inertia   the same about the x axis [kg m^2] (with ``roll``)
    """

    name: str
    mass: str
    heave: str
    pitch: str | None = None
    pitch_inertia: str | None = None
    roll: str | None = None
    roll_inertia: str | None = None

    def __post_init__(self):
        for angle, inertia in (("pitch", "pitch_inertia"), ("roll", "roll_inertia")):
            if (getattr(self, angle) is None) != (getattr(self, inertia) is None):
                raise ValueError(f"Body {self.name!r}: give {angle} and {inertia} together "
                                 f"(got {angle}={getattr(self, angle)!r}, "
                                 f"{inertia}={getattr(self, inertia)!r})")

    @property
    def coordinates(self) -> tuple:
        """The body's coordinate names: its heave, then its pitch and roll if declared."""
        return tuple(c for c in (self.heave, self.pitch, self.roll) if c is not None)


@dataclass(frozen=True)
class Spring:
    """A linear spring between ``upper`` and ``lower`` points, stiffness parameter [N/m]."""

    name: str
    upper: str
    lower: str
    stiffness: str


@dataclass(frozen=True)
class Dashpot:
    """A linear damper between ``upper`` and ``lower`` points, coefficient parameter [N s/m]."""

    name: str
    upper: str
    lower: str
    damping: str


@dataclass(frozen=True)
class Tire:
    """A tire: spring (and optional damper) between a wheel point and a road point.

    Declared apart from a spring because it is the part that can leave the
    road (it only pushes), and it is where wheel loads are read.
    stiffness [N/m], damping [N s/m] (None: a purely elastic tire)
    """

    name: str
    wheel: str
    road: str
    stiffness: str
    damping: str | None = None


@dataclass(frozen=True)
class AntiRollBar:
    """A torsion bar that resists the difference of two suspension deflections.

    left, right     ``(body point, wheel point)`` of each side's suspension
    roll_stiffness  parameter name of the bar's roll stiffness [N m/rad]: the
                    moment on the body per radian of body roll with the
                    wheels held (the bar alone)
    track           parameter name of the distance between the two sides [m]

    With the deflections d = z_body - z_wheel of each side, the bar stores
    (1/2) (K_bar / track^2) (d_left - d_right)^2: it acts as a spring of wheel
    rate K_bar / track^2 [N/m] on the difference of the two sides, and not at
    all when both sides move together.
    """

    name: str
    left: tuple
    right: tuple
    roll_stiffness: str
    track: str


@dataclass(frozen=True, eq=False)
class Declaration:
    """Bodies, points and force elements of one model (see the module docstring).

    parameters  the model's parameter names, in constructor order
    bodies      :class:`Body` objects; their coordinates, in order, are the model's
    points      ``{name: (body, x, y)}`` with x, y expressions [m] in the
                parameter names (e.g. ``"a"``, ``"-tf/2"``), or ``{name: input}``
                for a point on the road that follows the road input of that name
    elements    force elements (:class:`Spring`, :class:`Dashpot`, :class:`Tire`,
                :class:`AntiRollBar`)
    inputs      the road inputs' names, in order
    symbols     ``{name: symbol name}`` for the printed equations (default: the name)
    positive_time  whether the time symbol t is declared positive (as the lesson
                that compares its own derivation with the model's declares it)
    gravity     False: the coordinates are measured from static equilibrium, where
                the weights and the springs' static preloads cancel, and the
                equations carry no weight (the oscillator of lesson 01)
    """

    parameters: tuple
    bodies: tuple
    points: dict
    elements: tuple
    inputs: tuple
    symbols: dict = field(default_factory=dict)
    positive_time: bool = False
    gravity: bool = True

    def __post_init__(self):
        names = [b.name for b in self.bodies]
        for point, where in self.points.items():
            if isinstance(where, str):
                if where not in self.inputs:
                    raise ValueError(f"point {point!r}: road input {where!r} is not one of "
                                     f"the inputs {self.inputs}")
            elif where[0] not in names:
                raise ValueError(f"point {point!r}: body {where[0]!r} is not one of {names}")
        for element in self.elements:
            for point in _element_points(element):
                if point not in self.points:
                    raise ValueError(f"{type(element).__name__} {element.name!r}: point "
                                     f"{point!r} is not declared")
            for p in _element_parameters(element):
                if p not in self.parameters:
                    raise ValueError(f"{type(element).__name__} {element.name!r}: "
                                     f"parameter {p!r} is not one of {self.parameters}")
        for e in self.elements:
            if isinstance(e, AntiRollBar):
                self._check_bar(e)
        for body in self.bodies:
            for p in (body.mass, body.pitch_inertia, body.roll_inertia):
                if p is not None and p not in self.parameters:
                    raise ValueError(f"Body {body.name!r}: parameter {p!r} is not one of "
                                     f"{self.parameters}")

    def _check_bar(self, e) -> None:
        (pl, wl), (pr, wr) = e.left, e.right
        where = {p: (self.points[p] if isinstance(self.points[p], str) else self.points[p][0])
                 for p in (pl, wl, pr, wr)}
        if where[wl] == where[wr]:
            raise ValueError(f"AntiRollBar {e.name!r}: its left and right wheel points "
                             f"{wl!r} and {wr!r} are on the same body {where[wl]!r}; an "
                             f"anti-roll bar joins two wheels of one axle, and this model "
                             f"has only one wheel there")
        if where[pl] != where[pr] or isinstance(self.points[pl], str):
            raise ValueError(f"AntiRollBar {e.name!r}: its body points {pl!r} and {pr!r} "
                             f"must be on the same body (the car body)")

    # --- names ---------------------------------------------------------------------
    @property
    def coordinates(self) -> tuple:
        """Every coordinate name, body by body (heave, pitch, roll), in model order."""
        return tuple(c for body in self.bodies for c in body.coordinates)

    @property
    def angle_coordinates(self) -> tuple:
        """The coordinates that are angles [rad] (pitch and roll); the others are heights [m]."""
        return tuple(c for body in self.bodies for c in (body.pitch, body.roll) if c)

    def element(self, name: str):
        """The element (spring, dashpot, tire or bar) called ``name``."""
        for e in self.elements:
            if e.name == name:
                return e
        raise KeyError(f"no force element {name!r}; declared: "
                       f"{[e.name for e in self.elements]}")

    # --- symbols ---------------------------------------------------------------------
    def _symbols(self):
        return _symbols(self)

    # --- kinematics ------------------------------------------------------------------
    def point_height(self, point: str, *, large_angles: bool = False):
        """Height of ``point`` [m] as an expression in the coordinates and inputs."""
        return _point_height(self, point, large_angles)

    def deflection(self, element, *, large_angles: bool = False):
        """Extension z_upper - z_lower [m] of a spring, dashpot or tire; for an
        anti-roll bar the difference d_left - d_right of its two sides' extensions."""
        if isinstance(element, AntiRollBar):
            (pl, wl), (pr, wr) = element.left, element.right
            h = functools.partial(self.point_height, large_angles=large_angles)
            return (h(pl) - h(wl)) - (h(pr) - h(wr))
        upper, lower = _ends(element)
        return (self.point_height(upper, large_angles=large_angles)
                - self.point_height(lower, large_angles=large_angles))

    def point_forces(self, *, large_angles: bool = False) -> list:
        """``[(point, vertical force on it [N], element name)]`` of every element."""
        s = self._symbols()
        t = s["t"]
        out = []
        for e in self.elements:
            d = self.deflection(e, large_angles=large_angles)
            if isinstance(e, AntiRollBar):
                rate = s["p"][e.roll_stiffness] / s["p"][e.track] ** 2
                f = -rate * d                    # on the left body point
                (pl, wl), (pr, wr) = e.left, e.right
                out += [(pl, f, e.name), (wl, -f, e.name), (pr, -f, e.name), (wr, f, e.name)]
                continue
            if isinstance(e, Spring):
                f = -s["p"][e.stiffness] * d
            elif isinstance(e, Dashpot):
                f = -s["p"][e.damping] * d.diff(t)
            else:  # Tire
                f = -s["p"][e.stiffness] * d
                if e.damping is not None:
                    f += -s["p"][e.damping] * d.diff(t)
            upper, lower = _ends(e)
            out += [(upper, f, e.name), (lower, -f, e.name)]
        return out

    # --- equations of motion -------------------------------------------------------------
    def newton_euler(self, *, large_angles: bool = False) -> Derivation:
        """Newton for each body's center of gravity, Euler about it.

        large_angles  False: small angles (linear equations). True: a body that
                      only pitches (or only rolls) keeps sin and cos; not
                      allowed for a body that both pitches and rolls
        """
        return _newton_euler(self, large_angles)

    def lagrange(self) -> Derivation:
        """Lagrange's equations from the energies, exact 3-D rotations (see module docstring)."""
        return _lagrange(self)

    def potential_energy(self, *, gravity: bool = True):
        """Strain energy of every spring, tire and bar (and the weights, where the
        declaration has gravity) [J]."""
        s = self._symbols()
        V = sm.S.Zero
        for e in self.elements:
            d = self.deflection(e, large_angles=True)
            if isinstance(e, (Spring, Tire)):
                V += s["p"][e.stiffness] * d ** 2 / 2
            elif isinstance(e, AntiRollBar):
                V += s["p"][e.roll_stiffness] / s["p"][e.track] ** 2 * d ** 2 / 2
        if gravity and self.gravity:
            for body in self.bodies:
                V += s["p"][body.mass] * s["g"] * s["q"][body.heave]
        return V

    def kinetic_energy(self):
        """(1/2) m Z'^2 + (1/2) I theta'^2 + (1/2) I phi'^2 summed over the bodies [J]
        (small angles: the exact energy has also the products of the angle rates)."""
        s = self._symbols()
        t = s["t"]
        T = sm.S.Zero
        for body in self.bodies:
            T += s["p"][body.mass] * s["q"][body.heave].diff(t) ** 2 / 2
            for angle, inertia in ((body.pitch, body.pitch_inertia),
                                   (body.roll, body.roll_inertia)):
                if angle:
                    T += s["p"][inertia] * s["q"][angle].diff(t) ** 2 / 2
        return T

    # --- numbers ------------------------------------------------------------------------
    def linear_maps(self):
        """Per class: a function of the parameter vector giving the linear
        coefficients of every point height and element deflection.

        Returns ``fn(p) -> (P, E)``: P[i] = heights of ``points`` (in order) as
        rows over (q, u); E[j] = deflections of ``elements`` as rows over (q, u).
        """
        return _linear_maps(self)

    def element_rate(self, element, values: dict) -> tuple[float, float]:
        """``(stiffness [N/m], damping [N s/m])`` of an element for parameter ``values``
        (an anti-roll bar: its wheel rate K_bar / track^2 and no damping)."""
        if isinstance(element, Spring):
            return values[element.stiffness], 0.0
        if isinstance(element, Dashpot):
            return 0.0, values[element.damping]
        if isinstance(element, Tire):
            return values[element.stiffness], (values[element.damping]
                                               if element.damping else 0.0)
        return values[element.roll_stiffness] / values[element.track] ** 2, 0.0


def _element_points(e) -> tuple:
    if isinstance(e, AntiRollBar):
        return (*e.left, *e.right)
    return _ends(e)


def _ends(e) -> tuple:
    if isinstance(e, Tire):
        return e.wheel, e.road
    return e.upper, e.lower


def _element_parameters(e) -> tuple:
    if isinstance(e, Spring):
        return (e.stiffness,)
    if isinstance(e, Dashpot):
        return (e.damping,)
    if isinstance(e, Tire):
        return (e.stiffness,) + ((e.damping,) if e.damping else ())
    return (e.roll_stiffness, e.track)


@functools.cache
def _symbols(d: Declaration) -> dict:
    t = sm.symbols("t", positive=True) if d.positive_time else sm.symbols("t")
    g = sm.symbols("g", positive=True)
    name = d.symbols.get
    p = {n: sm.Symbol(name(n, n), positive=True) for n in d.parameters}
    q = {c: sm.Function(name(c, c))(t) for c in d.coordinates}
    u = {r: sm.Function(name(r, r))(t) for r in d.inputs}
    return {"t": t, "g": g, "p": p, "q": q, "u": u}


def _offsets(d: Declaration, point: str):
    s = _symbols(d)
    body, x, y = d.points[point]
    return sm.sympify(x, locals=s["p"]), sm.sympify(y, locals=s["p"])


def _body(d: Declaration, name: str) -> Body:
    return next(b for b in d.bodies if b.name == name)


def _point_height(d: Declaration, point: str, large_angles: bool):
    s = _symbols(d)
    where = d.points[point]
    if isinstance(where, str):
        return s["u"][where]
    body = _body(d, where[0])
    x, y = _offsets(d, point)
    z = s["q"][body.heave]
    if large_angles and body.pitch and body.roll:
        raise ValueError(f"body {body.name!r} pitches and rolls: its equations here are "
                         f"for small angles (large_angles=False)")
    turn = sm.sin if large_angles else (lambda a: a)
    if body.pitch:
        z += x * turn(s["q"][body.pitch])
    elif x != 0:
        _no_lever(body, point, "x", x, "pitch")
    if body.roll:
        z += y * turn(s["q"][body.roll])
    elif y != 0:
        _no_lever(body, point, "y", y, "roll")
    return z


def _no_lever(body, point, axis, value, angle):
    raise ValueError(f"point {point!r} is at {axis} = {value} on body {body.name!r}, which "
                     f"does not {angle}: put it at {axis} = 0 or give the body a {angle} angle")


@functools.cache
def _newton_euler(d: Declaration, large_angles: bool) -> Derivation:
    s = _symbols(d)
    t, g = s["t"], s["g"]
    forces = d.point_forces(large_angles=large_angles)
    equations = []
    for body in d.bodies:
        on_body = [(pt, f) for pt, f, _ in forces
                   if not isinstance(d.points[pt], str) and d.points[pt][0] == body.name]
        m = s["p"][body.mass]
        weight = m * g if d.gravity else sm.S.Zero
        equations.append(sm.Eq(m * s["q"][body.heave].diff(t, 2),
                               sum((f for _, f in on_body), sm.S.Zero) - weight))
        # Euler about the center of gravity: a vertical force F at (x, y) has the
        # horizontal lever arms x cos(theta) in pitch and y cos(phi) in roll.
        for angle, inertia, axis in ((body.pitch, body.pitch_inertia, 0),
                                     (body.roll, body.roll_inertia, 1)):
            if not angle:
                continue
            a = s["q"][angle]
            arm = sm.cos(a) if large_angles else sm.S.One
            moment = sum((f * _offsets(d, pt)[axis] * arm for pt, f in on_body), sm.S.Zero)
            equations.append(sm.Eq(s["p"][inertia] * a.diff(t, 2), moment))
    return Derivation(t=t, coordinates=tuple(s["q"][c] for c in d.coordinates),
                      parameters=dict(s["p"]), inputs=tuple(s["u"][r] for r in d.inputs),
                      gravity=g if d.gravity else None, equations=tuple(equations))


@functools.cache
def _lagrange(d: Declaration) -> Derivation:
    import sympy.physics.mechanics as me

    s = _symbols(d)
    t, g = s["t"], s["g"]
    # sympy.physics.mechanics knows functions of its own time symbol only; the
    # equations are written in the declaration's t at the end.
    t0 = me.dynamicsymbols._t
    s = dict(s, q={c: f.func(t0) for c, f in s["q"].items()},
             u={r: f.func(t0) for r, f in s["u"].items()})
    N = me.ReferenceFrame("N")
    O = me.Point("O")
    O.set_vel(N, 0)
    points, frames, centers, rigid = {}, {}, {}, []
    for body in d.bodies:
        B = me.ReferenceFrame(f"B_{body.name}")
        # Pitch (nose up) is a turn of -theta about y; then roll (left up) about the new x.
        angles = (-s["q"][body.pitch] if body.pitch else 0,
                  s["q"][body.roll] if body.roll else 0, 0)
        B.orient_body_fixed(N, angles, "YXZ")
        G = O.locatenew(f"G_{body.name}", s["q"][body.heave] * N.z)
        G.set_vel(N, s["q"][body.heave].diff(t0) * N.z)
        Ixx = s["p"][body.roll_inertia] if body.roll else 0
        Iyy = s["p"][body.pitch_inertia] if body.pitch else 0
        # The inertia about z only meets products of angle rates (second order);
        # a symbol of its own shows that it never reaches the equations used.
        Izz = sm.Symbol(f"I_zz_{body.name}") if (body.pitch and body.roll) else 0
        rigid.append(me.RigidBody(body.name, G, B, s["p"][body.mass],
                                  (me.inertia(B, Ixx, Iyy, Izz), G)))
        frames[body.name], centers[body.name] = B, G
    for name, where in d.points.items():
        if isinstance(where, str):
            P = O.locatenew(name, s["u"][where] * N.z)
            P.set_vel(N, s["u"][where].diff(t0) * N.z)
        else:
            x, y = _offsets(d, name)
            B, G = frames[where[0]], centers[where[0]]
            P = G.locatenew(name, x * B.x + y * B.y)
            P.v2pt_theory(G, N, B)
        points[name] = P
    height = {name: P.pos_from(O).dot(N.z) for name, P in points.items()}
    V = sm.S.Zero
    loads = []
    for e in d.elements:
        if isinstance(e, AntiRollBar):
            (pl, wl), (pr, wr) = e.left, e.right
            diff = (height[pl] - height[wl]) - (height[pr] - height[wr])
            V += s["p"][e.roll_stiffness] / s["p"][e.track] ** 2 * diff ** 2 / 2
            continue
        upper, lower = _ends(e)
        ext = height[upper] - height[lower]
        stiffness = e.stiffness if isinstance(e, (Spring, Tire)) else None
        damping = e.damping if isinstance(e, (Dashpot, Tire)) else None
        if stiffness:
            V += s["p"][stiffness] * ext ** 2 / 2
        if damping:
            rate = (points[upper].vel(N) - points[lower].vel(N)).dot(N.z)
            force = -s["p"][damping] * rate
            loads += [(points[upper], force * N.z), (points[lower], -force * N.z)]
    for body in rigid if d.gravity else ():
        V += body.mass * g * centers[body.name].pos_from(O).dot(N.z)
    L = me.Lagrangian(N, *rigid) - V
    qs = [s["q"][c] for c in d.coordinates]
    # Loads on road points act on no coordinate; LagrangesMethod drops them.
    lm = me.LagrangesMethod(L, qs, forcelist=loads, frame=N)
    lhs = lm.form_lagranges_equations()
    eqs = tuple(sm.Eq(sm.S.Zero, -e.xreplace({t0: t})) for e in lhs)
    own = _symbols(d)
    return Derivation(t=t, coordinates=tuple(own["q"][c] for c in d.coordinates),
                      parameters=dict(own["p"]), inputs=tuple(own["u"][r] for r in d.inputs),
                      gravity=g if d.gravity else None, equations=eqs)


@functools.cache
def _linear_maps(d: Declaration):
    s = _symbols(d)
    qs = [s["q"][c] for c in d.coordinates]
    us = [s["u"][r] for r in d.inputs]
    x = sm.symbols(f"x0:{len(qs) + len(us)}")
    sub = dict(zip(qs + us, x))
    heights = sm.Matrix([d.point_height(p).xreplace(sub) for p in d.points])
    defl = sm.Matrix([d.deflection(e).xreplace(sub) for e in d.elements])
    P = heights.jacobian(x)
    E = defl.jacobian(x)
    fn = sm.lambdify([list(s["p"].values())], [P, E], modules="numpy")

    def maps(p_vals):
        P_, E_ = fn(list(p_vals))
        return (np.asarray(P_, dtype=float).reshape(len(d.points), len(x)),
                np.asarray(E_, dtype=float).reshape(len(d.elements), len(x)))

    return maps


@functools.cache
def _large_angle_motion(d: Declaration):
    """Heights of every point and extensions of every element at any angle (a body
    that only pitches or only rolls: ``z = Z + x sin(theta)``), with their first
    two time derivatives, lambdified once per declaration.

    Returns ``motion(q, qd, qdd, u, ud, p_vals)`` -> ``({point: (z, z', z'')},
    {element: (e, e')})``, arrays shaped like the coordinates' values (a road
    point's z'' is left out: the roads' second derivatives are not inputs), and
    ``extension_functions(element)`` -> ``(e(q, p), de/dq(q, p))`` of an element
    between body points (no road in it), for the integrator's links.
    """
    s = _symbols(d)
    t = s["t"]
    qs = [s["q"][c] for c in d.coordinates]
    us = [s["u"][r] for r in d.inputs]
    n, m = len(qs), len(us)
    x, v, a = (sm.symbols(f"{k}0:{n}") for k in ("x", "v", "a"))
    w, wd = sm.symbols(f"w0:{m}"), sm.symbols(f"wd0:{m}")
    # Highest derivatives first, so that q'' is never read as (q')'.
    sub = ({f.diff(t, 2): ai for f, ai in zip(qs, a)} | {f.diff(t): vi for f, vi in zip(qs, v)}
           | {f.diff(t): wi for f, wi in zip(us, wd)})
    base = dict(zip(qs, x)) | dict(zip(us, w))

    def symbolic(expr):
        return expr.subs(sub).subs(base)

    exprs, keys = [], []
    for point in d.points:
        z = d.point_height(point, large_angles=True)
        on_road = isinstance(d.points[point], str)
        for order, expr in enumerate((z, z.diff(t)) + (() if on_road else (z.diff(t, 2),))):
            keys.append(("point", point, order))
            exprs.append(symbolic(expr))
    for e in d.elements:
        ext = d.deflection(e, large_angles=True)
        for order, expr in enumerate((ext, ext.diff(t))):
            keys.append(("element", e.name, order))
            exprs.append(symbolic(expr))
    p = list(s["p"].values())
    fn = sm.lambdify([x, v, a, w, wd, p], exprs, modules="numpy", cse=True)

    def motion(q, qd, qdd, u, ud, p_vals):
        shape = np.shape(q[0])
        values = [np.broadcast_to(np.asarray(val, dtype=float), shape)
                  for val in fn(q, qd, qdd, u, ud, list(p_vals))]
        points, elements = {}, {}
        for (kind, name, order), val in zip(keys, values):
            (points if kind == "point" else elements).setdefault(name, []).append(val)
        return ({k: tuple(val) for k, val in points.items()},
                {k: tuple(val) for k, val in elements.items()})

    @functools.cache  # built once per element: a simulation asks at every run
    def extension_functions(element_name: str):
        ext = symbolic(d.deflection(d.element(element_name), large_angles=True))
        if ext.free_symbols & set(w):
            raise ValueError(f"element {element_name!r} reaches a road: its extension "
                             "is not a link between bodies")
        grad = [ext.diff(xi) for xi in x]
        e_fn = sm.lambdify([x, p], ext, modules="numpy")
        g_fn = sm.lambdify([x, p], grad, modules="numpy")

        # Called at every step of the integrator with q of shape (n,): that case
        # first, without broadcasting.
        def extension(q, p_vals):
            value = e_fn(q, p_vals)
            return value if np.ndim(q[0]) == 0 else np.broadcast_to(value, np.shape(q[0]))

        def jacobian(q, p_vals):
            if np.ndim(q[0]) == 0:
                return np.array(g_fn(q, p_vals), dtype=float)
            shape = np.shape(q[0])
            return np.array([np.broadcast_to(np.asarray(g, dtype=float), shape)
                             for g in g_fn(q, p_vals)])

        return extension, jacobian

    return motion, extension_functions


# --- a linear model made from its declaration ------------------------------------------

class DeclaredModel(LinearModel):
    """A :class:`~suspension._linear.LinearModel` whose equations and signals
    come from one :class:`Declaration` (``cls._declare()``).

    ``_derive`` is the declaration's small-angle Newton-Euler derivation;
    ``signal_spec`` names the result's extra signals, each read off the
    declaration:

        {"Zs_fl": ("height", "corner_fl")}            point height [m] (+ _dot, _ddot)
        {"tire_deflection_fl": ("deflection", "tire_fl")}   an element's extension [m]
        {"suspension_force_fl": ("force", "corner_fl", ("spring_fl", "damper_fl"))}
                                  vertical force of those elements on the point [N]
        {"body_acceleration": ("acceleration", "body")}   a point's z'' [m/s^2]
    """

    signal_spec: ClassVar[dict] = {}
    # {element name: suffix} of the dashpots and tires that nonlinear parts
    # replace (a damper, a bump stop, a tire that can lift off); their signals
    # are named with the suffix (damper_force_fl, in_contact_fl, ...).
    part_suffixes: ClassVar[dict] = {}

    @classmethod
    def _declare(cls) -> Declaration:
        raise NotImplementedError

    @classmethod
    def declaration(cls) -> Declaration:
        """The model's bodies, points and force elements (built once per class)."""
        return _declared(cls)

    @classmethod
    def _derive(cls) -> Derivation:
        # As written from the diagrams: each element's force, times its lever arm.
        return cls.declaration().newton_euler()

    def point_motion(self, result, point: str) -> dict:
        """Height, velocity and acceleration of a declared body point in a result.

        result  a :class:`~suspension.results.SimulationResult` of this model
                (or a frequency response: then complex amplitudes per meter)
        point   a point of :meth:`declaration` on a body (e.g. ``"corner_fl"``)
        Returns ``{"z": [m], "z_dot": [m/s], "z_ddot": [m/s^2]}``, small angles.
        """
        decl = self.declaration()
        if point not in decl.points or isinstance(decl.points[point], str):
            bodies = [p for p, w in decl.points.items() if not isinstance(w, str)]
            raise ValueError(f"{type(self).__name__}.point_motion: point = {point!r} is not "
                             f"a body point; the body points are {bodies}")
        P, _ = self._linear_maps()
        row = P[list(decl.points).index(point)][:len(self.coordinates)]
        return {f"z{s}": sum(c * result[f"{name}{s}"] for c, name in zip(row, self.coordinates)
                             if c != 0.0)
                for s in ("", "_dot", "_ddot")}

    def _linear_maps(self):
        key = "_declared_maps"
        if key not in self.__dict__:
            decl = self.declaration()
            P, E = decl.linear_maps()([getattr(self, n) for n in decl.parameters])
            object.__setattr__(self, key, (P, E))
        return self.__dict__[key]

    def _large_angle_signals(self, q, qd, qdd, u, ud) -> dict:
        """The signals of ``signal_spec`` at any angle (the rigid-body kinematics
        with sin and cos), for a run of the large-angle equations; arguments as
        for ``_extra_signals`` (dicts of arrays by coordinate and input name)."""
        decl = self.declaration()
        motion, _ = _large_angle_motion(decl)
        points, elements = motion(*([a[c] for c in names] for a, names in (
            (q, decl.coordinates), (qd, decl.coordinates), (qdd, decl.coordinates),
            (u, decl.inputs), (ud, decl.inputs))), [getattr(self, n) for n in decl.parameters])
        values = self.parameters()
        out = {}
        for name, (kind, *args) in self.signal_spec.items():
            if kind == "height":
                z, zd, zdd = points[args[0]]
                out[name], out[name + "_dot"], out[name + "_ddot"] = \
                    (z, "m"), (zd, "m/s"), (zdd, "m/s^2")
            elif kind == "acceleration":
                out[name] = (points[args[0]][2], "m/s^2")
            elif kind == "deflection":
                out[name] = (elements[args[0]][0], "m")
            elif kind == "force":
                point, names = args
                force = 0.0
                for element_name in names:
                    e = decl.element(element_name)
                    k, c = decl.element_rate(e, values)
                    ext, rate = elements[element_name]
                    force = force - _force_sign(e, point) * (k * ext + c * rate)
                out[name] = (force, "N")
            else:
                raise ValueError(f"{type(self).__name__}.signal_spec[{name!r}]: unknown "
                                 f"kind {kind!r}")
        return out

    def _large_angle_link(self, element_name: str, suffix: str):
        """The integrator's link along element ``element_name`` (between two body
        points) at any angle: its extension and gradient from the declaration."""
        from ._engine import Link

        decl = self.declaration()
        extension, jacobian = _large_angle_motion(decl)[1](element_name)
        p_vals = [getattr(self, n) for n in decl.parameters]
        _, E = self._linear_maps()
        row = E[[e.name for e in decl.elements].index(element_name)]
        n = len(self.coordinates)
        return Link(suffix, row[:n], np.zeros(len(self.inputs)),
                    extension=lambda q: extension(q, p_vals),
                    jacobian=lambda q: jacobian(q, p_vals))

    def _tire_links(self) -> list:
        """The engine's tires: ``(suffix, row over q, row over the road inputs,
        stiffness, damping)`` of every declared :class:`Tire` in ``part_suffixes``,
        in declaration order. A tire's deflection is linear at any angle (the wheel
        and the road move vertically), so these rows serve the large-angle runs too."""
        decl = self.declaration()
        _, E = self._linear_maps()
        n, values = len(self.coordinates), self.parameters()
        links = []
        for i, e in enumerate(decl.elements):
            if isinstance(e, Tire) and e.name in self.part_suffixes:
                k, c = decl.element_rate(e, values)
                links.append((self.part_suffixes[e.name], E[i, :n], -E[i, n:], k, c))
        return links

    def _extra_signals(self, q, qd, qdd, u, ud) -> dict:
        # Linear in every argument (the frequency response reuses it): each signal
        # is a row of the declaration's maps times (q, u), (q', u') or (q'', 0).
        decl = self.declaration()
        P, E = self._linear_maps()
        points, elements = list(decl.points), [e.name for e in decl.elements]
        first = next(iter(q.values()))
        zero = 0 * first
        X, XD, XDD = (np.array(np.broadcast_arrays(
            *([a[c] for c in decl.coordinates] + [b[r] if b is not None else zero
                                                  for r in decl.inputs])))
            for a, b in ((q, u), (qd, ud), (qdd, None)))
        values = self.parameters()
        out = {}
        for name, (kind, *args) in self.signal_spec.items():
            if kind == "height":
                row = P[points.index(args[0])]
                out[name] = (row @ X, "m")
                out[name + "_dot"] = (row @ XD, "m/s")
                out[name + "_ddot"] = (row @ XDD, "m/s^2")
            elif kind == "acceleration":
                out[name] = (P[points.index(args[0])] @ XDD, "m/s^2")
            elif kind == "deflection":
                out[name] = (E[elements.index(args[0])] @ X, "m")
            elif kind == "force":
                point, names = args
                row, rate = 0.0, 0.0
                for element_name in names:
                    e = decl.element(element_name)
                    k, c = decl.element_rate(e, values)
                    sign = _force_sign(e, point)
                    row = row - sign * k * E[elements.index(element_name)]
                    rate = rate - sign * c * E[elements.index(element_name)]
                out[name] = (row @ X + rate @ XD, "N")
            else:
                raise ValueError(f"{type(self).__name__}.signal_spec[{name!r}]: unknown "
                                 f"kind {kind!r}")
        return out


def _force_sign(e, point) -> float:
    """+1 or -1: the force of element ``e`` on ``point`` over the force on its
    first point (the upper end; an anti-roll bar's left body point)."""
    if isinstance(e, AntiRollBar):
        signs = {e.left[0]: 1.0, e.left[1]: -1.0, e.right[0]: -1.0, e.right[1]: 1.0}
    else:
        upper, lower = _ends(e)
        signs = {upper: 1.0, lower: -1.0}
    if point not in signs:
        raise ValueError(f"{type(e).__name__} {e.name!r} does not act on point {point!r}")
    return signs[point]


@functools.cache
def _declared(cls) -> Declaration:
    d = cls._declare()
    if d.coordinates != tuple(cls.coordinates) or d.inputs != tuple(cls.inputs):
        raise ValueError(f"{cls.__name__}: declared coordinates {d.coordinates} and inputs "
                         f"{d.inputs} differ from the class's {cls.coordinates}, {cls.inputs}")
    if set(d.angle_coordinates) != set(cls.angle_coordinates):
        raise ValueError(f"{cls.__name__}: declared angles {d.angle_coordinates} differ from "
                         f"angle_coordinates {cls.angle_coordinates}")
    if tuple(d.parameters) != cls.parameter_names():
        raise ValueError(f"{cls.__name__}: declared parameters {d.parameters} are not the "
                         f"fields {cls.parameter_names()}")
    return d


def simulate_with_parts(model: DeclaredModel, roads: dict, t, breakpoints, *, damper,
                        bump_stop, tire_lift_off):
    """A declared model with nonlinear parts (lesson 09) on its dashpots and tires.

    Every :class:`Dashpot` named in ``model.part_suffixes`` is a suspension: a
    :class:`~suspension.parts.Damper` replaces its linear coefficient, a
    :class:`~suspension.parts.BumpStop` acts on the same deflection; every
    :class:`Tire` there may lift off. The links are the elements' deflections,
    read from the declaration (no kinematics written a second time). The car
    starts at rest in static equilibrium with gravity acting; the result is a
    :class:`~suspension.results.NonlinearResult` whose ``tire_force`` signals
    are the actual dynamic parts (contact force minus static load), and whose
    ``suspension_force`` signals (where the model has them) are spring +
    damper + bump stop.
    """
    from . import _engine
    from .constants import GRAVITY
    from .parts import BumpStop, Damper
    from .results import NonlinearResult

    owner = type(model).__name__
    decl = model.declaration()
    _, E = model._linear_maps()
    n = len(model.coordinates)
    values = model.parameters()
    names = [e.name for e in decl.elements]
    dashpots = [e for e in decl.elements if isinstance(e, Dashpot) and e.name in model.part_suffixes]
    labels = [model.part_suffixes[e.name].lstrip("_") for e in dashpots]
    suspensions = [(model.part_suffixes[e.name], E[names.index(e.name), :n], values[e.damping])
                   for e in dashpots]
    system = _engine.linear_model_system(
        model, suspensions=suspensions, tires=model._tire_links(),
        dampers=_engine.per_suspension(damper, len(dashpots), "damper", Damper, owner,
                                       labels if len(labels) > 1 else None),
        bump_stops=_engine.per_suspension(bump_stop, len(dashpots), "bump_stop", BumpStop,
                                          owner, labels if len(labels) > 1 else None),
        lift_off=_engine.check_lift_off(tire_lift_off, owner), gravity=GRAVITY)
    run = _engine.simulate(system, roads, model.inputs, t, breakpoints)
    signals, units = _engine.nonlinear_result(model, system, run)
    for law in system.laws:
        if law.part == "tire":
            suffix = system.links[law.link].suffix
            signals["tire_force" + suffix] = signals["tire_contact_force" + suffix] - law.preload
    for e in dashpots:
        suffix = model.part_suffixes[e.name]
        if "suspension_force" + suffix not in signals:
            continue
        spring = next(s for s in decl.elements if isinstance(s, Spring)
                      and (s.upper, s.lower) == (e.upper, e.lower))
        k = values[spring.stiffness]
        signals["suspension_force" + suffix] = (-k * E[names.index(spring.name), :n] @ run.q
                                                + signals["damper_force" + suffix]
                                                + signals["bump_stop_force" + suffix])
    return NonlinearResult(t, signals, units, run.events)
