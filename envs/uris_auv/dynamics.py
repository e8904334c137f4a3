"""Dynamics of the two-DOF URIS model (paper Sec. 3.1-3.3, eq. (10)-(11)).

Everything the simulator computes per sample lives here, written *once* as plain
functions in ``math`` and arithmetic only (tuples out, no numpy, no objects, no
keyword-only arguments, no globals other than module-level float constants, no
``if`` on the data, and no calls between them -- each kernel is self-contained, which is
why ``rk4_step`` and ``observe`` spell out eq. (10)-(11) and the angle wrap inline).
That restriction is deliberate, and it buys three users of one source:

* the Gymnasium env calls them on Python floats (``math.cos`` on a float is several
  times faster than ``np.cos``);
* the fused multi-run engine wraps the very same code objects with ``numba.njit``, ``math`` bound to
  branch-free ``sin``/``cos``/``atan2`` of its own (:func:`rebound`) so that the compiler can vectorise
  them across runs;
* the vector env (:mod:`uris_auv.vector`) calls :func:`rk4_step_array` and
  :func:`observe_array`, which are *the same code objects* run with ``math`` bound to a
  NumPy namespace (``np.cos``, ``np.sin``, ``np.sqrt``, ``np.arctan2``, ``np.floor``) and
  ``max`` to ``np.maximum`` (:func:`as_array_function`), so they take arrays of N
  vehicles.  That works because the kernels are branch-free: the angle wrap is
  arithmetic on comparisons (``w - 2 pi [w >= pi] + 2 pi [w < -pi]``) and the reward
  ``[d < 1] - 1``, so :func:`reward` and :func:`accelerations` take arrays as they are
  (and :func:`wrap_angle_array` is :func:`wrap_angle` on arrays).

So the Gymnasium env, the vector env and the fused engine integrate exactly the same ODE
with exactly the same step; ``tests/test_vector_env.py`` checks the array versions
against the scalar ones element by element.

State: ``(x, y, psi, v_x, v_psi)`` -- planar position, heading, surge velocity and
yaw rate.  Control: normalised thrust ``(tau_x, tau_psi)`` held constant over one
sample of ``SAMPLE_TIME`` seconds.
"""

from __future__ import annotations

import dataclasses
import math
import types
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, TypeVar

import numpy as np

#: Sample time of the simulator in seconds (Sec. 3.1: "The sample time is set to 0.1 seconds").
SAMPLE_TIME: float = 0.1
#: Radius of the target circle (Sec. 3.1: "a circle of 1 unit radius").
TARGET_RADIUS: float = 1.0
#: Start positions are drawn from [-ARENA_HALF_WIDTH, ARENA_HALF_WIDTH]^2 (Sec. 3.1).
#: The world itself is unbounded ("a plane region without boundaries").
ARENA_HALF_WIDTH: float = 20.0
#: Reset period of 50 simulated seconds = 500 samples (Sec. 3.1).
EPISODE_STEPS: int = 500

#: Discrete actions (Sec. 3.1): unit normalised thrust ``(tau_x, tau_psi)`` held one sample.
#: 0 = +surge force, 1 = -surge force, 2 = +yaw torque, 3 = -yaw torque.
DISCRETE_THRUSTS: tuple[tuple[float, float], ...] = (
    (1.0, 0.0),
    (-1.0, 0.0),
    (0.0, 1.0),
    (0.0, -1.0),
)

#: The other reading of Sec. 3.1/3.3 ("the vehicle's thrust combinations"): every action applies a surge and a
#: yaw force together.  0 = (+tau_x, +tau_psi), 1 = (+tau_x, -tau_psi), 2 = (-tau_x, +tau_psi), 3 = (-tau_x, -tau_psi).
COMBINED_THRUSTS: tuple[tuple[float, float], ...] = (
    (1.0, 1.0),
    (1.0, -1.0),
    (-1.0, 1.0),
    (-1.0, -1.0),
)
#: The action sets of the env kwarg ``actions``: ``"single"`` (one force per action, the default) or
#: ``"combined"`` (both forces per action).
ACTION_SETS: dict[str, tuple[tuple[float, float], ...]] = {"single": DISCRETE_THRUSTS, "combined": COMBINED_THRUSTS}


