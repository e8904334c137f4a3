"""OLPOMDPOptions: one validation for OLPOMDP, FusedOLPOMDP, ``reproduce`` and ``engine: fused`` comparisons."""

from __future__ import annotations

import dataclasses
import re

import numpy as np
import pytest
import uris_auv  # noqa: F401  (registers the ids)

from sb3_olpomdp import OLPOMDP, OLPOMDPOptions
from sb3_olpomdp.errors import UsageError
from sb3_olpomdp.fused.engine import FusedOLPOMDP
from sb3_olpomdp.harness.run.fused import engine_config
from sb3_olpomdp.harness.run.reproduce_args import build_parser, check_arguments

ENV = "URIS/TargetFollowingFixed-v0"

#: (option, bad value, the message every entry point gives, the ``reproduce`` flags that give it)
BAD = [
    (
        "learning_rate",
        0.0,
        "learning_rate=0.0 is not allowed: the step size alpha must be a number > 0",
        ["--alpha", "0"],
    ),
    ("beta", 1.0, "beta=1.0 is not allowed: the trace discount must be a number in [0, 1)", ["--beta", "1"]),
    ("baseline", "median", "baseline='median' is not allowed: choose one of [None, 'average']", None),
    (
        "baseline_rate",
        1.5,
        "baseline_rate=1.5 is not allowed: use None (running mean) or a number in (0, 1]",
        ["--baseline", "average", "--baseline-rate", "1.5"],
    ),
    ("trace_reset", "yes", "trace_reset='yes' is not allowed: use True or False", None),
    ("step_rule", "lbfgs", "step_rule='lbfgs' is not allowed: choose one of ['sgd', 'adam', 'rmsprop']", None),
    (
        "step_rule_kwargs",
        {"rho": 0.9},
        "step_rule_kwargs={'rho': 0.9} do not fit step_rule='sgd'",
        ["--step-rule-kwargs", '{"rho": 0.9}'],
    ),
    ("init", "xavier", "init='xavier' is not allowed: choose one of ['ortho', 'default', 'uniform']", None),
    (
        "obs_scale",
        [1.0, 0.0, 1.0, 1.0],
        "obs_scale=[1.0, 0.0, 1.0, 1.0] is not allowed",
        ["--obs-scale", "1", "0", "1", "1"],
    ),
    (
        "net_arch",
        [0],
        "net_arch=[0] is not allowed: it must be a list of positive hidden-layer sizes",
        ["--net-arch", "0"],
    ),
]
_POLICY = ("init", "obs_scale", "net_arch")


def _sb3_kwargs(name, value):
    return {"policy_kwargs": {name: value}} if name in _POLICY else {name: value}


@pytest.mark.parametrize("name, value, message, flags", BAD, ids=[b[0] for b in BAD])
def test_every_entry_point_gives_the_same_message(name, value, message, flags):
    with pytest.raises(ValueError, match=re.escape(message)):
        OLPOMDPOptions(**{name: value})
    with pytest.raises(ValueError, match=re.escape(message)):
        OLPOMDP("MlpPolicy", ENV, **_sb3_kwargs(name, value))
    with pytest.raises(ValueError, match=re.escape(message)):
        FusedOLPOMDP(**{name: value})
    with pytest.raises(ValueError, match=re.escape(message)):
        engine_config(ENV, {}, _sb3_kwargs(name, value))
    if flags is not None:  # the same message, the option named by its flag
        with pytest.raises(UsageError) as err:
            check_arguments(build_parser().parse_args(["--runs", "1", "--episodes", "50", *flags]))
        flag = flags[-2] if name != "obs_scale" else "--obs-scale"
        assert str(err.value).startswith(flag + " "), str(err.value)
        assert message.split(" is not allowed")[-1].split(" do not fit")[-1] in str(err.value)


def test_options_are_frozen_normalised_and_revalidated_on_replace():
    options = OLPOMDPOptions(learning_rate=1e-5, beta=0.999, net_arch=[3], obs_scale=[1, 2, 3, 4])
    assert options.net_arch == (3,) and options.obs_scale == (1.0, 2.0, 3.0, 4.0)
    assert isinstance(options.beta, float) and options.alpha == 1e-5
    with pytest.raises(dataclasses.FrozenInstanceError):
        options.beta = 0.9  # type: ignore[misc]
    with pytest.raises(ValueError, match="beta=-0.5"):
        options.replace(beta=-0.5)
    assert options.changed() == {
        "learning_rate": 1e-5,
        "beta": 0.999,
        "obs_scale": [1.0, 2.0, 3.0, 4.0],
        "net_arch": [3],
    }
    assert options == OLPOMDPOptions(learning_rate=1e-5, beta=0.999, net_arch=(3,), obs_scale=(1, 2, 3, 4))


def test_rule_kwargs_fill_in_the_defaults_and_changed_ones_keep_the_differences():
    adam = OLPOMDPOptions(step_rule="adam", step_rule_kwargs={"beta2": 0.99})
    assert adam.rule_kwargs == {"beta1": 0.9, "beta2": 0.99, "eps": 1e-8}
    assert adam.changed_rule_kwargs == {"beta2": 0.99}
    assert OLPOMDPOptions(step_rule="adam", step_rule_kwargs={"beta1": 0.9}).changed_rule_kwargs is None
    with pytest.raises(ValueError, match=r"beta1 must be a number in \[0, 1\)"):
        OLPOMDPOptions(step_rule="adam", step_rule_kwargs={"beta1": 1.0})


def test_a_schedule_is_an_sb3_option_the_fused_engine_refuses():
    options = OLPOMDPOptions(learning_rate=lambda progress: 1e-3 * progress)
    with pytest.raises(ValueError, match="a constant learning_rate is needed"):
        _ = options.alpha
    with pytest.raises(ValueError, match="the fused engine needs a constant alpha"):
        FusedOLPOMDP(learning_rate=lambda progress: 1e-3)


def test_sb3_kwargs_map_ortho_init_and_policy_kwargs():
    options = OLPOMDPOptions.from_sb3_kwargs({"net_arch": [3], "ortho_init": False}, beta=0.9)
    assert (options.init, options.net_arch, options.beta) == ("default", (3,), 0.9)
    assert OLPOMDPOptions.from_sb3_kwargs({"init": "uniform", "init_scale": 2, "ortho_init": False}).init == "uniform"


def test_a_model_options_build_the_same_fused_learner():
    """OLPOMDP(...).options -> FusedOLPOMDP.from_options: the engine the same arguments give directly."""
    kwargs = dict(
        learning_rate=1e-3,
        beta=0.95,
        baseline="average",
        baseline_rate=0.1,
        trace_reset=True,
        step_rule="rmsprop",
        step_rule_kwargs={"rho": 0.9},
    )
    policy_kwargs = dict(net_arch=[3], init="uniform", init_scale=0.5, obs_scale=[0.05, 0.3, 0.3, 0.3])
    model = OLPOMDP("MlpPolicy", ENV, policy_kwargs=policy_kwargs, **kwargs)
    assert model.options == OLPOMDPOptions(**kwargs, **policy_kwargs)
    from_model = FusedOLPOMDP.from_options(model.options, n_runs=3, seed=4)
    direct = FusedOLPOMDP(n_runs=3, seed=4, **kwargs, **policy_kwargs)
    from_model.learn_steps(700), direct.learn_steps(700)
    for name in direct.state_names:
        np.testing.assert_array_equal(getattr(from_model, name), getattr(direct, name))
    assert from_model.step_rule_kwargs == {"rho": 0.9, "eps": 1e-8} and from_model.net_arch == [3]
