"""The soft-max MLP of Fig. 1 as the fused engine lays it out: the flat layout, the initial weights, eq. (3) in NumPy.

The layout is ``OLPOMDPPolicy.parameters()`` order (per layer the weights, row-major, then the biases), so a
flat ``theta`` moves between the engine and the SB3 path unchanged.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import cast

import numpy as np
from uris_auv import dynamics

from sb3_olpomdp.options import check_init, check_net_arch, check_obs_scale

#: Observation size (Sec. 3.3: d, e, d_dot, e_dot) and number of actions (Sec. 3.1) of the URIS task.
N_INPUTS = 4
N_ACTIONS = len(dynamics.DISCRETE_THRUSTS)


@dataclass(frozen=True)
class NetLayout:
    """Flat-parameter layout of a softmax MLP (Fig. 1), in ``OLPOMDPPolicy.parameters()`` order.

    :param layout: (L, 4) int64 rows ``(w_offset, b_offset, n_in, n_out)``, input layer first
    :param n_params: total number of parameters ``K`` (31 for the paper's 4-3-4 network)
    :param width: widest layer (scratch size of the kernel)
    """

    layout: np.ndarray
    n_params: int
    width: int


def net_layout(net_arch: Sequence[int], n_inputs: int = N_INPUTS, n_actions: int = N_ACTIONS) -> NetLayout:
    """Layout of the network ``n_inputs - net_arch... - n_actions`` (tanh hidden, linear outputs).

    :param net_arch: hidden-layer sizes, e.g. ``[3]`` for the paper's controller (Sec. 3.3)
    """
    sizes = [n_inputs, *check_net_arch(net_arch), n_actions]
    rows, offset = [], 0
    for n_in, n_out in itertools.pairwise(sizes):
        rows.append((offset, offset + n_in * n_out, n_in, n_out))
        offset += n_in * n_out + n_out
    return NetLayout(np.array(rows, dtype=np.int64), offset, max(sizes))


def _orthogonal(rng: np.random.Generator, n_out: int, n_in: int, gain: float) -> np.ndarray:
    """``torch.nn.init.orthogonal_`` in NumPy: a (semi-)orthogonal (n_out, n_in) matrix times ``gain``."""
    a = rng.standard_normal((n_out, n_in))
    if n_out < n_in:
        a = a.T
    q, r = np.linalg.qr(a)
    q = q * np.sign(np.diag(r))
    if n_out < n_in:
        q = q.T
    return gain * q


def linear_init_bounds(n_in: int) -> tuple[float, float]:
    """Bounds ``(weights, biases)`` of PyTorch's default ``nn.Linear`` initialisation for ``n_in`` inputs.

    ``nn.Linear.reset_parameters``: ``kaiming_uniform_(w, a=sqrt(5))``, i.e. ``U(-b, b)`` with
    ``b = sqrt(3) gain / sqrt(fan_in)``, ``gain = sqrt(2 / (1 + a^2))`` (``= 1 / sqrt(fan_in)``), and biases
    ``U(-1/sqrt(fan_in), 1/sqrt(fan_in))``; computed as torch computes them.
    """
    gain = math.sqrt(2.0 / (1 + math.sqrt(5.0) ** 2))
    return math.sqrt(3.0) * (gain / math.sqrt(n_in)), 1.0 / math.sqrt(n_in)


def init_weights(
    net: NetLayout, rng: np.random.Generator, init: str = "ortho", init_scale: float | None = None
) -> np.ndarray:
    """Initial ``theta_0`` (Table 1, line 1) as ``OLPOMDPPolicy`` draws it; the numbers come from ``rng``, not torch.

    :param init: ``"ortho"`` (``ortho_init=True``, SB3's scheme): orthogonal weights with gain sqrt(2) on the
        hidden layers and 0.01 on the output layer, zero biases, so the initial policy is nearly uniform.
        ``"default"`` (``ortho_init=False``): PyTorch's default ``nn.Linear`` initialisation, every weight and
        bias of a layer with ``n_in`` inputs uniform in about ``+-1/sqrt(n_in)`` (:func:`linear_init_bounds`),
        per layer the weights (row-major) then the biases.  ``"uniform"`` (``OLPOMDPPolicy(init="uniform")``, as
        libpg draws them): every entry of ``theta`` uniform in ``[-init_scale, init_scale]``.
    """
    init, init_scale = check_init(init, init_scale)
    if init == "uniform":
        scale = cast(float, init_scale)  # check_init gives a number with "uniform"
        return rng.uniform(-scale, scale, net.n_params).astype(np.float32)
    theta = np.zeros(net.n_params, dtype=np.float32)
    last = len(net.layout) - 1
    for k, (w_off, b_off, n_in, n_out) in enumerate(net.layout):
        if init == "default":
            w_bound, b_bound = linear_init_bounds(int(n_in))
            theta[w_off:b_off] = rng.uniform(-w_bound, w_bound, int(n_out) * int(n_in))
            theta[b_off : b_off + n_out] = rng.uniform(-b_bound, b_bound, int(n_out))
        else:
            gain = 0.01 if k == last else float(np.sqrt(2.0))
            theta[w_off:b_off] = _orthogonal(rng, int(n_out), int(n_in), gain).reshape(-1)
    return theta


def obs_scale_array(obs_scale: Sequence[float] | None) -> np.ndarray:
    """(4,) float32 input factors of the kernels (ones for None); ``ValueError`` as ``OLPOMDPPolicy`` raises it."""
    values = check_obs_scale(obs_scale, N_INPUTS)
    return np.ones(N_INPUTS, dtype=np.float32) if values is None else np.array(values, dtype=np.float32)


def action_probabilities(
    theta: np.ndarray, net_arch: Sequence[int], obs: np.ndarray, obs_scale: Sequence[float] | None = None
) -> np.ndarray:
    """The soft-max policy mu(theta, y) of eq. (3) in NumPy float32 (for rollouts on the Gymnasium env).

    :param theta: (K,) flat weights in the engine's (= ``OLPOMDPPolicy``'s) layout
    :param obs: (4,) observation
    :param obs_scale: the input factors the weights were trained with (see :class:`FusedOLPOMDP`)
    """
    net = net_layout(net_arch)
    th = np.asarray(theta, dtype=np.float32).reshape(-1)
    h = np.asarray(obs, dtype=np.float32).reshape(-1) * obs_scale_array(obs_scale)
    last = len(net.layout) - 1
    for k, (w_off, b_off, n_in, n_out) in enumerate(net.layout):
        o = th[w_off:b_off].reshape(n_out, n_in) @ h + th[b_off : b_off + n_out]
        h = np.tanh(o) if k < last else o
    e = np.exp(h - h.max())
    return e / e.sum()