def action_thrusts(actions: str) -> tuple[tuple[float, float], ...]:
    """The ``(tau_x, tau_psi)`` of each discrete action of the action set ``actions`` (see :data:`ACTION_SETS`).

    :raises ValueError: naming the value and the allowed ones
    """
    if not isinstance(actions, str) or actions not in ACTION_SETS:
        raise ValueError(f"actions={actions!r} is not allowed: choose one of {list(ACTION_SETS)}")
    return ACTION_SETS[actions]


_TWO_PI: float = 2.0 * math.pi
#: 1 / (2 pi): the wraps multiply by it (in the fused engine's vector loops a division costs many products).
_INV_TWO_PI: float = 1.0 / _TWO_PI
_PI: float = math.pi
#: Distance below which the bearing rate e_dot is computed with this floor instead of d.
MIN_DISTANCE: float = 1e-9


@dataclass(frozen=True)
class URISCoefficients:
    """Coefficients of the uncoupled surge / yaw model, eq. (10)-(11).

    ``dv_x   = alpha_x   v_x   + beta_x   v_x  |v_x|   + gamma_x   tau_x   + delta_x``
    ``dv_psi = alpha_psi v_psi + beta_psi v_psi|v_psi| + gamma_psi tau_psi + delta_psi``

    ``alpha`` is linear damping, ``beta`` quadratic damping, ``gamma`` the inverse-mass
    (thrust gain) and ``delta`` a bias (Sec. 3.2).

    **These defaults are ASSUMED values.**  The identified values of the paper's Table 2
    (from Ridao et al., 2004) are lost from the available text.  The defaults were chosen
    so that (i) the terminal surge speed under unit thrust is exactly 3 units/s (the root
    of ``-0.2 v^2 - 0.4 v + 3 = 0``), which lets a vehicle cover the ~28-unit start
    distances of the paper's fixed protocol in roughly 10-15 s of the 50-s episode, and
    (ii) a good hand-written pursuit controller scores about -100 per episode, the optimum
    the paper reports (Sec. 4).  Pass identified coefficients if you have them, e.g.
    ``gym.make("URIS/TargetFollowing-v0", coefficients=URISCoefficients(...))`` or
    individual overrides such as ``gamma_x=2.5``.
    """

    alpha_x: float = -0.4
    beta_x: float = -0.2
    gamma_x: float = 3.0
    delta_x: float = 0.0
    alpha_psi: float = -1.0
    beta_psi: float = -0.5
    gamma_psi: float = 2.6
    delta_psi: float = 0.0

    def __post_init__(self) -> None:
        for field in dataclasses.fields(self):
            value = getattr(self, field.name)
            try:
                as_float = float(value)
            except (TypeError, ValueError):
                raise ValueError(f"URISCoefficients.{field.name} must be a finite number, got {value!r}") from None
            if not math.isfinite(as_float):
                raise ValueError(f"URISCoefficients.{field.name} must be finite, got {value!r}")
            object.__setattr__(self, field.name, as_float)

    @classmethod
    def field_names(cls) -> tuple[str, ...]:
        """Names of the eight coefficients, in ``as_tuple`` order."""
        return tuple(f.name for f in dataclasses.fields(cls))

    def as_tuple(self) -> tuple[float, float, float, float, float, float, float, float]:
        """``(alpha_x, beta_x, gamma_x, delta_x, alpha_psi, beta_psi, gamma_psi, delta_psi)``."""
        return (
            self.alpha_x,
            self.beta_x,
            self.gamma_x,
            self.delta_x,
            self.alpha_psi,
            self.beta_psi,
            self.gamma_psi,
            self.delta_psi,
        )

    def replace(self, **changes: float) -> URISCoefficients:
        """A copy with some coefficients changed (unknown names raise ``TypeError``)."""
        return dataclasses.replace(self, **changes)

    def top_speeds(self) -> tuple[float, float]:
        """Terminal ``(v_x, v_psi)`` under unit positive thrust.

        Solves ``beta v^2 + alpha v + (gamma + delta) = 0`` for the positive root (for
        ``v >= 0`` the term ``v|v|`` is ``v^2``).  Returns ``inf`` if there is no damping.
        """
        return (
            _terminal_speed(self.alpha_x, self.beta_x, self.gamma_x + self.delta_x),
            _terminal_speed(self.alpha_psi, self.beta_psi, self.gamma_psi + self.delta_psi),
        )


