"""``sb3-olpomdp enjoy --gif PATH``: roll out an rl-zoo3-trained agent with ``render_mode="rgb_array"``
and write the frames to an animated GIF (imageio)."""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, cast

from sb3_olpomdp.errors import UsageError, UsageParser
from sb3_olpomdp.harness.spec.expressions import parse_expression

if TYPE_CHECKING:
    import numpy as np
    import numpy.typing as npt


def _parser() -> argparse.ArgumentParser:
    p = UsageParser(prog="sb3-olpomdp enjoy --gif PATH", add_help=False)
    p.add_argument("--algo", default="ppo")
    p.add_argument("--env", default="CartPole-v1")
    p.add_argument("-f", "--folder", default="rl-trained-agents")
    p.add_argument("--exp-id", type=int, default=0)
    p.add_argument("-n", "--n-timesteps", type=int, default=500)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--load-best", action="store_true")
    p.add_argument("--stochastic", action="store_true")
    p.add_argument("--deterministic", action="store_true")
    p.add_argument("--fps", type=int, default=20)
    p.add_argument("--env-kwargs", nargs="+", default=[])
    return p


def record_gif(argv: Sequence[str], gif_path: str) -> Path:
    """Load the agent rl-zoo3's ``enjoy`` would load and write ``n_timesteps`` rendered frames to ``gif_path``.

    Stochastic actions unless ``--deterministic`` (OLPOMDP's policy is stochastic by design).
    """
    import gymnasium as gym
    import imageio.v2 as imageio
    from huggingface_sb3 import EnvironmentName
    from rl_zoo3.utils import ALGOS, get_model_path

    args, _unknown = _parser().parse_known_args(list(argv))
    env_name = EnvironmentName(args.env)
    try:
        _, model_path, _ = get_model_path(args.exp_id, args.folder, args.algo, env_name, args.load_best)
    except (AssertionError, ValueError) as err:
        raise UsageError(f"no trained {args.algo} agent for {args.env} under {args.folder!r}: {err}") from None
    env_kwargs = {}
    for item in args.env_kwargs:
        key, _, value = item.partition(":")
        env_kwargs[key] = parse_expression(key, value)  # rl-zoo3's StoreDict convention, parsed, never executed
    env = gym.make(args.env, render_mode="rgb_array", **env_kwargs)
    model = ALGOS[args.algo].load(model_path, device="cpu")
    obs, _ = env.reset(seed=args.seed)
    # each frame is an RGB array (the env is made with render_mode="rgb_array")
    frames: list[npt.ArrayLike] = [cast("np.ndarray", env.render())]
    for _ in range(args.n_timesteps):
        action, _ = model.predict(obs, deterministic=args.deterministic)
        obs, _, terminated, truncated, _ = env.step(action)
        frames.append(cast("np.ndarray", env.render()))
        if terminated or truncated:
            obs, _ = env.reset()
    env.close()
    out = Path(gif_path)
    out.parent.mkdir(parents=True, exist_ok=True)
    imageio.mimsave(out, frames, duration=1.0 / args.fps, loop=0)
    return out
