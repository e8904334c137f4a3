"""The options of OLPOMDP -- Table 1 and its variants -- in one frozen dataclass, validated once.

:class:`OLPOMDPOptions` is what :class:`sb3_olpomdp.OLPOMDP`, the fused engine
(:class:`sb3_olpomdp.fused.FusedOLPOMDP`), ``sb3-olpomdp reproduce`` and ``engine: fused`` comparisons share:
each builds one from its own arguments, so an option is added, checked and documented here and nowhere else::

    from sb3_olpomdp.options import OLPOMDPOptions

    paper = OLPOMDPOptions(learning_rate=1e-5, beta=0.999, net_arch=[3])      # Sec. 4's best setting
    olgarb = paper.replace(baseline="average", step_rule="adam")              # a variant of it
    olgarb.changed()   # {'learning_rate': 1e-05, 'beta': 0.999, 'baseline': 'average', 'step_rule': 'adam', ...}

Every check raises ``ValueError`` naming the option, the value and what is allowed.  The module needs only NumPy.
"""

from __future__ import annotations

import dataclasses
import math
import warnings
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np

from sb3_olpomdp.step_rules import STEP_RULES, make_step_rule

#: Reward baselines: none (Table 1 as printed) or OLGARB's running average (Weaver & Tao 2001).
BASELINES: tuple[str | None, ...] = (None, "average")
#: Initial-weight schemes (the paper does not say which it used): SB3's orthogonal one, PyTorch's ``nn.Linear``
#: default, and libpg's (Baxter & Aberdeen's OLPOMDP library: every weight and bias uniform in [-s, s]).
INITS: tuple[str, ...] = ("ortho", "default", "uniform")
#: The keyword arguments of each step rule (:mod:`sb3_olpomdp.step_rules`).
STEP_RULE_KWARGS: dict[str, tuple[str, ...]] = {"sgd": (), "adam": ("beta1", "beta2", "eps"), "rmsprop": ("rho", "eps")}
#: Options of :class:`OLPOMDPOptions` that are keyword arguments of ``OLPOMDP`` itself.
ALGORITHM_OPTIONS = (
    "learning_rate",
    "beta",
    "baseline",
    "baseline_rate",
    "trace_reset",
    "step_rule",
    "step_rule_kwargs",
)
#: Options of :class:`OLPOMDPOptions` that live in ``policy_kwargs`` on the SB3 path (and ``init``, which
#: ``ortho_init`` may give instead).
POLICY_OPTIONS = ("net_arch", "init_scale", "obs_scale")


def _is_number(x: Any) -> bool:
    return isinstance(x, (int, float, np.integer, np.floating)) and not isinstance(x, (bool, np.bool_))


def check_step_size(learning_rate: Any) -> None:
    """``learning_rate`` (alpha of Table 1 line 8, or an SB3 schedule of it) must be finite and > 0."""
    if callable(learning_rate):
        value = learning_rate(1.0)
        where = f"learning_rate schedule (value {value!r} at the start)"
    else:
        value = learning_rate
        where = f"learning_rate={learning_rate!r}"
    if not _is_number(value) or not value > 0:
        raise ValueError(f"{where} is not allowed: the step size alpha must be a number > 0")
    if not math.isfinite(value):
        raise ValueError(f"{where} is not allowed: the step size alpha must be finite")


def check_obs_scale(obs_scale: Any, n_inputs: int | None) -> list[float] | None:
    """``obs_scale`` as a list of floats (``n_inputs`` of them, if given), or None; ``ValueError`` otherwise."""
    if obs_scale is None:
        return None
    try:
        values = [float(v) for v in obs_scale]
    except (TypeError, ValueError):
        raise ValueError(f"obs_scale={obs_scale!r} is not allowed: it must be None or a list of numbers") from None
    size_ok = len(values) == n_inputs if n_inputs is not None else len(values) > 0
    if not size_ok or not all(np.isfinite(v) and v != 0.0 for v in values):
        count = n_inputs if n_inputs is not None else "one or more"
        raise ValueError(
            f"obs_scale={obs_scale!r} is not allowed: it must be None or {count} finite, non-zero numbers "
            f"(one per observation input)"
        )
    return values