def _terminal_speed(alpha: float, beta: float, force: float) -> float:
    """Positive root of ``beta v^2 + alpha v + force = 0`` (damped terminal speed)."""
    if beta == 0.0:
        return -force / alpha if alpha < 0.0 else math.inf
    disc = alpha * alpha - 4.0 * beta * force
    if disc < 0.0:
        return math.inf
    return (-alpha - math.sqrt(disc)) / (2.0 * beta)


# --------------------------------------------------------------------------------------
# Plain-float kernels (numba.njit-compatible; see module docstring).
# --------------------------------------------------------------------------------------


def accelerations(
    vx: float,
    vpsi: float,
    tau_x: float,
    tau_psi: float,
    ax: float,
    bx: float,
    gx: float,
    dx: float,
    ap: float,
    bp: float,
    gp: float,
    dp: float,
) -> tuple[float, float]:
    """Surge and yaw accelerations, eq. (10) and eq. (11)."""
    dvx = ax * vx + bx * vx * abs(vx) + gx * tau_x + dx  # eq. (10)
    dvpsi = ap * vpsi + bp * vpsi * abs(vpsi) + gp * tau_psi + dp  # eq. (11)
    return dvx, dvpsi


def wrap_angle(a: float) -> float:
    """Wrap an angle to ``[-pi, pi)`` (branch-free; :func:`wrap_angle_array` is the array version)."""
    # w = a - 2 pi k, k = floor((a + pi) / 2 pi): exact (k = 0) when a is already in [-pi, pi), and no
    # libm call (a float ``%`` is an fmod: 10% of a fused-engine step), nor a division (a product with
    # 1 / (2 pi)).  Near the edges the rounded quotient may give w = +pi or just below -pi; the two
    # comparisons map those back inside.
    w = a - _TWO_PI * math.floor((a + _PI) * _INV_TWO_PI)
    return w - _TWO_PI * (w >= _PI) + _TWO_PI * (w < -_PI)


