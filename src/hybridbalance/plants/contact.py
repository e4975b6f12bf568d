"""Contact plant: a 2-D rigid-body wheel-ground simulation in pymunk (Sect. 4.3.6).

An independent check of the reduced model (Eqs. 28-33): nothing here uses the model's
equations. Two rigid bodies in a vertical plane (pymunk ``x`` = the model's ``+y``,
pymunk ``y`` = up):

* the **wheel**, a disc of mass ``2 m_w``, moment ``2 J_w`` and radius ``r`` (both wheels
  lumped; flat ground gives no yaw), the only body with a collision shape;
* the **body** (frame plus occupant), mass ``m_p``, moment ``J_p`` about its centroid, which
  lies at distance ``L`` from the axle; joined to the wheel by a pivot at the wheel centre.

The hub motors act between the two: torque ``-2u`` on the wheel and ``+2u`` on the body
(pymunk angles are counter-clockwise positive; a clockwise wheel torque drives the chair
towards ``+x``). A horizontal disturbance ``F`` acts at the body's centre of mass.
The wheel meets a static flat ground segment with Coulomb friction; rolling without slip
is not imposed but emerges from the contact, and slip is measured.

Sign conventions (checked in ``tests/test_contact.py``)::

    y        = wheel-centre x position            ydot     = wheel velocity x
    theta    = -body.angle                        thetadot = -body.angular_velocity
    rolling  : wheel.angular_velocity = -ydot / r
    slip     = wheel.velocity.x + wheel.angular_velocity * r   (contact-point speed, ground at rest)

Notes
-----
* **Effective friction.** pymunk's default arbiter friction is the *product* of the two
  shapes' coefficients (``Arbiter.friction`` docstring, Chipmunk ``cpArbiter``). The ground
  has friction ``1.0`` (:data:`GROUND_FRICTION`) and the wheel ``mu``, so the contact uses
  exactly ``mu`` (``1.0 * mu`` is exact in floating point).
* **Solver.** pymunk integrates with symplectic Euler and resolves contact and joint by
  sequential impulses; :class:`ContactSettings` documents the iteration count and the
  collision slop (the default slop, 0.1, is meant for pixel units: it would let the wheel
  sink up to 10 cm here).
* **Torques each substep.** pymunk resets ``Body.force`` and ``Body.torque`` after every
  ``Space.step``, so motor torques and the disturbance are re-applied before each substep.
* The motor reaction torque on the body is physical and always present here; the paper's
  reduced model omits it (``ModelOptions.body_reaction_torque``).
* **Substeps in C calls.** A substep is a few microseconds of Chipmunk, and pymunk's properties
  and ``Space.step`` (which also runs Python bookkeeping for bodies, shapes and callbacks added or
  removed during a step) add Python work to each: the loop through them took 1.6-2.0x as long
  (README, "The contact plant's substep loop"). ``make_step`` calls
  the C functions those wrap (``cpBodySetTorque``, ``cpBodySetForce``, ``cpSpaceStep``,
  ``cpBodyGetVelocity``, ``cpBodyGetAngularVelocity``) with the same arguments in the same
  order: in a run in which the disturbance never jumps inside a sample the states are equal bit
  for bit to those of the loop through pymunk's public API (``benchmarks/contact_step.py`` keeps
  it; the tests compare the two with ``==``). This uses pymunk's
  private ``_body``/``_space`` handles and ``pymunk._chipmunk_cffi.lib`` (pymunk is pinned in
  ``environment.lock``; the tests fail if an upgrade changes what they wrap). ``Space.step``'s
  bookkeeping has nothing to do here: nothing is added, removed or called back during a run.
  Its one check, that dynamic bodies have a positive, finite mass and moment, is
  :class:`~hybridbalance.model.Parameters`' own.
* **Equal substeps.** Each sample is split into equal substeps of at most ``max_substep``; a
  substep in which the disturbance jumps gets the force's mean over it (:func:`substep_forces`),
  so the impulse is kept (up to rounding) and, unlike in the ODE plant, the jump is not a substep
  boundary. Until 2026-12-20 the substeps were split at the jumps; a jump close to a sample edge
  then made one substep much shorter than the one before it, and after such a substep Chipmunk
  reported slip that was not there and, for the shortest, a pitch response a quarter of the ODE
  plant's. Runs suggest that whether the slip crosses the threshold depends on the ratio of
  consecutive substep lengths; Chipmunk's ``cpSpaceStep`` scales the impulses it carries over
  from the last step by ``dt / prev_dt``, and that this scaling is the path to the slip is a
  conjecture. Measured, and the
  numbers: README, "The contact plant's equal substeps" (``python benchmarks/contact_step.py
  --short-substeps``).
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pymunk
from pymunk._chipmunk_cffi import lib as _cp

from hybridbalance.disturbances import Disturbance
from hybridbalance.model import ModelOptions, Parameters
from hybridbalance.settings import ContactSettings, Settings

__all__ = ["ContactSettings", "ContactPlant", "GROUND_FRICTION", "make_ground", "substep_forces", "build"]

GROUND_FRICTION = 1.0
"""Friction coefficient of the ground shape; pymunk multiplies it by the other shape's."""

