"""Numba kernels of the fused multi-run OLPOMDP engine (Table 1, eq. 2-7, on the URIS task).

One learner is one row of every array: its flat parameter vector ``theta`` (float32, laid out like
:meth:`sb3_olpomdp.policies.OLPOMDPPolicy.flatten_parameters`: per layer the weight matrix row-major
``(n_out, n_in)`` then the bias), its eligibility trace ``z`` (float32), the vehicle state
``(x, y, psi, v_x, v_psi)`` and the target (float64), the position in the current episode and a
SplitMix64 generator state.  :func:`train_runs` advances R learners in parallel (``prange`` over runs);
each learner is an independent scalar loop, so the only shared data are read-only.

The dynamics are *not* copied: ``uris_auv.dynamics.rk4_step``, ``observe`` and ``reward`` -- the very
functions the Gymnasium env calls -- are compiled here with ``numba.njit``.

Per environment step the kernels compute, for every run (one iteration of Table 1, lines 4-8):

* line 4 -- ``y_t = float32(observe(state_t))`` (Sec. 3.3: d, e, d_dot, e_dot);
* line 5 -- the forward pass of Fig. 1 (tanh hidden layers, eq. 12; linear output layer), the soft-max
  of eq. (3), and ``u_t`` drawn by inverting the CDF with one float32 uniform -- exactly
  :func:`sb3_olpomdp.score_function.sample_categorical`;
* line 6 -- one RK4 step of eq. (10)-(11) and ``r(i_{t+1}) = reward(d_{t+1})``;
* line 7 / eq. (2), (4)-(6) -- the soft-max error ``e_j = d_j - Pr_j`` (eq. 4) as the output local
  gradient (eq. 5, linear outputs), back-propagated with ``delta_h = (1 - h^2) sum_k delta_k w_kj``
  (eq. 6); every weight's score is ``delta_j * y`` and ``z <- beta z + score``;
* line 8 / eq. (7) -- ``theta <- theta + alpha (r z)``.

Layout: :func:`train_blocks` (what the engine uses) cuts the runs into blocks of up to 16, one block per
``prange`` iteration, and advances a block in lock-step with a structure-of-arrays layout (parameters and
traces ``(K, B)``, one lane per run): every loop over lanes is independent, so LLVM vectorises the forward
pass, the soft-max and the update across runs, and the libm calls of the dynamics (4 ``sincos`` of the RK4
stages, ``atan2``, ``exp``) of different runs overlap in the pipeline.  Those libm calls stay scalar:
numba's SVML path needs an SVML-patched llvmlite, which the PyPI wheels are not.  :func:`train_runs` is the
one-scalar-loop-per-run layout; both give bit-identical results (pinned by a test).

The float32 operations are done in the same order as the SB3 path (``traces *= beta; traces += grad``,
``theta += alpha * (r * traces)``), so that from the same weights and the same uniforms both give the
same parameters to float32 rounding.
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numba import prange
from uris_auv import dynamics

#: The dynamics of ``uris_auv``, compiled (not copied): eq. (10)-(11) + kinematics, one RK4 step.
rk4_step = numba.njit(cache=True)(dynamics.rk4_step)
#: The four network inputs of Sec. 3.3 from the state.
observe = numba.njit(cache=True)(dynamics.observe)
#: r(i_{t+1}) of Sec. 3.1 from the distance after the step.
reward = numba.njit(cache=True)(dynamics.reward)

#: Protocol codes used by the kernels (see ``uris_auv.protocols``).
PROTOCOL_CODES: dict[str, int] = {"random": 0, "fixed": 1, "chase": 2}

_DT = dynamics.SAMPLE_TIME
_HALF = dynamics.ARENA_HALF_WIDTH
_PI = np.pi
_N_ACTIONS = len(dynamics.DISCRETE_THRUSTS)
_TAU = np.array(dynamics.DISCRETE_THRUSTS, dtype=np.float64)
#: Trace entries and soft-max numerators below this magnitude are set to 0 (see :func:`update`).
SUBNORMAL_FLUSH = np.float32(1e-30)


# ----------------------------------------------------------------------------------------------
# Per-run random numbers: SplitMix64 (Steele, Lea & Flood 2014), one 64-bit state per run.
# ----------------------------------------------------------------------------------------------
@numba.njit(cache=True)
def _next_u64(rng: np.ndarray, r: int) -> np.uint64:
    s = rng[r] + np.uint64(0x9E3779B97F4A7C15)
    rng[r] = s
    s = (s ^ (s >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)
    s = (s ^ (s >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)
    return s ^ (s >> np.uint64(31))


@numba.njit(cache=True)
def uniform_f32(rng: np.ndarray, r: int) -> np.float32:
    """A float32 uniform in [0, 1) from the top 24 bits (exactly representable)."""
    return np.float32(_next_u64(rng, r) >> np.uint64(40)) * np.float32(5.9604644775390625e-08)


@numba.njit(cache=True)
def uniform_f64(rng: np.ndarray, r: int) -> float:
    """A float64 uniform in [0, 1) from the top 53 bits."""
    return float(_next_u64(rng, r) >> np.uint64(11)) * 1.1102230246251565e-16


@numba.njit(cache=True)
def draw_start(protocol: int, rng: np.ndarray, r: int, state: np.ndarray, target: np.ndarray, first: bool) -> None:
    """Start state of an episode (``uris_auv.protocols``): random (Sec. 3.1), fixed (Sec. 4), chase (Fig. 9).

    Writes ``state[r]`` (x, y, psi, 0, 0) and ``target[r]``; a chase continuation keeps ``state[r]``.
    """
    if protocol == 2 and not first:  # chase: the robot keeps its pose and velocities
        target[r, 0] = -_HALF + 2.0 * _HALF * uniform_f64(rng, r)
        target[r, 1] = -_HALF + 2.0 * _HALF * uniform_f64(rng, r)
        return
    if protocol == 1:  # fixed: target (0, 0), robot at a corner (+-20, +-20), corner order of protocols.py
        c = int(_next_u64(rng, r) >> np.uint64(62))
        state[r, 0] = _HALF if (c == 0 or c == 3) else -_HALF
        state[r, 1] = _HALF if c < 2 else -_HALF
        target[r, 0] = 0.0
        target[r, 1] = 0.0
    else:  # random (and the first chase episode): robot and target uniform in [-20, 20]^2
        state[r, 0] = -_HALF + 2.0 * _HALF * uniform_f64(rng, r)
        state[r, 1] = -_HALF + 2.0 * _HALF * uniform_f64(rng, r)
        target[r, 0] = -_HALF + 2.0 * _HALF * uniform_f64(rng, r)
        target[r, 1] = -_HALF + 2.0 * _HALF * uniform_f64(rng, r)
    state[r, 2] = -_PI + 2.0 * _PI * uniform_f64(rng, r)  # heading uniform in [-pi, pi)
    state[r, 3] = 0.0
    state[r, 4] = 0.0


@numba.njit(cache=True)
def tanh32(a: np.float32) -> np.float32:
    """float32 ``tanh`` (eq. 12) via the float64 ``exp``: within 1 ulp of ``np.tanh`` on float32.

    libm's ``tanhf`` costs ~90 ns here, four times the rest of a hidden unit; ``(e^2x - 1)/(e^2x + 1)``
    in float64 (odd Taylor series below 1e-3, where the subtraction would cancel) is correctly rounded
    to float32 but for rare double-rounding ties.
    """
    x = float(a)
    ax = abs(x)
    if ax < 1e-3:
        x2 = x * x
        return np.float32(x * (1.0 - x2 * (1.0 / 3.0 - x2 * (2.0 / 15.0))))
    if ax > 10.0:  # tanh(10) = 1 - 4e-9 rounds to 1 in float32
        return np.float32(1.0) if x > 0 else np.float32(-1.0)
    t = math.exp(2.0 * x)
    return np.float32((t - 1.0) / (t + 1.0))


# ----------------------------------------------------------------------------------------------
# The policy: forward + soft-max + draw (Table 1 line 5), and the update (lines 7-8).
# ``layout[l] = (w_offset, b_offset, n_in, n_out)``; ``acts[l]`` holds the input of layer l.
# ----------------------------------------------------------------------------------------------
@numba.njit(cache=True)
def act(theta: np.ndarray, layout: np.ndarray, acts: np.ndarray, delta: np.ndarray, u: np.float32, greedy: bool) -> int:
    """Forward pass of Fig. 1, soft-max (eq. 3) and the action drawn with uniform ``u`` (Table 1, line 5).

    ``acts[0, :n_in]`` must hold the observation.  Leaves every layer's input in ``acts`` and the
    soft-max error of eq. (4), ``e_j = d_j - Pr_j``, in ``delta[L-1]``.  With ``greedy`` the most
    probable action is taken instead (evaluation only).
    """
    n_layers = layout.shape[0]
    last = n_layers - 1
    for layer in range(n_layers):
        w_off = layout[layer, 0]
        b_off = layout[layer, 1]
        n_in = layout[layer, 2]
        n_out = layout[layer, 3]
        for j in range(n_out):
            acc = np.float32(0.0)
            row = w_off + j * n_in
            for i in range(n_in):
                acc += theta[row + i] * acts[layer, i]
            acc += theta[b_off + j]
            if layer < last:
                acts[layer + 1, j] = tanh32(acc)  # hidden layers: tanh, eq. (12)
            else:
                delta[last, j] = acc  # linear output layer (Sec. 3.3): the logits o_j
    n_act = layout[last, 3]
    # soft-max, eq. (3), stabilised by the max like the SB3 path
    m = delta[last, 0]
    for j in range(1, n_act):
        m = max(m, delta[last, j])
    total = np.float32(0.0)
    for j in range(n_act):
        e = np.exp(delta[last, j] - m)
        if e < SUBNORMAL_FLUSH:  # a probability below 1e-30 is never drawn; keep it out of the subnormals
            e = np.float32(0.0)
        delta[last, j] = e
        total += e
    # inverse CDF: count of cumsum(probs) <= u, clipped to n-1 (sample_categorical)
    a = 0
    a_greedy = 0
    best = np.float32(-1.0)
    cum = np.float32(0.0)
    for j in range(n_act):
        p = delta[last, j] / total
        delta[last, j] = -p  # eq. (4) with d_j = 0 ...
        cum += p
        if cum <= u:
            a += 1
        if p > best:
            best = p
            if greedy:
                a_greedy = j
    if greedy:
        a = a_greedy
    a = min(a, n_act - 1)
    delta[last, a] += np.float32(1.0)  # ... and d_j = 1 for the chosen action
    return a


@numba.njit(cache=True)
def update(
    theta: np.ndarray,
    z: np.ndarray,
    layout: np.ndarray,
    acts: np.ndarray,
    delta: np.ndarray,
    r: np.float32,
    alpha: np.float32,
    beta: np.float32,
) -> None:
    """Table 1 lines 7-8: back-propagate the local gradients (eq. 5-6), ``z <- beta z + delta y`` (eq. 2),
    ``theta <- theta + alpha (r z)`` (eq. 7).  Layers go output to input; the hidden local gradient of
    eq. (6) is computed with the weights *before* this step's update, as the score is taken at theta_t.

    A trace entry whose score stays 0 (a saturated tanh unit, a soft-max probability of 0) decays as
    ``beta^t`` into float32's subnormal range (below 1.2e-38, after ~9e4 steps at beta = 0.999) and then
    sticks there, because ``beta * z`` rounds back to the same subnormal.  Arithmetic on subnormals costs
    ~100 cycles on x86, which made long runs 5x slower than short ones.  Entries below
    :data:`SUBNORMAL_FLUSH` (1e-30) are therefore set to 0: their contribution ``alpha r z`` to theta is
    below 1e-30 alpha, under float32 resolution of any parameter larger than ~1e-23.
    """
    n_layers = layout.shape[0]
    for layer in range(n_layers - 1, -1, -1):
        w_off = layout[layer, 0]
        b_off = layout[layer, 1]
        n_in = layout[layer, 2]
        n_out = layout[layer, 3]
        if layer > 0:  # eq. (6): delta_i = phi'(o_i) sum_j delta_j w_ji, with tanh' = 1 - h^2
            for i in range(n_in):
                acc = np.float32(0.0)
                for j in range(n_out):
                    acc += delta[layer, j] * theta[w_off + j * n_in + i]
                h = acts[layer, i]
                delta[layer - 1, i] = (np.float32(1.0) - h * h) * acc
        for j in range(n_out):
            dj = delta[layer, j]
            row = w_off + j * n_in
            for i in range(n_in):
                k = row + i
                zk = z[k] * beta + dj * acts[layer, i]  # eq. (2): z <- beta z + delta_j y_i
                if abs(zk) < SUBNORMAL_FLUSH:
                    zk = np.float32(0.0)
                z[k] = zk
                theta[k] += (r * zk) * alpha  # eq. (7)
            k = b_off + j
            zk = z[k] * beta + dj
            if abs(zk) < SUBNORMAL_FLUSH:
                zk = np.float32(0.0)
            z[k] = zk
            theta[k] += (r * zk) * alpha


@numba.njit(cache=True)
def env_step(state: np.ndarray, target: np.ndarray, r: int, a: int, coef: np.ndarray) -> float:
    """Apply action ``a`` for one sample (RK4 of eq. 10-11) to ``state[r]``; return the distance after it.

    The distance is ``observe``'s ``d`` (same formula), needed for ``r(i_{t+1})`` before the next
    observation overwrites the layer-0 input that the update still uses.
    """
    x, y, psi, vx, vpsi = rk4_step(
        state[r, 0], state[r, 1], state[r, 2], state[r, 3], state[r, 4],
        _TAU[a, 0], _TAU[a, 1], _DT,
        coef[0], coef[1], coef[2], coef[3], coef[4], coef[5], coef[6], coef[7],
    )  # fmt: skip
    state[r, 0] = x
    state[r, 1] = y
    state[r, 2] = psi
    state[r, 3] = vx
    state[r, 4] = vpsi
    dx = target[r, 0] - x
    dy = target[r, 1] - y
    return np.sqrt(dx * dx + dy * dy)


@numba.njit(cache=True)
def load_obs(state: np.ndarray, target: np.ndarray, r: int, acts: np.ndarray) -> None:
    """Table 1 line 4: ``y_t = float32(observe(state))`` into ``acts[0]``."""
    d, e, d_dot, e_dot = observe(
        state[r, 0], state[r, 1], state[r, 2], state[r, 3], state[r, 4], target[r, 0], target[r, 1]
    )
    acts[0, 0] = np.float32(d)
    acts[0, 1] = np.float32(e)
    acts[0, 2] = np.float32(d_dot)
    acts[0, 3] = np.float32(e_dot)


# ----------------------------------------------------------------------------------------------
# Entry points
# ----------------------------------------------------------------------------------------------
@numba.njit(cache=True)
def run_learner(
    th: np.ndarray,
    zr: np.ndarray,
    st: np.ndarray,
    tg: np.ndarray,
    gen: np.ndarray,
    counters: np.ndarray,
    ret_acc: np.ndarray,
    layout: np.ndarray,
    width: int,
    coef: np.ndarray,
    a32: np.float32,
    b32: np.float32,
    protocol: int,
    episode_steps: int,
    n_steps: int,
    returns_row: np.ndarray,
) -> None:
    """``n_steps`` steps of Table 1 for one learner (serial); the body of :func:`train_runs`.

    :param th: (P,) float32 parameters; ``zr``: (P,) float32 trace (updated in place)
    :param st: (1, 5) state; ``tg``: (1, 2) target; ``gen``: (1,) generator state
    :param counters: int64 ``[steps in the episode, started (0/1), episodes finished]``
    :param ret_acc: (1,) float64 return of the current episode so far
    :param returns_row: (E,) float32 returns of the finished episodes (by ``counters[2]``, up to E)
    """
    n_layers = layout.shape[0]
    acts = np.zeros((n_layers + 1, width), dtype=np.float32)
    delta = np.zeros((n_layers, width), dtype=np.float32)
    cap = returns_row.shape[0]
    # the env state lives in registers during the loop (written back at episode starts and at the end)
    x, y, psi, vx, vpsi = st[0, 0], st[0, 1], st[0, 2], st[0, 3], st[0, 4]
    tx, ty = tg[0, 0], tg[0, 1]
    es = counters[0]
    ret = ret_acc[0]
    for _ in range(n_steps):
        if es == 0:
            st[0, 0], st[0, 1], st[0, 2], st[0, 3], st[0, 4] = x, y, psi, vx, vpsi
            draw_start(protocol, gen, 0, st, tg, counters[1] == 0)
            counters[1] = 1
            x, y, psi, vx, vpsi = st[0, 0], st[0, 1], st[0, 2], st[0, 3], st[0, 4]
            tx, ty = tg[0, 0], tg[0, 1]
            ret = 0.0
        # line 4: y_t
        d, e, d_dot, e_dot = observe(x, y, psi, vx, vpsi, tx, ty)
        acts[0, 0] = np.float32(d)
        acts[0, 1] = np.float32(e)
        acts[0, 2] = np.float32(d_dot)
        acts[0, 3] = np.float32(e_dot)
        # line 5: u_t ~ mu(theta, y_t)
        a = act(th, layout, acts, delta, uniform_f32(gen, 0), False)
        # line 6: one RK4 sample of eq. (10)-(11); r(i_{t+1}) from the distance after it
        x, y, psi, vx, vpsi = rk4_step(
            x, y, psi, vx, vpsi, _TAU[a, 0], _TAU[a, 1], _DT,
            coef[0], coef[1], coef[2], coef[3], coef[4], coef[5], coef[6], coef[7],
        )  # fmt: skip
        ddx = tx - x
        ddy = ty - y
        rew = reward(np.sqrt(ddx * ddx + ddy * ddy))
        # lines 7-8
        update(th, zr, layout, acts, delta, np.float32(rew), a32, b32)
        ret += rew
        es += 1
        if es >= episode_steps:
            es = 0
            if counters[2] < cap:
                returns_row[counters[2]] = ret
            counters[2] += 1
    st[0, 0], st[0, 1], st[0, 2], st[0, 3], st[0, 4] = x, y, psi, vx, vpsi
    counters[0] = es
    ret_acc[0] = ret


@numba.njit(parallel=True, cache=True)
def train_runs(
    theta: np.ndarray,
    z: np.ndarray,
    state: np.ndarray,
    target: np.ndarray,
    ep_step: np.ndarray,
    ep_return: np.ndarray,
    started: np.ndarray,
    rng: np.ndarray,
    layout: np.ndarray,
    width: int,
    coef: np.ndarray,
    alpha: float,
    beta: float,
    protocol: int,
    episode_steps: int,
    n_steps: int,
    returns_out: np.ndarray,
    n_done: np.ndarray,
) -> None:
    """Advance every run by ``n_steps`` steps of Table 1, in parallel over runs (all arrays updated in place).

    :param theta: (R, P) float32 parameters
    :param z: (R, P) float32 eligibility traces
    :param state: (R, 5) float64 vehicle states; ``target``: (R, 2) float64
    :param ep_step: (R,) int64 steps taken in the current episode (0: draw a start first)
    :param ep_return: (R,) float64 return of the current episode so far
    :param started: (R,) bool, False until the first episode started (chase places the robot then)
    :param rng: (R,) uint64 SplitMix64 states
    :param layout: (L, 4) int64 ``(w_offset, b_offset, n_in, n_out)`` per layer
    :param width: the widest layer (scratch size)
    :param coef: (8,) float64 ``URISCoefficients.as_tuple()``
    :param alpha: step size of Table 1 line 8; ``beta``: trace discount of line 7
    :param protocol: code from :data:`PROTOCOL_CODES`
    :param episode_steps: reset period (500 steps = 50 s, Sec. 3.1)
    :param n_steps: steps to take per run
    :param returns_out: (R, E) float32; each finished episode's return goes to ``returns_out[r, n_done[r]]``
        (ignored once ``n_done[r] == E``)
    :param n_done: (R,) int64 episodes finished so far into ``returns_out``
    """
    a32 = np.float32(alpha)
    b32 = np.float32(beta)
    for r in prange(theta.shape[0]):
        # private copies of the run's rows: no false sharing of cache lines between threads
        th = theta[r].copy()
        zr = z[r].copy()
        st = state[r : r + 1].copy()
        tg = target[r : r + 1].copy()
        gen = rng[r : r + 1].copy()
        counters = np.array([ep_step[r], 1 if started[r] else 0, n_done[r]], dtype=np.int64)
        ret_acc = ep_return[r : r + 1].copy()
        row = returns_out[r]
        run_learner(th, zr, st, tg, gen, counters, ret_acc, layout, width, coef, a32, b32, protocol,
                    episode_steps, n_steps, row)  # fmt: skip
        theta[r] = th
        z[r] = zr
        state[r] = st[0]
        target[r] = tg[0]
        rng[r] = gen[0]
        ep_step[r] = counters[0]
        started[r] = counters[1] == 1
        n_done[r] = counters[2]
        ep_return[r] = ret_acc[0]


@numba.njit(cache=True)
def replay(
    theta: np.ndarray,
    z: np.ndarray,
    layout: np.ndarray,
    width: int,
    coef: np.ndarray,
    alpha: float,
    beta: float,
    starts: np.ndarray,
    uniforms: np.ndarray,
    episode_steps: int,
    states_out: np.ndarray,
    actions_out: np.ndarray,
    rewards_out: np.ndarray,
) -> None:
    """The same per-step math as :func:`train_runs` for one learner, driven by given draws (for tests).

    :param theta: (P,) float32 initial parameters, updated in place; ``z``: (P,) float32 traces
    :param starts: (n_episodes, 7) float64 episode start states ``(x, y, psi, v_x, v_psi, tx, ty)``
    :param uniforms: (k,) float32 action uniforms, one per step
    :param states_out: (k, 5) float64 state after each step; ``actions_out``: (k,) int64;
        ``rewards_out``: (k,) float64
    """
    n_layers = layout.shape[0]
    acts = np.zeros((n_layers + 1, width), dtype=np.float32)
    delta = np.zeros((n_layers, width), dtype=np.float32)
    state = np.zeros((1, 5))
    target = np.zeros((1, 2))
    a32 = np.float32(alpha)
    b32 = np.float32(beta)
    for t in range(uniforms.shape[0]):
        if t % episode_steps == 0:
            ep = t // episode_steps
            for i in range(5):
                state[0, i] = starts[ep, i]
            target[0, 0] = starts[ep, 5]
            target[0, 1] = starts[ep, 6]
        load_obs(state, target, 0, acts)
        a = act(theta, layout, acts, delta, uniforms[t], False)
        d = env_step(state, target, 0, a, coef)
        rew = reward(d)
        update(theta, z, layout, acts, delta, np.float32(rew), a32, b32)
        for i in range(5):
            states_out[t, i] = state[0, i]
        actions_out[t] = a
        rewards_out[t] = rew


@numba.njit(cache=True)
def evaluate_learner(
    th: np.ndarray, gen: np.ndarray, layout: np.ndarray, width: int, coef: np.ndarray, protocol: int,
    episode_steps: int, greedy: bool, returns_row: np.ndarray,
) -> None:  # fmt: skip
    """Returns of ``len(returns_row)`` fresh episodes of fixed weights ``th`` (no learning), generator ``gen``."""
    n_layers = layout.shape[0]
    acts = np.zeros((n_layers + 1, width), dtype=np.float32)
    delta = np.zeros((n_layers, width), dtype=np.float32)
    state = np.zeros((1, 5))
    target = np.zeros((1, 2))
    for e in range(returns_row.shape[0]):
        draw_start(protocol, gen, 0, state, target, e == 0)
        total = 0.0
        for _ in range(episode_steps):
            load_obs(state, target, 0, acts)
            a = act(th, layout, acts, delta, uniform_f32(gen, 0), greedy)
            total += reward(env_step(state, target, 0, a, coef))
        returns_row[e] = total


@numba.njit(cache=True)
def evaluate_runs(
    theta: np.ndarray,
    rng: np.ndarray,
    layout: np.ndarray,
    width: int,
    coef: np.ndarray,
    protocol: int,
    episode_steps: int,
    greedy: bool,
    returns_out: np.ndarray,
) -> None:
    """Roll out fixed weights (no learning): ``returns_out[r, e]`` is run r's return in evaluation episode e.

    :param theta: (R, P) float32 parameters; ``rng``: (R,) uint64 states of the evaluation generators
    :param greedy: take the most probable action instead of sampling
    """
    for r in range(theta.shape[0]):  # serial: evaluations are short, and a parfor costs ~10 s to compile
        gen = rng[r : r + 1].copy()
        evaluate_learner(theta[r].copy(), gen, layout, width, coef, protocol, episode_steps, greedy, returns_out[r])


# ----------------------------------------------------------------------------------------------
# Lock-step blocks: B learners advanced together, laid out structure-of-arrays (lane = run).
# ----------------------------------------------------------------------------------------------
@numba.njit(cache=True)
def run_block(
    th: np.ndarray,
    zr: np.ndarray,
    st: np.ndarray,
    tg: np.ndarray,
    gen: np.ndarray,
    started: np.ndarray,
    n_done: np.ndarray,
    ret: np.ndarray,
    es0: int,
    layout: np.ndarray,
    width: int,
    coef: np.ndarray,
    a32: np.float32,
    b32: np.float32,
    protocol: int,
    episode_steps: int,
    n_steps: int,
    returns_blk: np.ndarray,
) -> int:
    """``n_steps`` steps of Table 1 for a block of B learners in lock-step; same math as :func:`run_learner`.

    The learners of a block are at the same step of their episodes (episodes all last ``episode_steps``),
    so they reset together, and every per-learner quantity is a length-B lane array; each loop over
    ``b`` is independent across lanes, which lets LLVM vectorise the forward pass and the update (the
    float32 operations of one lane are those of :func:`act` / :func:`update`, in the same order, so a
    block gives bit-identical results to B separate :func:`run_learner` calls).

    :param th: (K, B) float32 parameters, one column per learner; ``zr``: (K, B) float32 traces
    :param st: (B, 5) states; ``tg``: (B, 2) targets; ``gen``: (B,) generator states
    :param started: (B,) int64 0/1; ``n_done``: (B,) int64 episodes finished; ``ret``: (B,) float64
    :param es0: the block's step in the current episode
    :param returns_blk: (B, E) float32 returns of finished episodes
    :return: the block's step in the current episode after the call
    """
    n_b = th.shape[1]
    n_layers = layout.shape[0]
    last = n_layers - 1
    n_act = layout[last, 3]
    cap = returns_blk.shape[1]
    acts = np.zeros((n_layers + 1, width, n_b), dtype=np.float32)
    delta = np.zeros((n_layers, width, n_b), dtype=np.float32)
    acc = np.zeros(n_b, dtype=np.float32)
    mx = np.zeros(n_b, dtype=np.float32)
    total = np.zeros(n_b, dtype=np.float32)
    cum = np.zeros(n_b, dtype=np.float32)
    u = np.zeros(n_b, dtype=np.float32)
    rew = np.zeros(n_b, dtype=np.float32)
    action = np.zeros(n_b, dtype=np.int64)
    es = es0
    for _ in range(n_steps):
        if es == 0:
            for b in range(n_b):
                draw_start(protocol, gen, b, st, tg, started[b] == 0)
                started[b] = 1
                ret[b] = 0.0
        # line 4: y_t (Sec. 3.3)
        for b in range(n_b):
            d, e, d_dot, e_dot = observe(st[b, 0], st[b, 1], st[b, 2], st[b, 3], st[b, 4], tg[b, 0], tg[b, 1])
            acts[0, 0, b] = np.float32(d)
            acts[0, 1, b] = np.float32(e)
            acts[0, 2, b] = np.float32(d_dot)
            acts[0, 3, b] = np.float32(e_dot)
            u[b] = uniform_f32(gen, b)
        # line 5: forward pass of Fig. 1 (tanh hidden layers, eq. 12; linear outputs)
        for layer in range(n_layers):
            w_off = layout[layer, 0]
            b_off = layout[layer, 1]
            n_in = layout[layer, 2]
            n_out = layout[layer, 3]
            for j in range(n_out):
                row = w_off + j * n_in
                for b in range(n_b):
                    acc[b] = np.float32(0.0)
                for i in range(n_in):
                    for b in range(n_b):
                        acc[b] += th[row + i, b] * acts[layer, i, b]
                for b in range(n_b):
                    acc[b] += th[b_off + j, b]
                if layer < last:
                    for b in range(n_b):
                        acts[layer + 1, j, b] = tanh32(acc[b])
                else:
                    for b in range(n_b):
                        delta[last, j, b] = acc[b]
        # soft-max of eq. (3), stabilised by the max, and the inverse-CDF draw (as in :func:`act`)
        for b in range(n_b):
            mx[b] = delta[last, 0, b]
            total[b] = np.float32(0.0)
            cum[b] = np.float32(0.0)
            action[b] = 0
        for j in range(1, n_act):
            for b in range(n_b):
                mx[b] = max(mx[b], delta[last, j, b])
        for j in range(n_act):
            for b in range(n_b):
                ex = np.exp(delta[last, j, b] - mx[b])
                if ex < SUBNORMAL_FLUSH:
                    ex = np.float32(0.0)
                delta[last, j, b] = ex
                total[b] += ex
        for j in range(n_act):
            for b in range(n_b):
                p = delta[last, j, b] / total[b]
                delta[last, j, b] = -p  # eq. (4), d_j = 0 ...
                cum[b] += p
                if cum[b] <= u[b]:
                    action[b] += 1
        # line 6: one RK4 sample of eq. (10)-(11), r(i_{t+1}) from the distance after it
        for b in range(n_b):
            a = min(action[b], n_act - 1)
            delta[last, a, b] += np.float32(1.0)  # ... d_j = 1 for the chosen action
            x, y, psi, vx, vpsi = rk4_step(
                st[b, 0], st[b, 1], st[b, 2], st[b, 3], st[b, 4], _TAU[a, 0], _TAU[a, 1], _DT,
                coef[0], coef[1], coef[2], coef[3], coef[4], coef[5], coef[6], coef[7],
            )  # fmt: skip
            st[b, 0] = x
            st[b, 1] = y
            st[b, 2] = psi
            st[b, 3] = vx
            st[b, 4] = vpsi
            ddx = tg[b, 0] - x
            ddy = tg[b, 1] - y
            r = reward(np.sqrt(ddx * ddx + ddy * ddy))
            rew[b] = np.float32(r)
            ret[b] += r
        # lines 7-8: eq. (5)-(6) back-propagation, eq. (2) trace, eq. (7) step (as in :func:`update`)
        for layer in range(n_layers - 1, -1, -1):
            w_off = layout[layer, 0]
            b_off = layout[layer, 1]
            n_in = layout[layer, 2]
            n_out = layout[layer, 3]
            if layer > 0:
                for i in range(n_in):
                    for b in range(n_b):
                        acc[b] = np.float32(0.0)
                    for j in range(n_out):
                        k = w_off + j * n_in + i
                        for b in range(n_b):
                            acc[b] += delta[layer, j, b] * th[k, b]
                    for b in range(n_b):
                        h = acts[layer, i, b]
                        delta[layer - 1, i, b] = (np.float32(1.0) - h * h) * acc[b]
            for j in range(n_out):
                row = w_off + j * n_in
                for i in range(n_in):
                    k = row + i
                    for b in range(n_b):
                        zk = zr[k, b] * b32 + delta[layer, j, b] * acts[layer, i, b]
                        if abs(zk) < SUBNORMAL_FLUSH:
                            zk = np.float32(0.0)
                        zr[k, b] = zk
                        th[k, b] += (rew[b] * zk) * a32
                k = b_off + j
                for b in range(n_b):
                    zk = zr[k, b] * b32 + delta[layer, j, b]
                    if abs(zk) < SUBNORMAL_FLUSH:
                        zk = np.float32(0.0)
                    zr[k, b] = zk
                    th[k, b] += (rew[b] * zk) * a32
        es += 1
        if es >= episode_steps:
            es = 0
            for b in range(n_b):
                if n_done[b] < cap:
                    returns_blk[b, n_done[b]] = ret[b]
                n_done[b] += 1
    return es


@numba.njit(parallel=True, cache=True)
def train_blocks(
    theta: np.ndarray,
    z: np.ndarray,
    state: np.ndarray,
    target: np.ndarray,
    ep_step: np.ndarray,
    ep_return: np.ndarray,
    started: np.ndarray,
    rng: np.ndarray,
    layout: np.ndarray,
    width: int,
    coef: np.ndarray,
    alpha: float,
    beta: float,
    protocol: int,
    episode_steps: int,
    n_steps: int,
    returns_out: np.ndarray,
    n_done: np.ndarray,
    block: int,
) -> None:
    """:func:`train_runs` with the runs cut into lock-step blocks of up to ``block`` learners (parallel over
    blocks); the arguments are those of :func:`train_runs`, and every run must be at the same ``ep_step``.
    """
    a32 = np.float32(alpha)
    b32 = np.float32(beta)
    n_runs = theta.shape[0]
    n_blocks = (n_runs + block - 1) // block
    for blk in prange(n_blocks):
        lo = blk * block
        hi = min(n_runs, lo + block)
        th = np.ascontiguousarray(theta[lo:hi].T)
        zr = np.ascontiguousarray(z[lo:hi].T)
        st = state[lo:hi].copy()
        tg = target[lo:hi].copy()
        gen = rng[lo:hi].copy()
        stb = np.zeros(hi - lo, dtype=np.int64)
        for b in range(hi - lo):
            stb[b] = 1 if started[lo + b] else 0
        nd = n_done[lo:hi].copy()
        ret = ep_return[lo:hi].copy()
        rows = returns_out[lo:hi].copy()
        es = run_block(th, zr, st, tg, gen, stb, nd, ret, ep_step[lo], layout, width, coef, a32, b32,
                       protocol, episode_steps, n_steps, rows)  # fmt: skip
        theta[lo:hi] = th.T
        z[lo:hi] = zr.T
        state[lo:hi] = st
        target[lo:hi] = tg
        rng[lo:hi] = gen
        for b in range(hi - lo):
            started[lo + b] = stb[b] == 1
            ep_step[lo + b] = es
        n_done[lo:hi] = nd
        ep_return[lo:hi] = ret
        returns_out[lo:hi] = rows