def rk4_step(
    x: float,
    y: float,
    psi: float,
    vx: float,
    vpsi: float,
    tau_x: float,
    tau_psi: float,
    dt: float,
    ax: float,
    bx: float,
    gx: float,
    dx: float,
    ap: float,
    bp: float,
    gp: float,
    dp: float,
) -> tuple[float, float, float, float, float]:
    """One classical 4th-order Runge-Kutta step of the 5-state ODE, thrust held over ``dt``.

    ``x' = v_x cos psi``, ``y' = v_x sin psi``, ``psi' = v_psi``,
    ``v_x' = eq. (10)``, ``v_psi' = eq. (11)``.  The heading is wrapped to ``[-pi, pi)``
    after the step.  Returns ``(x, y, psi, v_x, v_psi)``.
    """
    # The right-hand side is written out inline (no calls to other Python functions) so
    # that ``numba.njit(rk4_step)`` compiles on its own; the accelerations are exactly
    # ``accelerations(...)``, i.e. eq. (10)-(11), evaluated at each stage.
    h = 0.5 * dt
    # the thrust terms gamma tau of eq. (10)-(11): the control is held over the sample, so they are the
    # same at every stage (computed once; the sums below add them in the same order as written out)
    fx = gx * tau_x
    fp = gp * tau_psi
    # k1: start of the sample
    k1x = vx * math.cos(psi)
    k1y = vx * math.sin(psi)
    k1p = vpsi
    k1vx = ax * vx + bx * vx * abs(vx) + fx + dx  # eq. (10)
    k1vp = ap * vpsi + bp * vpsi * abs(vpsi) + fp + dp  # eq. (11)
    # k2: midpoint, using k1
    psi2 = psi + h * k1p
    vx2 = vx + h * k1vx
    vp2 = vpsi + h * k1vp
    k2x = vx2 * math.cos(psi2)
    k2y = vx2 * math.sin(psi2)
    k2p = vp2
    k2vx = ax * vx2 + bx * vx2 * abs(vx2) + fx + dx
    k2vp = ap * vp2 + bp * vp2 * abs(vp2) + fp + dp
    # k3: midpoint, using k2
    psi3 = psi + h * k2p
    vx3 = vx + h * k2vx
    vp3 = vpsi + h * k2vp
    k3x = vx3 * math.cos(psi3)
    k3y = vx3 * math.sin(psi3)
    k3p = vp3
    k3vx = ax * vx3 + bx * vx3 * abs(vx3) + fx + dx
    k3vp = ap * vp3 + bp * vp3 * abs(vp3) + fp + dp
    # k4: end of the sample, using k3
    psi4 = psi + dt * k3p
    vx4 = vx + dt * k3vx
    vp4 = vpsi + dt * k3vp
    k4x = vx4 * math.cos(psi4)
    k4y = vx4 * math.sin(psi4)
    k4p = vp4
    k4vx = ax * vx4 + bx * vx4 * abs(vx4) + fx + dx
    k4vp = ap * vp4 + bp * vp4 * abs(vp4) + fp + dp

    s = dt / 6.0
    x_new = x + s * (k1x + 2.0 * k2x + 2.0 * k3x + k4x)
    y_new = y + s * (k1y + 2.0 * k2y + 2.0 * k3y + k4y)
    psi_new = psi + s * (k1p + 2.0 * k2p + 2.0 * k3p + k4p)
    vx_new = vx + s * (k1vx + 2.0 * k2vx + 2.0 * k3vx + k4vx)
    vp_new = vpsi + s * (k1vp + 2.0 * k2vp + 2.0 * k3vp + k4vp)
    # wrap psi to [-pi, pi) -- same arithmetic as wrap_angle(), inlined
    psi_new = psi_new - _TWO_PI * math.floor((psi_new + _PI) * _INV_TWO_PI)
    psi_new = psi_new - _TWO_PI * (psi_new >= _PI) + _TWO_PI * (psi_new < -_PI)
    return x_new, y_new, psi_new, vx_new, vp_new


def observe(
    x: float, y: float, psi: float, vx: float, vpsi: float, tx: float, ty: float
) -> tuple[float, float, float, float]:
    """The controller's four inputs (Sec. 3.3): ``(d, e, d_dot, e_dot)``.

    * ``d`` -- distance from the vehicle to the target;
    * ``e = wrap(atan2(ty - y, tx - x) - psi)`` -- heading error in ``[-pi, pi)``;
    * ``d_dot = -v_x cos e`` and ``e_dot = v_x sin e / d - v_psi`` -- their analytic time
      derivatives from the state (a stationary target).  For ``d`` below ``MIN_DISTANCE``
      the bearing rate uses ``MIN_DISTANCE`` instead of ``d`` to stay finite.
    """
    ddx = tx - x
    ddy = ty - y
    d = math.sqrt(ddx * ddx + ddy * ddy)
    # e = wrap_angle(atan2 - psi), inlined so that numba.njit(observe) compiles on its own
    e = math.atan2(ddy, ddx) - psi
    e = e - _TWO_PI * math.floor((e + _PI) * _INV_TWO_PI)
    e = e - _TWO_PI * (e >= _PI) + _TWO_PI * (e < -_PI)
    d_dot = -vx * math.cos(e)
    e_dot = vx * math.sin(e) / max(d, MIN_DISTANCE) - vpsi
    return d, e, d_dot, e_dot