_GROUND_HALF_LENGTH = 1.0e4
"""Half-length of the ground segment (m): far beyond any run (80 N m for 10 s moves < 1 km)."""


_INITIAL_PENETRATION = 1e-9
"""Initial wheel-ground overlap (m) so contact is detected from the first substep."""


def make_ground(space: pymunk.Space, a=(-_GROUND_HALF_LENGTH, 0.0), b=(_GROUND_HALF_LENGTH, 0.0)) -> pymunk.Segment:
    """Add a static ground segment from ``a`` to ``b`` (m) with :data:`GROUND_FRICTION`, no bounce.

    Any shape with friction ``mu`` touching it has effective friction exactly ``mu``.
    """
    ground = pymunk.Segment(space.static_body, a, b, 0.0)
    ground.friction = GROUND_FRICTION
    ground.elasticity = 0.0
    space.add(ground)
    return ground


def substep_forces(disturbance: Disturbance, t0: float, t1: float, n: int, edges: Iterable[float]) -> list[float]:
    """Force of each of the ``n`` equal substeps of ``[t0, t1]`` (N): the disturbance's value on a
    substep without a jump, its mean over the substep (pieces weighted by their lengths, so the
    impulse is the disturbance's up to rounding) on one with a jump among ``edges`` strictly inside
    it; a jump exactly on a substep boundary splits nothing. The disturbance is piecewise constant,
    so each piece's value is read at its midpoint."""
    h = (t1 - t0) / n
    bounds = [t0 + k * h for k in range(n)] + [t1]
    out = []
    for a, b in zip(bounds[:-1], bounds[1:]):
        inner = sorted(e for e in edges if a < e < b)
        if not inner:
            out.append(float(disturbance.force(0.5 * (a + b))))
            continue
        pts = [a, *inner, b]
        impulse = sum(float(disturbance.force(0.5 * (p + q))) * (q - p) for p, q in zip(pts[:-1], pts[1:]))
        out.append(impulse / (b - a))
    return out