def check_init(init: Any, init_scale: Any) -> tuple[str, float | None]:
    """``(init, init_scale)`` validated: ``init`` one of :data:`INITS`; ``init_scale`` a finite number > 0 with
    ``"uniform"`` (the half-width ``s`` of ``U(-s, s)``) and None otherwise.  ``ValueError`` naming what is wrong."""
    if not isinstance(init, str) or init not in INITS:
        raise ValueError(f"init={init!r} is not allowed: choose one of {list(INITS)}")
    if init != "uniform":
        if init_scale is not None:
            raise ValueError(f"init_scale={init_scale!r} is only used with init='uniform', got init={init!r}")
        return init, None
    if not (_is_number(init_scale) and np.isfinite(init_scale) and init_scale > 0):
        raise ValueError(
            f"init_scale={init_scale!r} is not allowed: init='uniform' needs a finite number > 0 "
            "(every weight and bias is drawn from U(-init_scale, init_scale))"
        )
    return init, float(init_scale)


#: The warning a ``vf`` part of ``net_arch`` gives (A2C/PPO's value network has no counterpart in OLPOMDP).
VALUE_NET_WARNING = (
    "net_arch={net_arch!r}: OLPOMDP has no value function, so the 'vf' part builds nothing; the policy network "
    "is the 'pi' part, {pi}"
)
#: SB3's warning for the pre-1.8 form ``[dict(pi=..., vf=...)]``, which A2C/PPO still take.
OLD_NET_ARCH_WARNING = (
    "As shared layers in the mlp_extractor are removed since SB3 v1.8.0, you should now pass directly a dictionary "
    "and not a list (net_arch=dict(pi=..., vf=...) instead of net_arch=[dict(pi=..., vf=...)])"
)


def _net_arch_error(net_arch: Any, why: str) -> ValueError:
    return ValueError(
        f"net_arch={net_arch!r} is not allowed: it must be a list of positive hidden-layer sizes, e.g. [3] or "
        f"[64, 64], or A2C/PPO's dict(pi=[...]) or dict(pi=[...], vf=[...]) (the policy network is pi); {why}"
    )


def _layer_sizes(net_arch: Any, value: Any) -> list[int]:
    ok = isinstance(value, Sequence) and not isinstance(value, str)
    if not ok or not all(isinstance(n, (int, np.integer)) and not isinstance(n, bool) and n > 0 for n in value):
        raise _net_arch_error(net_arch, f"{value!r} is not a list of whole numbers > 0")
    return [int(n) for n in value]


def parse_net_arch(net_arch: Any) -> tuple[list[int], bool, bool]:
    """
    ``net_arch`` in any form SB3's A2C/PPO take (their ``MlpExtractor``), as OLPOMDP's policy network.

    * a list of hidden-layer sizes (``[]``: no hidden layer), the network for both nets in A2C/PPO;
    * ``dict(pi=[...], vf=[...])``: the ``pi`` part is the policy network; a missing ``pi`` is ``[]`` (a linear
      policy), as in ``MlpExtractor``; ``vf`` builds nothing here (OLPOMDP has no value function);
    * ``[dict(...)]``, SB3's pre-1.8 form, which A2C/PPO take with a deprecation warning.

    A dict with other keys (``qf`` is SAC/TD3's) and sizes that are not whole numbers > 0 are refused with a
    ``ValueError`` naming the value.

    :param net_arch: The ``net_arch`` of ``policy_kwargs``
    :return: ``(pi sizes, whether a vf part was given, whether it was the pre-1.8 list form)``
    """
    old_form = (
        isinstance(net_arch, Sequence)
        and not isinstance(net_arch, str)
        and len(net_arch) > 0
        and isinstance(net_arch[0], Mapping)
    )
    spec = net_arch
    if old_form:
        if len(net_arch) != 1:
            raise _net_arch_error(net_arch, "the pre-1.8 form [dict(pi=..., vf=...)] holds one dict and nothing else")
        spec = net_arch[0]
    if isinstance(spec, Mapping):
        unknown = sorted(str(key) for key in spec if key not in ("pi", "vf"))
        if unknown:
            raise _net_arch_error(net_arch, f"its keys must be 'pi' and 'vf' (A2C/PPO's), got {unknown}")
        pi = _layer_sizes(net_arch, spec.get("pi", []))
        if "vf" in spec:
            _layer_sizes(net_arch, spec["vf"])  # refused as A2C/PPO would refuse it, though nothing is built
        return pi, "vf" in spec, old_form
    return _layer_sizes(net_arch, spec), False, False


