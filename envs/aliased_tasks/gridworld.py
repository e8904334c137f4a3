"""The aliased gridworld of policy-gradient lectures (a row of five cells, two of which look the same), a
Gymnasium env whose best memoryless policy is stochastic."""

from __future__ import annotations

from typing import Any, ClassVar

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from ._checks import check_action, check_render_mode

#: Actions, as Gymnasium's CliffWalking numbers them.
NORTH, EAST, SOUTH, WEST = range(4)
ACTION_NAMES: tuple[str, ...] = ("north", "east", "south", "west")
#: The top row's cells are states 0-4 (west to east); the three cells below cells 0, 2 and 4 are terminal.
N_TOP: int = 5
SKULL_WEST, GOLD, SKULL_EAST = 5, 6, 7
N_STATES: int = 8
TERMINAL: frozenset[int] = frozenset({SKULL_WEST, GOLD, SKULL_EAST})
#: The top-row cell above each bottom cell (south from there enters it); south elsewhere is a wall.
BELOW: dict[int, int] = {0: SKULL_WEST, 2: GOLD, 4: SKULL_EAST}
#: The two grey cells, which give the same observation.
GREY: tuple[int, int] = (1, 3)
#: Reward of a step, and of a step into a skull (instead).
STEP_REWARD: float = -1.0
SKULL_REWARD: float = -10.0
#: Truncation horizon of the registered id ``Aliased/Gridworld-v0``.
MAX_EPISODE_STEPS: int = 100


def gridworld_step(state: int, action: int) -> tuple[int, float]:
    """The next state and the reward of ``action`` in the top-row cell ``state`` (a move into a wall stays put).

    :param state: a top-row cell, 0-4
    :param action: 0 north, 1 east, 2 south, 3 west
    :return: ``(next_state, reward)``
    """
    if action == EAST:
        nxt = min(state + 1, N_TOP - 1)
    elif action == WEST:
        nxt = max(state - 1, 0)
    elif action == SOUTH:
        nxt = BELOW.get(state, state)
    else:  # north: the outer wall
        nxt = state
    return nxt, (SKULL_REWARD if nxt in (SKULL_WEST, SKULL_EAST) else STEP_REWARD)


def walls(state: int) -> tuple[float, float, float, float]:
    """The observation of a cell: 1.0 for each of its sides (north, east, south, west) that is a wall."""
    if state < N_TOP:
        return (1.0, float(state == N_TOP - 1), float(state not in BELOW), float(state == 0))
    return (0.0, 1.0, 1.0, 1.0)  # a bottom cell: open to the north only