#: A distance, or an array of them (:func:`reward` takes either).
_Distance = TypeVar("_Distance", float, np.ndarray)


def reward(d: _Distance) -> _Distance:
    """``r(i_{t+1})`` (Sec. 3.1): 0 inside the target circle, -1 elsewhere.

    Computed on the distance *after* the step.  Written as ``[d < 1] - 1`` (a bool minus a
    float is a float), so it also takes an array of distances.
    """
    return (d < TARGET_RADIUS) - 1.0


# --------------------------------------------------------------------------------------
# The same kernels on NumPy arrays (one element per vehicle), for the vector env.
# --------------------------------------------------------------------------------------

#: What ``math`` means inside an array kernel: the NumPy ufuncs of the ``math`` functions the
#: kernels call.  Every ``math.<name>`` a kernel uses must be here (an omission is an AttributeError).
NUMPY_MATH = types.SimpleNamespace(cos=np.cos, sin=np.sin, sqrt=np.sqrt, atan2=np.arctan2, floor=np.floor, pi=math.pi)


def rebound(kernel: Callable[..., Any], suffix: str, **names: Any) -> Callable[..., Any]:
    """The kernel's own code object with some of its global names bound to other objects.

    Nothing is rewritten or copied: the result executes the very bytecode of ``kernel`` (so one source
    serves every user), only the global names in ``names`` (``math``, ``max``) resolve to the objects
    given.  Its ``__qualname__`` is ``kernel``'s with ``_<suffix>`` appended, so that numba's cache tells
    the versions apart.  Module-level constants (``_PI``, ``MIN_DISTANCE``, ...) are read when this is
    called, i.e. at import.  :func:`as_array_function` is one use; the fused engine of ``sb3-olpomdp``
    binds ``math`` to branch-free ``sin``/``cos``/``atan2`` that LLVM vectorises across runs.
    """
    unknown = sorted(set(names) - set(kernel.__code__.co_names))
    if unknown:
        raise ValueError(
            f"{kernel.__name__} uses no global named {', '.join(unknown)}; it uses {kernel.__code__.co_names}"
        )
    namespace = dict(kernel.__globals__)
    namespace.update(names)
    function = types.FunctionType(kernel.__code__, namespace, kernel.__name__, kernel.__defaults__, kernel.__closure__)
    function.__qualname__ = f"{kernel.__qualname__}_{suffix}"
    function.__doc__ = kernel.__doc__
    function.__module__ = kernel.__module__
    return function


def as_array_function(kernel: Callable[..., Any]) -> Callable[..., Any]:
    """The kernel's own code object run with ``math`` -> :data:`NUMPY_MATH` and ``max`` -> ``np.maximum``.

    See :func:`rebound`.  Arguments may then be NumPy arrays of any common shape (mixed with floats);
    the results are arrays.  For floats it gives what ``kernel`` gives, as NumPy scalars.
    """
    names = {"math": NUMPY_MATH, "max": np.maximum}
    array_kernel = rebound(kernel, "array", **{k: v for k, v in names.items() if k in kernel.__code__.co_names})
    array_kernel.__doc__ = f"Array version of :func:`{kernel.__name__}` (see :func:`as_array_function`)."
    return array_kernel


#: :func:`rk4_step` on arrays of vehicles: one RK4 step of eq. (10)-(11) + kinematics for all of them.
rk4_step_array = as_array_function(rk4_step)
#: :func:`observe` on arrays of vehicles: the four network inputs of Sec. 3.3.
observe_array = as_array_function(observe)
#: :func:`wrap_angle` on arrays.
wrap_angle_array = as_array_function(wrap_angle)