def check_net_arch(net_arch: Any) -> list[int]:
    """The policy network's hidden-layer sizes of any ``net_arch`` :func:`parse_net_arch` takes (silently: the
    warnings are :class:`OLPOMDPOptions`'); ``ValueError`` otherwise."""
    return parse_net_arch(net_arch)[0]


def warn_net_arch(net_arch: Any) -> None:
    """Warn (once per call) when ``net_arch`` has a ``vf`` part or SB3's pre-1.8 list form; no-op otherwise."""
    pi, has_vf, old_form = parse_net_arch(net_arch)
    if old_form:
        warnings.warn(OLD_NET_ARCH_WARNING, UserWarning, stacklevel=2)
    if has_vf:
        warnings.warn(VALUE_NET_WARNING.format(net_arch=net_arch, pi=pi), UserWarning, stacklevel=2)


def check_step_rule(step_rule: Any, step_rule_kwargs: Any) -> dict[str, float]:
    """The step rule's full keyword arguments (its defaults filled in); ``ValueError`` naming what is wrong."""
    if step_rule not in STEP_RULES:
        make_step_rule(step_rule, 1)  # raises, naming the allowed rules
    if step_rule_kwargs is not None and not isinstance(step_rule_kwargs, Mapping):
        raise ValueError(f"step_rule_kwargs={step_rule_kwargs!r} is not allowed: use None or a dict")
    rule = make_step_rule(step_rule, 1, dict(step_rule_kwargs or {}))  # unknown keys name step_rule_kwargs
    resolved = {name: getattr(rule, name) for name in STEP_RULE_KWARGS[step_rule]}
    for name, value in resolved.items():
        if not (_is_number(value) and (0.0 < value < math.inf if name == "eps" else 0.0 <= value < 1.0)):
            allowed = "a number > 0" if name == "eps" else "a number in [0, 1)"
            raise ValueError(
                f"step_rule_kwargs={step_rule_kwargs!r} is not allowed for step_rule={step_rule!r}: "
                f"{name} must be {allowed}"
            )
    return {name: float(value) for name, value in resolved.items()}


