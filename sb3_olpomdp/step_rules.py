"""How OLPOMDP turns its per-step ascent direction ``g_t = sum_i r_i z_i`` into a parameter change.

Table 1, line 8 is plain stochastic gradient ascent, ``theta <- theta + alpha * g_t`` (:class:`SGD`, the
default). The adaptive rules keep per-parameter statistics of ``g_t`` and scale each coordinate's step by
them — the paper's stated future work is faster convergence, and a per-parameter step is one way to get
it. All work in place on NumPy arrays (views of the torch parameters) with preallocated buffers, and
return the change so the caller can check it is finite *before* applying it: :meth:`StepRule.delta` leaves the
rule's statistics as they were (the new ones go to scratch buffers) and :meth:`StepRule.commit` adopts them,
so a non-finite step leaves the whole learner state at its last finite values. :meth:`StepRule.finite` is that
check: the change, and the statistics the step would adopt (a finite but huge ``g_t``, e.g. from a reward of
1e20, overflows Adam's and RMSprop's float32 average of ``g_t^2`` to inf, which would freeze those parameters
with a zero step for good).
"""

from __future__ import annotations

import math

import numpy as np


class StepRule:
    """Base class: ``delta(direction, alpha)`` computes the change (state untouched); ``commit()`` then adopts
    the statistics it computed, and ``theta += delta`` applies it."""

    name = "base"
    #: per-step scratch buffers: not saved, recreated on load (so models saved before a buffer existed load)
    _scratch: tuple[str, ...] = ("_delta",)

    def __init__(self, n_params: int):
        self.n_params = n_params
        self._delta = np.zeros(n_params, dtype=np.float32)

    def __getstate__(self) -> dict:
        return {k: v for k, v in self.__dict__.items() if k not in self._scratch}

    def __setstate__(self, state: dict) -> None:
        self.__dict__.update(state)
        for name in self._scratch:
            setattr(self, name, np.zeros(self.n_params, dtype=np.float32))

    def delta(self, direction: np.ndarray, alpha: float) -> np.ndarray:
        raise NotImplementedError

    def commit(self) -> None:
        """Adopt the statistics of the last :meth:`delta` (nothing to adopt for a stateless rule)."""

    def finite(self, delta: np.ndarray) -> bool:
        """Whether the change ``delta`` of the last :meth:`delta` and the statistics it would commit are finite."""
        return math.isfinite(float(delta.sum()))

    def overflow(self) -> str:
        """What of the last :meth:`delta`'s statistics is not finite ('' if they all are), for error messages."""
        return ""


class SGD(StepRule):
    """Table 1, line 8 (eq. 7): ``delta = alpha * g_t``."""

    name = "sgd"

    def delta(self, direction: np.ndarray, alpha: float) -> np.ndarray:
        np.multiply(direction, np.float32(alpha), out=self._delta)
        return self._delta


