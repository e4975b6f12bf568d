"""Reduced-order wheelchair-occupant model (paper Sect. 2, Eqs. 1-33).

The dynamics are written **once**, in :func:`accelerations_function` (which
:func:`accelerations` calls), against an injected ``sin``/``cos`` pair, so the same
expression serves

* the plant (scalar ``math`` functions; ``ODEPlant.make_step`` makes the function of its
  parameter set once per sample, :mod:`hybridbalance.plants.ode`),
* vectorised analyses (``numpy`` arrays), and
* the NMPC prediction model (CasADi ``SX``/``MX`` symbols, :func:`casadi_dynamics`).

State ``x = [y, theta, ydot, thetadot]`` (Eq. 32), input ``u`` = single-wheel torque
(N m); both wheels receive ``u`` so the total longitudinal force is ``2u/r``.
``theta`` is the pitch from the vertical, positive when the centre of mass lies ahead
of the axle (in the direction of positive ``y``).

Notes
-----
Generalised forces of a horizontal force ``F`` at the centre of mass follow from
virtual work: the centre of mass sits at ``(y + L sin(theta), L cos(theta))`` above
the axle, so ``delta W = F (delta y + L cos(theta) delta theta)`` and
``Q_y = F``, ``Q_theta = F L cos(theta)``.

Eq. 28 prints ``B_d = [2/r]`` as a 1x1 matrix; with the 2-vector ``v`` of Eq. 27 it
must be the column ``[2/r, 0]^T``, which is also what Eq. 31 uses (erratum E1).

The paper's model applies the wheel torque to the wheels only (``Q_theta`` gets no
``-2u``): the reaction torque of the hub motors on the body is absent. A physical
motor mounted on the body pushes back on it with ``-2u``; this is
``body_reaction_torque=True`` (:class:`ModelOptions`). The paper's form is the
default so its tables are reproduced as printed.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import asdict, dataclass, fields, replace

import numpy as np

__all__ = [
    "Parameters",
    "ModelOptions",
    "mass_matrix",
    "accelerations",
    "accelerations_function",
    "dynamics",
    "dynamics_vectorised",
    "casadi_dynamics",
    "casadi_parametric_dynamics",
    "parameter_vector",
    "linearise",
    "centre_of_mass",
    "STATE_NAMES",
]

STATE_NAMES = ("y", "theta", "ydot", "thetadot")


@dataclass(frozen=True)
class Parameters:
    """Physical parameters of the wheelchair-occupant system (Table 1).

    ``m_p`` is derived from Eq. 1 (``m_p = m_b + m_h``), never typed in twice.
    """

    m_b: float = 7.0
    """Wheelchair body mass excluding the driving wheels (kg)."""
    m_h: float = 46.0
    """Occupant mass (kg)."""
    m_w: float = 2.0
    """Mass of a single driving wheel (kg)."""
    J_p: float = 6.64
    """Pitch inertia of the equivalent upper body about its centroid (kg m^2)."""
    J_w: float = 0.0262
    """Inertia of a single driving wheel about its axis (kg m^2)."""
    r: float = 0.162
    """Driving-wheel radius (m)."""
    L: float = 0.38
    """Distance from the wheel axle to the overall centre of mass (m)."""
    g: float = 9.81
    """Gravitational acceleration (m s^-2)."""

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if not isinstance(value, (int, float)) or not math.isfinite(value):
                raise ValueError(f"parameter {f.name!r} must be a finite number, got {value!r}")
            if value <= 0:
                raise ValueError(f"parameter {f.name!r} must be positive, got {value!r}")

    @property
    def m_p(self) -> float:
        """Equivalent upper-pendulum body mass, Eq. 1: ``m_b + m_h`` (kg)."""
        return self.m_b + self.m_h

    def scaled(self, *, mass_factor: float = 1.0, length_factor: float = 1.0) -> Parameters:
        """Parameters with ``m_p`` scaled by ``mass_factor`` and ``L`` by ``length_factor``.

        The mass factor ``rho_m = m_p / m_p0`` (Eq. 44) scales body and occupant alike so
        that ``m_p = m_b + m_h`` keeps holding; ``J_p`` (about the centroid) is kept, as in
        a one-factor-at-a-time study of the two named parameters.
        """
        return replace(
            self,
            m_b=self.m_b * mass_factor,
            m_h=self.m_h * mass_factor,
            L=self.L * length_factor,
        )

    def as_dict(self) -> dict[str, float]:
        d = asdict(self)
        d["m_p"] = self.m_p
        return d


@dataclass(frozen=True)
class ModelOptions:
    """Modelling assumptions that can be switched (paper's form is the default)."""

    body_reaction_torque: bool = False
    """Apply the motors' reaction torque ``-2u`` to the body (physical hub motors).
    ``False`` is the paper's Eqs. 28/31, where the torque acts on the wheels only."""


def _constant_terms(p: Parameters):
    """``(M11, M22, m_p L)``: the entries of the mass matrix (Eqs. 28 and 30) that do not depend on
    ``theta``, and the factor of ``cos(theta)`` in ``M12``."""
    m_p = p.m_p
    return m_p + 2.0 * p.m_w + 2.0 * p.J_w / p.r**2, p.J_p + m_p * p.L**2, m_p * p.L


def mass_matrix(theta, p: Parameters, cos: Callable = math.cos):
    """Entries ``(M11, M12, M22)`` of the reduced mass matrix, Eqs. 28 and 30."""
    M11, M22, m_p_L = _constant_terms(p)
    return M11, m_p_L * cos(theta), M22


def accelerations_function(
    p: Parameters, options: ModelOptions = ModelOptions(), sin: Callable = math.sin, cos: Callable = math.cos
) -> Callable:
    """Eq. 31 for one parameter set: ``f(theta, thetadot, u, force) -> (yddot, thetaddot)``.

    The terms of ``p`` alone (``M11``, ``M22``, ``m_p L``, ``m_p g L``) are computed once, when ``f``
    is made; :func:`accelerations` makes ``f`` and calls it once. The ODE plant makes it once per
    sample and calls it four times per RK4 substep (4,000 times per simulated second), where the
    general form's attribute and property lookups on every call were a large part of the step
    (``benchmarks/plant_step.py``). ``sin``, ``cos`` and the arguments of ``f`` as in
    :func:`accelerations`.
    """
    M11, M22, m_p_L = _constant_terms(p)
    m_p_g_L = p.m_p * p.g * p.L
    L, r = p.L, p.r
    reaction = options.body_reaction_torque

    def f(theta, thetadot, u, force):
        s = sin(theta)
        c = cos(theta)
        M12 = m_p_L * c
        delta = M11 * M22 - M12 * M12
        b1 = 2.0 * u / r + m_p_L * s * thetadot * thetadot + force
        b2 = m_p_g_L * s + force * L * c
        if reaction:
            b2 = b2 - 2.0 * u
        return (M22 * b1 - M12 * b2) / delta, (-M12 * b1 + M11 * b2) / delta

    return f


def accelerations(
    theta,
    thetadot,
    u,
    force,
    p: Parameters,
    options: ModelOptions = ModelOptions(),
    sin: Callable = math.sin,
    cos: Callable = math.cos,
):
    """Longitudinal and pitch accelerations ``(yddot, thetaddot)``, Eq. 31.

    Parameters
    ----------
    theta, thetadot : float, ndarray or CasADi symbol
        Pitch angle (rad) and pitch rate (rad/s).
    u : same kind
        Single-wheel torque (N m); total longitudinal force ``2u/r``.
    force : same kind
        Horizontal disturbance force at the centre of mass (N), positive along ``+y``.
    p : Parameters
    options : ModelOptions
    sin, cos : callables
        ``math``, ``numpy`` or ``casadi`` functions.

    Notes
    -----
    Solves ``M(q) [yddot, thetaddot]^T = [b1, b2]^T`` with Cramer's rule, Eqs. 30-31::

        b1 = 2u/r + m_p L sin(theta) thetadot^2 + F
        b2 = m_p g L sin(theta) + F L cos(theta) [- 2u if body_reaction_torque]

    Written once, in :func:`accelerations_function`.
    """
    return accelerations_function(p, options, sin, cos)(theta, thetadot, u, force)


def dynamics(
    x,
    u: float,
    p: Parameters,
    force: float = 0.0,
    options: ModelOptions = ModelOptions(),
) -> np.ndarray:
    """``f(x, u)`` of Eq. 33 for one state (NumPy array of 4 floats)."""
    yddot, thetaddot = accelerations(x[1], x[3], u, force, p, options)
    return np.array([x[2], x[3], yddot, thetaddot])


def dynamics_vectorised(X: np.ndarray, U, p: Parameters, force=0.0, options: ModelOptions = ModelOptions()):
    """``f`` evaluated on many states at once; ``X`` has shape ``(..., 4)``."""
    X = np.asarray(X, dtype=float)
    yddot, thetaddot = accelerations(X[..., 1], X[..., 3], np.asarray(U, float), force, p, options, np.sin, np.cos)
    return np.stack([X[..., 2], X[..., 3], yddot, thetaddot], axis=-1)


def casadi_dynamics(p: Parameters, options: ModelOptions = ModelOptions(), with_force: bool = False):
    """CasADi ``Function`` ``f(x, u[, F]) -> xdot`` built from the same :func:`accelerations`.

    Returns an SX-based function so it can be expanded and code-generated.
    """
    import casadi as ca

    x = ca.SX.sym("x", 4)
    u = ca.SX.sym("u")
    F = ca.SX.sym("F") if with_force else 0.0
    yddot, thetaddot = accelerations(x[1], x[3], u, F, p, options, ca.sin, ca.cos)
    xdot = ca.vertcat(x[2], x[3], yddot, thetaddot)
    if with_force:
        return ca.Function("f", [x, u, F], [xdot], ["x", "u", "F"], ["xdot"])
    return ca.Function("f", [x, u], [xdot], ["x", "u"], ["xdot"])


def parameter_vector(p: Parameters) -> list[float]:
    """The fields of ``p`` in declaration order: the third argument of
    :func:`casadi_parametric_dynamics`."""
    return [float(getattr(p, f.name)) for f in fields(Parameters)]


class _SymbolicParameters:
    """Parameters whose fields are CasADi symbols; ``m_p`` is :class:`Parameters`' own property
    (Eq. 1), evaluated on the symbols, not a second copy of the formula."""

    m_p = Parameters.m_p

    def __init__(self, values: dict):
        self.__dict__.update(values)


def casadi_parametric_dynamics(options: ModelOptions = ModelOptions()):
    """CasADi ``Function`` ``f(x, u, theta) -> xdot`` with the model parameters as its third
    input (``theta`` = :func:`parameter_vector`), built from the same :func:`accelerations`.

    What :func:`casadi_dynamics` gives for one :class:`Parameters`, for all of them at once: the
    NMPC's NLP takes ``theta`` as a parameter, so one solver serves every mass, length and wheel
    of a study (its structure depends on ``options`` only)."""
    import casadi as ca

    names = [f.name for f in fields(Parameters)]
    x = ca.SX.sym("x", 4)
    u = ca.SX.sym("u")
    theta = ca.SX.sym("theta", len(names))
    p = _SymbolicParameters({n: theta[i] for i, n in enumerate(names)})
    yddot, thetaddot = accelerations(x[1], x[3], u, 0.0, p, options, ca.sin, ca.cos)
    return ca.Function("f", [x, u, theta], [ca.vertcat(x[2], x[3], yddot, thetaddot)], ["x", "u", "theta"], ["xdot"])


def linearise(p: Parameters, options: ModelOptions = ModelOptions()) -> tuple[np.ndarray, np.ndarray]:
    """Analytic Jacobians ``(A, B)`` of Eq. 33 at the upright equilibrium ``x = 0, u = 0``.

    At ``theta = 0``: ``M12 = m_p L``, ``Delta = M11 M22 - (m_p L)^2``, and with
    ``b1 = 2u/r`` (the ``thetadot^2`` term is second order), ``b2 = m_p g L theta
    [- 2u]``::

        d yddot / d theta     = -M12 m_p g L / Delta
        d thetaddot / d theta =  M11 m_p g L / Delta
        d yddot / d u         = ( M22 2/r [+ M12 2]) / Delta
        d thetaddot / d u     = (-M12 2/r [- M11 2]) / Delta
    """
    M11, M12, M22 = mass_matrix(0.0, p)
    delta = M11 * M22 - M12 * M12
    mgl = p.m_p * p.g * p.L
    A = np.zeros((4, 4))
    A[0, 2] = 1.0
    A[1, 3] = 1.0
    A[2, 1] = -M12 * mgl / delta
    A[3, 1] = M11 * mgl / delta
    b1u = 2.0 / p.r
    b2u = -2.0 if options.body_reaction_torque else 0.0
    B = np.zeros((4, 1))
    B[2, 0] = (M22 * b1u - M12 * b2u) / delta
    B[3, 0] = (-M12 * b1u + M11 * b2u) / delta
    return A, B


def centre_of_mass(x, p: Parameters):
    """Position ``(horizontal, vertical)`` of the upper-body centre of mass relative to the
    ground point below the initial axle position; the axle is at height ``r``."""
    return x[0] + p.L * np.sin(x[1]), p.r + p.L * np.cos(x[1])