@dataclasses.dataclass(frozen=True)
class OLPOMDPOptions:
    """
    The learning rule of OLPOMDP (Baxter & Bartlett 2001; El-Fakdi et al., Table 1) and its variants.

    With every option at its default this is Table 1 as printed (SB3-path defaults for alpha and beta).

    :param learning_rate: alpha of Table 1 line 8 (gamma of eq. 7), a number > 0; on the SB3 path also an SB3
        schedule (a callable of the remaining progress)
    :param beta: the trace discount of Table 1 line 7, in [0, 1)
    :param baseline: ``None`` (Table 1) or ``"average"``: OLGARB, line 8 with ``r - b``, ``b`` the running
        average of the rewards (Weaver & Tao 2001)
    :param baseline_rate: ``None``: ``b`` is the plain running mean; a number in (0, 1]: an exponential average
    :param trace_reset: zero the trace ``z`` at the end of each episode (the paper's task keeps it)
    :param step_rule: ``"sgd"`` (Table 1 line 8), ``"adam"`` or ``"rmsprop"`` (:mod:`sb3_olpomdp.step_rules`)
    :param step_rule_kwargs: the given keyword arguments of the step rule (``beta1``, ``beta2``, ``eps`` for
        Adam; ``rho``, ``eps`` for RMSprop); :attr:`rule_kwargs` has them all, defaults filled in
    :param init: initial weights: ``"ortho"`` (SB3's orthogonal scheme), ``"default"`` (PyTorch's ``nn.Linear``)
        or ``"uniform"`` (libpg's ``U(-init_scale, init_scale)``)
    :param init_scale: the half-width of ``init="uniform"`` (only with it)
    :param obs_scale: fixed factors of the inputs (``OLPOMDPPolicy``'s ``obs_scale``), or None (the paper)
    :param net_arch: hidden-layer sizes of the soft-max MLP (Fig. 1; the paper's is ``[3]``), or None for the
        policy's default; also A2C/PPO's ``dict(pi=[...])``, whose ``pi`` is the network, and
        ``dict(pi=[...], vf=[...])``, which warns that ``vf`` builds nothing (:func:`parse_net_arch`).  Kept as
        the tuple of ``pi`` sizes, so the fused engine takes every form the SB3 path takes
    """

    learning_rate: float | Callable[[float], float] = 1e-4
    beta: float = 0.99
    baseline: str | None = None
    baseline_rate: float | None = None
    trace_reset: bool = False
    step_rule: str = "sgd"
    step_rule_kwargs: Mapping[str, float] | None = dataclasses.field(default=None, hash=False)
    init: str = "ortho"
    init_scale: float | None = None
    obs_scale: tuple[float, ...] | None = None
    net_arch: tuple[int, ...] | None = None

    def __post_init__(self) -> None:
        check_step_size(self.learning_rate)
        if not (_is_number(self.beta) and 0.0 <= self.beta < 1.0):
            raise ValueError(f"beta={self.beta!r} is not allowed: the trace discount must be a number in [0, 1)")
        if self.baseline not in BASELINES:
            raise ValueError(f"baseline={self.baseline!r} is not allowed: choose one of {list(BASELINES)}")
        rate = self.baseline_rate
        if rate is not None and not (_is_number(rate) and 0.0 < rate <= 1.0):
            raise ValueError(f"baseline_rate={rate!r} is not allowed: use None (running mean) or a number in (0, 1]")
        if not isinstance(self.trace_reset, (bool, np.bool_)):
            raise ValueError(f"trace_reset={self.trace_reset!r} is not allowed: use True or False")
        check_step_rule(self.step_rule, self.step_rule_kwargs)
        init, init_scale = check_init(self.init, self.init_scale)
        obs_scale = check_obs_scale(self.obs_scale, None)
        if self.net_arch is not None:
            warn_net_arch(self.net_arch)  # one warning for a vf part, where the options are first read
        net_arch = None if self.net_arch is None else check_net_arch(self.net_arch)
        normal = {
            "learning_rate": self.learning_rate if callable(self.learning_rate) else float(self.learning_rate),
            "beta": float(self.beta),
            "baseline_rate": None if rate is None else float(rate),
            "trace_reset": bool(self.trace_reset),
            "step_rule_kwargs": None if self.step_rule_kwargs is None else dict(self.step_rule_kwargs),
            "init": init,
            "init_scale": init_scale,
            "obs_scale": None if obs_scale is None else tuple(obs_scale),
            "net_arch": None if net_arch is None else tuple(net_arch),
        }
        for name, value in normal.items():
            object.__setattr__(self, name, value)

    @classmethod
    def from_sb3_kwargs(cls, policy_kwargs: Mapping[str, Any] | None = None, **kwargs: Any) -> OLPOMDPOptions:
        """The options of ``OLPOMDP(..., policy_kwargs=policy_kwargs, **kwargs)``: the algorithm's keyword arguments
        plus ``net_arch``, ``init`` (or ``ortho_init``), ``init_scale`` and ``obs_scale`` of the policy's."""
        policy_kwargs = dict(policy_kwargs or {})
        init = policy_kwargs.get("init") or ("ortho" if policy_kwargs.get("ortho_init", True) else "default")
        found = {name: policy_kwargs[name] for name in POLICY_OPTIONS if name in policy_kwargs}
        return cls(init=init, **found, **kwargs)

    def replace(self, **changes: Any) -> OLPOMDPOptions:
        """A copy with ``changes`` (validated again)."""
        return dataclasses.replace(self, **changes)

    @property
    def alpha(self) -> float:
        """The constant step size; ``ValueError`` if :attr:`learning_rate` is a schedule."""
        if callable(self.learning_rate):
            raise ValueError(f"a constant learning_rate is needed here, got the schedule {self.learning_rate!r}")
        return float(self.learning_rate)

    @property
    def rule_kwargs(self) -> dict[str, float]:
        """The step rule's keyword arguments, its defaults filled in (``{}`` for SGD)."""
        return check_step_rule(self.step_rule, self.step_rule_kwargs)

    @property
    def changed_rule_kwargs(self) -> dict[str, float] | None:
        """The step rule's keyword arguments that differ from its defaults (None if none does)."""
        defaults = check_step_rule(self.step_rule, None)
        changed = {k: v for k, v in self.rule_kwargs.items() if v != defaults[k]}
        return changed or None

    def obs_scale_for(self, n_inputs: int) -> list[float] | None:
        """:attr:`obs_scale` checked against a network of ``n_inputs`` inputs."""
        return check_obs_scale(None if self.obs_scale is None else list(self.obs_scale), n_inputs)

    def changed(self) -> dict[str, Any]:
        """The options that differ from the defaults, as plain values (lists, not tuples): what a record keeps."""
        out = {}
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            if value != f.default:
                out[f.name] = list(value) if isinstance(value, tuple) else value
        return out