class Adam(StepRule):
    """
    Adam (Kingma & Ba, 2015) on the ascent direction: ``delta = alpha * m_hat / (sqrt(v_hat) + eps)``.

    :param n_params: Number of parameters
    :param beta1: Decay of the first-moment average
    :param beta2: Decay of the second-moment average
    :param eps: Added to the denominator for numerical stability
    """

    name = "adam"
    _scratch = ("_delta", "_tmp", "_m_next", "_v_next")

    def __init__(self, n_params: int, beta1: float = 0.9, beta2: float = 0.999, eps: float = 1e-8):
        super().__init__(n_params)
        self.beta1, self.beta2, self.eps = beta1, beta2, eps
        self.m = np.zeros(n_params, dtype=np.float32)
        self.v = np.zeros(n_params, dtype=np.float32)
        self.t = 0
        self._tmp = np.zeros(n_params, dtype=np.float32)
        self._m_next = np.zeros(n_params, dtype=np.float32)
        self._v_next = np.zeros(n_params, dtype=np.float32)

    def delta(self, direction: np.ndarray, alpha: float) -> np.ndarray:
        t = self.t + 1
        m, v = self._m_next, self._v_next
        np.multiply(self.m, np.float32(self.beta1), out=m)
        m += np.float32(1 - self.beta1) * direction
        np.multiply(self.v, np.float32(self.beta2), out=v)
        np.multiply(direction, direction, out=self._tmp)
        self._tmp *= np.float32(1 - self.beta2)
        v += self._tmp
        step = alpha * np.sqrt(1 - self.beta2**t) / (1 - self.beta1**t)
        np.sqrt(v, out=self._tmp)
        self._tmp += np.float32(self.eps * np.sqrt(1 - self.beta2**t))
        np.divide(m, self._tmp, out=self._delta)
        self._delta *= np.float32(step)
        return self._delta

    def commit(self) -> None:
        self.m, self._m_next = self._m_next, self.m
        self.v, self._v_next = self._v_next, self.v
        self.t += 1

    def finite(self, delta: np.ndarray) -> bool:
        # v >= 0, so its max is finite iff all of v is (NaN propagates); an inf in m makes delta inf
        return super().finite(delta) and math.isfinite(float(self._v_next.max()))

    def overflow(self) -> str:
        return "" if math.isfinite(float(self._v_next.max())) else "Adam's second moment v (the average of g_t^2)"


class RMSprop(StepRule):
    """
    RMSprop (Tieleman & Hinton, 2012) on the ascent direction: ``delta = alpha * g / (sqrt(v) + eps)``.

    :param n_params: Number of parameters
    :param rho: Decay of the squared-direction average
    :param eps: Added to the denominator for numerical stability
    """

    name = "rmsprop"
    _scratch = ("_delta", "_tmp", "_v_next")

    def __init__(self, n_params: int, rho: float = 0.99, eps: float = 1e-8):
        super().__init__(n_params)
        self.rho, self.eps = rho, eps
        self.v = np.zeros(n_params, dtype=np.float32)
        self._tmp = np.zeros(n_params, dtype=np.float32)
        self._v_next = np.zeros(n_params, dtype=np.float32)

    def delta(self, direction: np.ndarray, alpha: float) -> np.ndarray:
        v = self._v_next
        np.multiply(self.v, np.float32(self.rho), out=v)
        np.multiply(direction, direction, out=self._tmp)
        self._tmp *= np.float32(1 - self.rho)
        v += self._tmp
        np.sqrt(v, out=self._tmp)
        self._tmp += np.float32(self.eps)
        np.divide(direction, self._tmp, out=self._delta)
        self._delta *= np.float32(alpha)
        return self._delta

    def commit(self) -> None:
        self.v, self._v_next = self._v_next, self.v

    def finite(self, delta: np.ndarray) -> bool:
        # v >= 0, so its max is finite iff all of v is (NaN propagates)
        return super().finite(delta) and math.isfinite(float(self._v_next.max()))

    def overflow(self) -> str:
        return "" if math.isfinite(float(self._v_next.max())) else "RMSprop's average v of g_t^2"


STEP_RULES: dict[str, type[StepRule]] = {rule.name: rule for rule in (SGD, Adam, RMSprop)}


def make_step_rule(name: str, n_params: int, kwargs: dict | None = None) -> StepRule:
    """The step rule called ``name`` (one of :data:`STEP_RULES`) for ``n_params`` parameters."""
    if not isinstance(name, str) or name not in STEP_RULES:
        raise ValueError(
            f"step_rule={name!r} is not allowed: choose one of {list(STEP_RULES)} (sgd is Table 1's line 8; adam and "
            "rmsprop scale it per parameter)"
        )
    try:
        return STEP_RULES[name](n_params, **(kwargs or {}))
    except TypeError as err:
        raise ValueError(f"step_rule_kwargs={kwargs!r} do not fit step_rule={name!r}: {err}") from None
