"""OLPOMDP's built-in step rules against ``torch.optim`` optimizers taking the same steps, side by side.

    python benchmarks/torch_optimizers.py [--steps 5000] [--repeats 3] [--net 64 64]

Every contender learns CartPole-v1 (one env, ``MlpPolicy`` with the closed-form score) for ``--steps`` env
steps from the same seed, ``--repeats`` times in turn in this one process; the best wall time of each is
printed as microseconds per step and as a ratio to the built-in rule it equals (``th.optim.SGD`` to
``step_rule="sgd"``, and so on). The env and the score cost the same in every contender, so the ratio's
excess over 1 is the optimizer's own cost per step.
"""

from __future__ import annotations

import argparse
import time

import torch as th

from sb3_olpomdp import OLPOMDP
from sb3_olpomdp.harness.run.machine import cpu_name

CONTENDERS = {
    "sgd": dict(step_rule="sgd"),
    "th.optim.SGD": dict(policy_kwargs=dict(optimizer_class=th.optim.SGD)),
    "adam": dict(step_rule="adam"),
    "th.optim.Adam": dict(policy_kwargs=dict(optimizer_class=th.optim.Adam, optimizer_kwargs=dict(eps=1e-8))),
    "rmsprop": dict(step_rule="rmsprop"),
    "th.optim.RMSprop": dict(policy_kwargs=dict(optimizer_class=th.optim.RMSprop)),
    "th.optim.Adagrad": dict(policy_kwargs=dict(optimizer_class=th.optim.Adagrad)),
    "th.optim.AdamW": dict(policy_kwargs=dict(optimizer_class=th.optim.AdamW)),
}
#: The built-in rule each torch optimizer is compared with
BUILTIN = {
    "th.optim.SGD": "sgd",
    "th.optim.Adam": "adam",
    "th.optim.RMSprop": "rmsprop",
    "th.optim.Adagrad": "sgd",
    "th.optim.AdamW": "adam",
}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--steps", type=int, default=5000)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--net", type=int, nargs="+", default=[64, 64])
    args = parser.parse_args()
    th.set_num_threads(1)
    best = dict.fromkeys(CONTENDERS, float("inf"))
    for _ in range(args.repeats):
        for name, kwargs in CONTENDERS.items():
            kwargs = dict(kwargs)
            policy_kwargs = dict(kwargs.pop("policy_kwargs", {}), net_arch=args.net)
            model = OLPOMDP(
                "MlpPolicy", "CartPole-v1", learning_rate=1e-3, policy_kwargs=policy_kwargs, seed=0, **kwargs
            )
            start = time.perf_counter()
            model.learn(args.steps)
            best[name] = min(best[name], time.perf_counter() - start)
    print(f"CPU: {cpu_name()}; torch {th.__version__}, 1 thread; CartPole-v1, net_arch={args.net}, {args.steps} steps")
    for name, seconds in best.items():
        ratio = f"  {seconds / best[BUILTIN[name]]:.2f}x {BUILTIN[name]}" if name in BUILTIN else ""
        print(f"{name:>18}: {1e6 * seconds / args.steps:7.1f} us/step{ratio}")


if __name__ == "__main__":
    main()
