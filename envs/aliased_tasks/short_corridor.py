"""Sutton & Barto's short corridor with switched actions (Reinforcement Learning: An Introduction, 2nd ed.,
Example 13.1), a Gymnasium env whose best memoryless policy is stochastic."""

from __future__ import annotations

from typing import Any, ClassVar

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from ._checks import check_action, check_render_mode

#: Number of states: 0, 1, 2 non-terminal (all observed alike), 3 the goal (terminal).
N_STATES: int = 4
GOAL: int = N_STATES - 1
#: The state where the actions are reversed.
SWITCHED_STATE: int = 1
LEFT, RIGHT = 0, 1
#: Reward of every step, including the step into the goal.
STEP_REWARD: float = -1.0
#: Truncation horizon of the registered id ``Aliased/ShortCorridor-v0``.
MAX_EPISODE_STEPS: int = 500


def corridor_step(state: int, action: int) -> int:
    """The state after ``action`` in ``state`` (Example 13.1): right moves +1 and left -1, reversed in state 1;
    left in state 0 stays in state 0.

    :param state: a non-terminal state (0, 1 or 2)
    :param action: 0 (left) or 1 (right)
    :return: the next state (3 is the goal)
    """
    move = 1 if action == RIGHT else -1
    if state == SWITCHED_STATE:
        move = -move
    return max(0, state + move)


class ShortCorridorEnv(gym.Env[np.ndarray, int]):
    """
    ## Description

    The short corridor gridworld with switched actions of Sutton & Barto, *Reinforcement Learning: An
    Introduction*, 2nd ed. (2018), Example 13.1 (Fig. 13.1): a corridor of three non-terminal cells and a goal
    cell. The agent cannot tell the three cells apart (they give the same observation), and in the second cell
    the actions do the opposite of what they do elsewhere. It is the textbook case where the best
    *memoryless* policy is stochastic: every deterministic policy is stuck forever, while one that goes right
    with a well-chosen probability reaches the goal in about 11.66 steps on average. It tests the claim that
    stochastic policy search beats deterministic value-function methods under partial observability
    (Singh, Jaakkola & Jordan, 1994).

    ```
    +---+---+---+---+
    | 0 | 1 | 2 | G |      state 1: left and right are swapped
    +---+---+---+---+
    ```

    ## Action Space

    `Discrete(2)`:

    - 0: left (in state 1: right)
    - 1: right (in state 1: left)

    Left in state 0 bumps into the wall and stays in state 0.

    ## Observation Space

    `Box(0.0, 1.0, (1,), float32)`, always `[1.0]`: the three non-terminal states look the same, so the
    observation carries no information; a policy's output then depends on its biases only. (A constant
    `Box` input is what SB3's policies, DQN, PPO and rl-zoo3 all take as it is; its bounds are [0, 1] rather
    than [1, 1] because Gymnasium's env checker warns on equal bounds at every `gym.make`.)
    `info["state"]` holds the true state (0-3) for analysis; a policy must not read it.

    ## Rewards

    -1 per step, including the step into the goal, so the return is minus the number of steps.

    ## Starting State

    State 0.

    ## Episode End

    1. Termination: the goal (state 3) is reached.
    2. Truncation: the registered id `Aliased/ShortCorridor-v0` has Gymnasium's `TimeLimit` of
       `max_episode_steps=500` steps (`gym.make(..., max_episode_steps=N)` changes it; the env class itself
       never truncates).

    Every deterministic memoryless policy never reaches the goal (always right: 0 -> 1 -> 0 -> ...; always
    left: stuck in 0), so it is truncated with return -500.

    ## Optimum

    The memoryless policy that goes right with probability p has the expected return (minus the expected
    number of steps to the goal; infinite horizon)

        J(p) = (2p - 4) / (p (1 - p)),

    maximised by p* = 2 - sqrt(2) ~ 0.5858 (the root of p^2 - 4p + 2 in (0, 1)) with
    J(p*) = -(6 + 4 sqrt(2)) ~ -11.657 (`aliased_tasks.optimum.short_corridor_optimum()`). The uniformly random
    policy (p = 1/2) scores -12. With the 500-step limit the best return differs from J(p*) by less than 1e-20
    (`tests/test_aliased_tasks.py` bounds it).

    ## Arguments

    ```python
    >>> import gymnasium as gym
    >>> import aliased_tasks
    >>> env = gym.make("Aliased/ShortCorridor-v0")
    >>> env = gym.make("Aliased/ShortCorridor-v0", max_episode_steps=100, render_mode="ansi")

    ```

    | Parameter     | Type        | Default | Description                                            |
    |---------------|-------------|---------|--------------------------------------------------------|
    | `render_mode` | str or None | `None`  | `"ansi"`: `render()` returns the corridor as text       |

    ## Version History

    * v0: Initial version.
    """

    metadata: ClassVar[dict[str, Any]] = {"render_modes": ["ansi"], "render_fps": 4}

    def __init__(self, render_mode: str | None = None) -> None:
        self.render_mode = check_render_mode(render_mode, self.metadata["render_modes"])
        self.observation_space = spaces.Box(0.0, 1.0, shape=(1,), dtype=np.float32)
        self.action_space = spaces.Discrete(2)
        self.state: int | None = None

    def _observation(self) -> np.ndarray:
        return np.ones(1, dtype=np.float32)

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict]:
        super().reset(seed=seed)
        self.state = 0
        return self._observation(), {"state": self.state}

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict]:
        if self.state is None or self.state == GOAL:
            raise gym.error.ResetNeeded("Call reset() before step() (and after the goal is reached).")
        self.state = corridor_step(self.state, check_action(action, self.action_space.n, "0 (left) or 1 (right)"))
        return self._observation(), STEP_REWARD, self.state == GOAL, False, {"state": self.state}

    def render(self) -> str | None:
        if self.render_mode is None:
            gym.logger.warn(
                "You are calling render method without specifying any render mode. "
                'You can specify the render_mode at initialization, e.g. gym.make("Aliased/ShortCorridor-v0", '
                'render_mode="ansi")'
            )
            return None
        cells = ["A" if s == self.state else ("G" if s == GOAL else " ") for s in range(N_STATES)]
        return "|" + "|".join(f" {c} " for c in cells) + "|   (A: agent, G: goal; actions swapped in cell 1)"
