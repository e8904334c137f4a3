"""A ``torch.optim`` optimizer as OLPOMDP's step rule: SB3's ``optimizer_class`` / ``optimizer_kwargs``.

Table 1, line 8 moves ``theta`` along the ascent direction ``g_t = sum_i r_i z_i`` (El-Fakdi et al., eq. 7).
An optimizer minimises, so :class:`OptimizerStep` hands it ``-g_t`` as the gradient and ``learning_rate`` (the
schedule's value at this step) as its ``lr``: ``th.optim.SGD`` then takes Table 1's step ``theta + alpha g_t``,
``th.optim.Adam`` and ``th.optim.RMSprop`` the steps of :mod:`sb3_olpomdp.step_rules`' ``adam`` and ``rmsprop``,
and any other optimizer (``Adagrad``, ``AdamW``, ...) its own. The built-in rules are the fast path; this one runs
at the speed of PyTorch's optimizer.

A step whose parameters or optimizer statistics come out NaN or infinite is undone (parameters and every state
tensor put back), so a :class:`~sb3_olpomdp.olpomdp.NonFiniteError` leaves the learner as it was before the step,
as with the built-in rules.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
import torch as th
from torch import nn

#: Optimizers that cannot take a step from a gradient alone: why, for the error message.
_REFUSED = {
    th.optim.LBFGS: "it needs a closure that re-evaluates a loss, and OLPOMDP has no loss (only an ascent direction)",
    th.optim.SparseAdam: "it needs sparse gradients, and OLPOMDP's ascent direction is dense",
}


def check_optimizer(optimizer_class: Any, optimizer_kwargs: Any) -> dict[str, Any]:
    """
    ``optimizer_kwargs`` as the optimizer will get them, or a ``ValueError`` naming what is wrong.

    :param optimizer_class: None (OLPOMDP's built-in step rule) or a subclass of ``th.optim.Optimizer``
    :param optimizer_kwargs: None or a dict of its keyword arguments without ``lr`` (``learning_rate`` is its lr);
        None gives ``th.optim.Adam`` ``eps=1e-5``, as SB3's ``ActorCriticPolicy`` does
    :return: The keyword arguments (a new dict)
    """
    if optimizer_class is None:
        if optimizer_kwargs:
            raise ValueError(
                f"optimizer_kwargs={optimizer_kwargs!r} is not allowed without optimizer_class: OLPOMDP's built-in "
                "step rule takes step_rule_kwargs; pass optimizer_class (e.g. th.optim.Adam) to use a torch optimizer"
            )
        return {}
    if not (isinstance(optimizer_class, type) and issubclass(optimizer_class, th.optim.Optimizer)):
        raise ValueError(
            f"optimizer_class={optimizer_class!r} is not allowed: it must be a torch.optim.Optimizer subclass "
            "(e.g. th.optim.Adam), or None for OLPOMDP's built-in step rule"
        )
    for refused, why in _REFUSED.items():
        if issubclass(optimizer_class, refused):
            raise ValueError(f"optimizer_class={optimizer_class.__name__} is not allowed: {why}")
    if optimizer_kwargs is not None and not isinstance(optimizer_kwargs, Mapping):
        raise ValueError(f"optimizer_kwargs={optimizer_kwargs!r} is not allowed: use None or a dict")
    if optimizer_kwargs is None:
        kwargs: dict[str, Any] = {"eps": 1e-5} if optimizer_class is th.optim.Adam else {}
    else:
        kwargs = dict(optimizer_kwargs)
    for key in ("lr", "params"):
        if key in kwargs:
            raise ValueError(
                f"optimizer_kwargs={optimizer_kwargs!r} is not allowed: {key!r} is set by OLPOMDP "
                "(lr is learning_rate, a number or a schedule; params are the policy's)"
            )
    if kwargs.get("maximize"):
        raise ValueError(
            f"optimizer_kwargs={optimizer_kwargs!r} is not allowed: OLPOMDP hands the optimizer minus the ascent "
            "direction, so it already ascends; maximize=True would descend the reward"
        )
    try:  # the optimizer's own checks (unknown keywords, eps < 0, ...), on a throwaway parameter
        # (torch's stubs type the class as the Optimizer base, whose signature has no lr; its optimizers have one)
        optimizer_class([nn.Parameter(th.zeros(1))], lr=1e-3, **kwargs)  # type: ignore[call-arg]
    except (TypeError, ValueError) as err:
        raise ValueError(
            f"optimizer_kwargs={optimizer_kwargs!r} do not fit optimizer_class={optimizer_class.__name__}: {err}"
        ) from None
    return kwargs


class OptimizerStep:
    """
    ``step(direction, alpha)``: a ``torch.optim`` optimizer's step on ``theta`` along Table 1's ascent direction.

    The parameters' ``.grad`` are views of one flat gradient laid out like ``theta``
    (:meth:`~sb3_olpomdp.policies.OLPOMDPPolicy.flatten_parameters`), so handing over ``-g_t`` is one copy. Before
    the step, ``theta`` and every state tensor are copied into buffers kept from step to step (one ``foreach``
    copy); after it, one ``foreach`` norm says whether all is finite, and a step that is not is undone.

    :param optimizer: The policy's optimizer, over ``params``
    :param params: The policy's parameters, in ``parameters()`` order (views of ``flat_theta``)
    :param flat_theta: The flat parameter vector ``theta``
    """

    def __init__(self, optimizer: th.optim.Optimizer, params: list[nn.Parameter], flat_theta: th.Tensor):
        self.optimizer = optimizer
        self.flat_theta = flat_theta
        self.flat_grad = th.zeros_like(flat_theta)
        offset = 0
        for p in params:
            p.grad = self.flat_grad[offset : offset + p.numel()].view_as(p)
            offset += p.numel()
        self._theta_before = th.empty_like(flat_theta)
        # the state before the step: (parameter, key, is a tensor) of every entry, the tensors' copies, the rest
        self._entries: list[tuple[th.Tensor, str, bool]] = []  # (parameter, state key, is a tensor)
        self._sources: list[th.Tensor] = []
        self._buffers: list[th.Tensor] = []
        self._values: dict[tuple[int, str], Any] = {}
        #: What made the last refused step non-finite (for the error message)
        self.cause = ""

    def __call__(self, direction: np.ndarray, alpha: float) -> bool:
        """
        Take the step, or leave ``theta`` and the optimizer's state as they were if it is not finite.

        :param direction: The ascent direction ``g_t`` (Table 1 line 8, ``sum_i r_i z_i``), float32
        :param alpha: The learning rate at this step (the optimizer's ``lr``)
        :return: Whether the step was taken
        """
        for group in self.optimizer.param_groups:
            group["lr"] = alpha
        self.flat_grad.copy_(th.from_numpy(direction))
        self.flat_grad.neg_()  # the optimizer minimises: its gradient is minus the ascent direction
        self._theta_before.copy_(self.flat_theta)
        self._save_state()
        self.optimizer.step()
        self.cause = "" if self._all_finite() else self._non_finite()
        if not self.cause:
            return True
        self.flat_theta.copy_(self._theta_before)
        self._restore_state()
        return False

    def _save_state(self) -> None:
        entries: list[tuple[th.Tensor, str, bool]] = []
        tensors: list[th.Tensor] = []
        values: dict[tuple[int, str], Any] = {}
        for p, state in self.optimizer.state.items():
            for key, value in state.items():
                is_tensor = isinstance(value, th.Tensor)
                entries.append((p, key, is_tensor))
                if is_tensor:
                    tensors.append(value)
                else:
                    values[id(p), key] = value
        if len(tensors) == len(self._sources) and all(a is b for a, b in zip(tensors, self._sources)):
            if tensors:
                th._foreach_copy_(self._buffers, tensors)  # the same tensors as at the last step: one copy
        else:
            self._buffers = [t.detach().clone() for t in tensors]
            self._sources = tensors
        self._entries, self._values = entries, values

    def _restore_state(self) -> None:
        kept = {p for p, _, _ in self._entries}
        for p in [p for p in self.optimizer.state if p not in kept]:  # state the step created
            del self.optimizer.state[p]
        keys = {(id(p), key) for p, key, _ in self._entries}
        for p, state in self.optimizer.state.items():
            for key in [k for k in state if (id(p), k) not in keys]:
                del state[key]
        buffers = iter(self._buffers)
        for p, key, is_tensor in self._entries:
            state = self.optimizer.state[p]
            if not is_tensor:
                state[key] = self._values[id(p), key]
                continue
            buffer, current = next(buffers), state.get(key)
            if isinstance(current, th.Tensor) and current.shape == buffer.shape and current.dtype == buffer.dtype:
                current.copy_(buffer)
            else:
                state[key] = buffer.clone()

    def _floating_state(self) -> list[tuple[str, th.Tensor]]:
        return [
            (key, value)
            for state in self.optimizer.state.values()
            for key, value in state.items()
            if isinstance(value, th.Tensor) and value.is_floating_point()
        ]

    def _all_finite(self) -> bool:
        """One ``foreach`` 2-norm of theta and every state tensor: finite iff all is (an inf or NaN makes it so;
        finite values near float32's max can overflow it, and :meth:`_non_finite` then looks closer)."""
        tensors = [self.flat_theta, *(value for _, value in self._floating_state())]
        return bool(th.stack(th._foreach_norm(tensors)).isfinite().all())

    def _non_finite(self) -> str:
        """'' if the parameters and every floating state tensor are finite, else what is not."""
        if not bool(th.isfinite(self.flat_theta).all()):
            return "the parameters"
        for key, value in self._floating_state():
            if not bool(th.isfinite(value).all()):
                return f"the optimizer's state {key!r}"
        return ""