class AliasedGridworldEnv(gym.Env[np.ndarray, int]):
    """
    ## Description

    The aliased gridworld used to teach policy gradients (D. Silver's UCL course, lecture 7, "Example: Aliased
    Gridworld"): a row of five cells with three cells below it, gold under the middle one and a skull under
    each end. The agent sees only the walls around its cell, and the two grey cells (1 and 3) have the same
    walls, so a memoryless policy must act alike in both. A deterministic one then goes the same way in both
    grey cells and, from one side, never finds the gold (or jumps onto a skull); the best memoryless policy
    goes east or west at random in the grey cells. It is the partially observable case of Singh, Jaakkola &
    Jordan (1994) in its smallest form.

    ```
    +---+---+---+---+---+
    | 0 | 1 | 2 | 3 | 4 |     1 and 3: grey (observed alike)
    +---+---+---+---+---+
    | X |   | $ |   | X |     X: skull, $: gold (terminal)
    +---+   +---+   +---+
    ```

    ## Action Space

    `Discrete(4)`: 0 north, 1 east, 2 south, 3 west (CliffWalking's numbering). A move into a wall leaves the
    agent where it is (and costs a step): north everywhere, west in cell 0, east in cell 4, south in cells 1
    and 3.

    ## Observation Space

    `Box(0, 1, (4,), float32)`: 1.0 for each side of the cell (north, east, south, west) that is a wall.

    | cell  | observation   |
    |-------|---------------|
    | 0     | (1, 0, 0, 1)  |
    | 1, 3  | (1, 0, 1, 0)  |
    | 2     | (1, 0, 0, 0)  |
    | 4     | (1, 1, 0, 0)  |

    (A bottom cell, seen only as the last observation of an episode, is (0, 1, 1, 1).) `info["state"]` holds
    the true cell (0-4, 5 west skull, 6 gold, 7 east skull) for analysis; a policy must not read it.

    ## Rewards

    -1 per step, including the step onto the gold; a step onto a skull gives -10 instead.

    ## Starting State

    One of the five top-row cells, uniformly.

    ## Episode End

    1. Termination: the agent enters the gold or a skull.
    2. Truncation: the registered id `Aliased/Gridworld-v0` has Gymnasium's `TimeLimit` of
       `max_episode_steps=100` steps (`gym.make(..., max_episode_steps=N)` changes it; the env class itself
       never truncates).

    ## Optimum

    The best memoryless policy goes east in cell 0, south in cell 2, west in cell 4, and east or west with
    probability 1/2 each in the grey cells. With probability p of east in the grey cells (1 - p of west) and
    those end actions, the expected return (infinite horizon) is

        J(p) = -(3 + 4 / (p (1 - p))) / 5,

    maximised by p* = 1/2 with J* = -19/5 = -3.8 (`aliased_tasks.optimum.gridworld_optimum()`). The best
    deterministic memoryless policies score -27/5 = -5.4 (east, or west, in both grey cells, and the skull
    from the end that is then cut off); most others loop until the time limit. Why no other memoryless
    policy does better (`tests/test_aliased_tasks.py` checks each step):

    1. A move into a wall changes nothing but costs a step, so a policy that gives such moves any
       probability is beaten by the one that renormalises over the other moves (the same path, fewer steps).
    2. Cells 0, 2 and 4 each have an observation of their own: with the grey cells' policy fixed, they form
       an MDP, where a deterministic choice is optimal. In cell 2, south (gold, -1) is the best return
       there is. In cell 0 the choice is east or the skull, in cell 4 west or the skull.
    3. With grey policy (p, 1 - p), going on from both ends gives J(p) above; the skull from one end and on
       from the other gives at best -26/5 (p = 2/3 or 1/3), the skull from both ends -34/5.

    The uniformly random policy scores -13.28 (`aliased_tasks.memoryless_return`). With the 100-step limit the
    best return differs from -3.8 by less than 1e-14.

    ## Arguments

    ```python
    >>> import gymnasium as gym
    >>> import aliased_tasks
    >>> env = gym.make("Aliased/Gridworld-v0")
    >>> env = gym.make("Aliased/Gridworld-v0", max_episode_steps=50, render_mode="ansi")

    ```

    | Parameter     | Type        | Default | Description                                            |
    |---------------|-------------|---------|--------------------------------------------------------|
    | `render_mode` | str or None | `None`  | `"ansi"`: `render()` returns the grid as text           |

    ## Version History

    * v0: Initial version.
    """

    metadata: ClassVar[dict[str, Any]] = {"render_modes": ["ansi"], "render_fps": 4}

    def __init__(self, render_mode: str | None = None) -> None:
        self.render_mode = check_render_mode(render_mode, self.metadata["render_modes"])
        self.observation_space = spaces.Box(0.0, 1.0, shape=(4,), dtype=np.float32)
        self.action_space = spaces.Discrete(4)
        self.state: int | None = None

    def _observation(self) -> np.ndarray:
        return np.array(walls(self.state), dtype=np.float32)

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict]:
        super().reset(seed=seed)
        self.state = int(self.np_random.integers(N_TOP))
        return self._observation(), {"state": self.state}

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict]:
        if self.state is None or self.state in TERMINAL:
            raise gym.error.ResetNeeded("Call reset() before step() (and after the episode terminated).")
        self.state, reward = gridworld_step(self.state, check_action(action, 4, "0 (north), 1, 2 or 3 (west)"))
        return self._observation(), reward, self.state in TERMINAL, False, {"state": self.state}

    def render(self) -> str | None:
        if self.render_mode is None:
            gym.logger.warn(
                "You are calling render method without specifying any render mode. "
                'You can specify the render_mode at initialization, e.g. gym.make("Aliased/Gridworld-v0", '
                'render_mode="ansi")'
            )
            return None
        top = "".join("[A]" if s == self.state else ("[.]" if s in GREY else "[ ]") for s in range(N_TOP))
        marks = {SKULL_WEST: "X", GOLD: "$", SKULL_EAST: "X"}
        bottom = "".join(
            (f"[{'A' if self.state == BELOW[c] else marks[BELOW[c]]}]" if c in BELOW else "   ") for c in range(N_TOP)
        )
        return f"{top}\n{bottom}"