@dataclass
class ContactPlant:
    """Wheel-ground rigid-body plant (pymunk) with the plant interface of :mod:`~hybridbalance.plants.base`.

    Parameters
    ----------
    params : Parameters
        Table 1 parameters (masses, inertias, ``r``, ``L``, ``g``).
    mu : float
        Effective Coulomb friction coefficient wheel-ground.
    max_substep, iterations, collision_slop, slip_threshold
        See :class:`ContactSettings`.
    """

    params: Parameters
    mu: float = 1.0
    max_substep: float = 1e-3
    iterations: int = 50
    collision_slop: float = 1e-6
    slip_threshold: float = 1e-3
    name: str = "contact"
    settings: ContactSettings = field(init=False)

    def __post_init__(self) -> None:
        self.settings = ContactSettings(
            self.mu, self.max_substep, int(self.iterations), self.collision_slop, self.slip_threshold
        )
        self.reset(np.zeros(4))

    # -- construction -------------------------------------------------------------------
    def reset(self, x0, t0: float = 0.0) -> None:
        """Build a fresh space with the bodies placed for ``x0 = (y, theta, ydot, thetadot)``.

        The wheel touches the ground exactly (centre at height ``r``) and rolls:
        ``wheel.angular_velocity = -ydot / r``. The body's centre of mass is at
        ``(y + L sin theta, r + L cos theta)`` with velocity
        ``(ydot + L cos(theta) thetadot, -L sin(theta) thetadot)``.
        """
        p = self.params
        y, th, yd, thd = (float(v) for v in np.asarray(x0, float).reshape(4))
        space = pymunk.Space()
        space.gravity = (0.0, -p.g)
        space.iterations = int(self.settings.iterations)
        space.collision_slop = self.settings.collision_slop
        space.damping = 1.0  # no velocity damping
        self.ground = make_ground(space)

        wheel = pymunk.Body(2.0 * p.m_w, 2.0 * p.J_w)
        # a hair of penetration so the contact exists in the very first substep (pymunk
        # generates no contact at exactly zero distance, and the first substep would spin
        # a wheel in the air)
        wheel.position = (y, p.r - _INITIAL_PENETRATION)
        wheel.velocity = (yd, 0.0)
        wheel.angular_velocity = -yd / p.r
        wheel_shape = pymunk.Circle(wheel, p.r)
        wheel_shape.friction = self.settings.mu  # x GROUND_FRICTION = mu
        wheel_shape.elasticity = 0.0

        body = pymunk.Body(p.m_p, p.J_p)  # no shape: it never touches the ground or the wheel
        body.position = (y + p.L * math.sin(th), p.r + p.L * math.cos(th))
        body.angle = -th
        body.velocity = (yd + p.L * math.cos(th) * thd, -p.L * math.sin(th) * thd)
        body.angular_velocity = -thd

        pivot = pymunk.PivotJoint(wheel, body, (0.0, 0.0), (0.0, -p.L))
        space.add(wheel, wheel_shape, body, pivot)

        self.space, self.wheel, self.body, self.wheel_shape, self.pivot = space, wheel, body, wheel_shape, pivot
        self._y0 = y
        self.t = float(t0)
        self._substeps = 0
        self._slip_substeps = 0
        self._slip_time = 0.0
        self._max_motor_speed = abs(wheel.angular_velocity - body.angular_velocity)
        self._max_slip = 0.0
        self._normal_force = (p.m_p + 2.0 * p.m_w) * p.g  # static value until the first step
        self._friction_force = 0.0
        self._friction_ratio = 0.0
        self.state = self._read_state()

    # -- read-out -------------------------------------------------------------------------
    def _read_state(self) -> np.ndarray:
        w, b = self.wheel, self.body
        return np.array([w.position.x, -b.angle, w.velocity.x, -b.angular_velocity])

    def slip_speed(self) -> float:
        """Wheel contact-point speed relative to the (resting) ground, ``v_x + omega r`` (m/s)."""
        return self.wheel.velocity.x + self.wheel.angular_velocity * self.params.r

    def slip_distance(self) -> float:
        """Wheel-ground offset: axle travel minus rolled distance, ``y - y0 + r phi`` (m), with the
        wheel angle ``phi`` counted from 0 at the last reset (a fresh body)."""
        return (self.wheel.position.x - self._y0) + self.params.r * self.wheel.angle

    def mechanical_energy(self) -> float:
        """Kinetic plus gravitational energy of both bodies from pymunk's own state (J)."""
        # computed here: pymunk's Body.kinetic_energy is m v^2 + I w^2 (Chipmunk omits the 1/2)
        energy = 0.0
        for b in (self.wheel, self.body):
            v = b.velocity
            energy += 0.5 * b.mass * (v.x * v.x + v.y * v.y) + 0.5 * b.moment * b.angular_velocity**2
            energy += b.mass * self.params.g * b.position.y
        return energy

    def _contact_forces(self, h: float) -> None:
        normal, tangential = [0.0], [0.0]

        def collect(arbiter: pymunk.Arbiter) -> None:
            j = arbiter.total_impulse  # impulse of the last step; only the sign-free magnitudes are used
            n = arbiter.normal
            jn = j.dot(n)
            normal[0] += abs(jn)
            tangential[0] += abs(j.dot(n.perpendicular()))

        self.wheel.each_arbiter(collect)
        self._normal_force = normal[0] / h
        self._friction_force = tangential[0] / h
        self._friction_ratio = (
            self._friction_force / (self.settings.mu * self._normal_force)
            if self.settings.mu > 0 and self._normal_force > 0
            else 0.0
        )

    # -- stepping -------------------------------------------------------------------------
    def make_step(self, u: float, dt: float, disturbance: Disturbance) -> np.ndarray:
        """Advance by ``dt`` with the single-wheel torque ``u`` held, in equal substeps <= ``max_substep``.

        A substep in which the disturbance jumps gets the force's mean over the substep, so the
        impulse is kept up to rounding; the substeps are not split at the jump, as the ODE plant's are, because
        Chipmunk reports slip that is not there after a short substep (module docstring, "Equal
        substeps").
        """
        t0, t1 = self.t, self.t + dt
        n = max(1, math.ceil((t1 - t0) / self.settings.max_substep - 1e-9))
        h = (t1 - t0) / n
        edges = [b for b in disturbance.breakpoints() if t0 < b < t1]  # substep_forces sorts them
        if edges:
            forces = substep_forces(disturbance, t0, t1, n, edges)
        else:
            forces = [float(disturbance.force(0.5 * (t0 + t1)))] * n
        tau = 2.0 * float(u)
        thr = self.settings.slip_threshold
        r = self.params.r
        # Chipmunk's C functions, called as pymunk's setters, getters and Space.step call them
        # (see "Substeps in C calls" in the module docstring)
        wheel_c, body_c, space_c = self.wheel._body, self.body._body, self.space._space
        set_torque, set_force, space_step = _cp.cpBodySetTorque, _cp.cpBodySetForce, _cp.cpSpaceStep
        velocity, angular_velocity = _cp.cpBodyGetVelocity, _cp.cpBodyGetAngularVelocity
        max_slip, max_motor, slip_substeps, slip_time = (
            self._max_slip,
            self._max_motor_speed,
            self._slip_substeps,
            self._slip_time,
        )
        for F in forces:
            # Chipmunk clears force and torque after each step: apply them every substep
            set_torque(wheel_c, -tau)
            set_torque(body_c, tau)
            set_force(body_c, (F, 0.0))  # world frame, at the centre of gravity
            space_step(space_c, h)
            w_wheel = angular_velocity(wheel_c)
            s = abs(velocity(wheel_c).x + w_wheel * r)  # slip_speed()
            if s > max_slip:
                max_slip = s
            if s > thr:
                slip_substeps += 1
                slip_time += h
            w = abs(w_wheel - angular_velocity(body_c))
            if w > max_motor:
                max_motor = w
        self._substeps += n
        self._max_slip, self._max_motor_speed = max_slip, max_motor
        self._slip_substeps, self._slip_time = slip_substeps, slip_time
        self._contact_forces(h)
        self.t = t1
        self.state = self._read_state()
        return self.state.copy()

    def step_info(self) -> dict[str, float]:
        """Per-sample contact diagnostics (at the end of the sample).

        ``slip_speed`` (m/s), ``slip_distance`` (m), ``normal_force`` (N) and
        ``friction_force`` (N, magnitude) of the last substep, and ``friction_ratio``
        = friction / (mu N) (1 = at the Coulomb limit).
        """
        return {
            "slip_speed": self.slip_speed(),
            "slip_distance": self.slip_distance(),
            "normal_force": self._normal_force,
            "friction_force": self._friction_force,
            "friction_ratio": self._friction_ratio,
        }

    def statistics(self) -> dict[str, Any]:
        """Run totals: substeps, maximum |slip| (m/s), time slipping (s), final wheel-ground offset (m),
        maximum motor speed ``|omega_wheel - omega_body|`` (rad/s; the model has no speed limit)."""
        return {
            "plant": self.name,
            "mu": self.settings.mu,
            "substeps": self._substeps,
            "max_abs_slip_speed": self._max_slip,
            "slip_substeps": self._slip_substeps,
            "slip_time_s": self._slip_time,
            "slip_threshold": self.settings.slip_threshold,
            "final_slip_distance": self.slip_distance(),
            "max_motor_speed": self._max_motor_speed,
        }


def build(settings: Settings, params: Parameters, options: ModelOptions) -> ContactPlant:
    """Factory for :func:`hybridbalance.plants.make_plant`, reading ``settings.contact``
    (:class:`~hybridbalance.settings.ContactSettings`).

    ``options`` (the reduced model's switches) do not apply: the rigid-body plant always
    has the physical motor reaction torque.
    """
    s = settings.contact
    return ContactPlant(params, s.mu, s.max_substep, s.iterations, s.collision_slop, s.slip_threshold)
