"""Pygame rendering of the target-following arena (``rgb_array`` and ``human`` modes).

pygame is imported lazily, so the env works without it until something is rendered.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np
from gymnasium.error import DependencyNotInstalled

from .dynamics import ARENA_HALF_WIDTH, TARGET_RADIUS

if TYPE_CHECKING:  # pygame is imported when something is rendered
    import pygame

#: The drawn window covers ``[-VIEW_HALF_WIDTH, VIEW_HALF_WIDTH]^2`` in world units.
VIEW_HALF_WIDTH: float = 25.0

_BACKGROUND = (235, 242, 250)
_GRID = (205, 215, 228)
_BORDER = (90, 100, 120)
_TARGET = (220, 60, 60)
_VEHICLE = (30, 80, 200)
_HEADING = (250, 200, 30)
_TRAIL = (120, 150, 220)


def _import_pygame():
    try:
        import pygame
    except ImportError as exc:  # pragma: no cover - depends on the environment
        raise DependencyNotInstalled('pygame is not installed, run `pip install "sb3-olpomdp[render]"`') from exc
    return pygame


class ArenaRenderer:
    """Draws the arena, the target circle, the vehicle pose/heading and its trail.

    ``render_mode="rgb_array"`` returns an ``(H, W, 3)`` uint8 image; ``"human"`` shows a pygame
    window ticking at ``render_fps``.
    """

    def __init__(self, render_mode: str, render_fps: int = 10, size: int = 500) -> None:
        self.render_mode = render_mode
        self.render_fps = render_fps
        self.size = size
        self.scale = size / (2.0 * VIEW_HALF_WIDTH)
        self._screen: pygame.Surface | None = None
        self._clock: pygame.time.Clock | None = None
        self._pygame: Any = None  # the pygame module, once imported

    def _to_pixels(self, x: float, y: float) -> tuple[int, int]:
        # world y points up; screen y points down
        px = (x + VIEW_HALF_WIDTH) * self.scale
        py = (VIEW_HALF_WIDTH - y) * self.scale
        return round(px), round(py)

    # -- drawing ------------------------------------------------------------------------
    def render(
        self,
        state: Iterable[float],
        target: Iterable[float],
        trail: Sequence[tuple[float, float]] = (),
    ) -> np.ndarray | None:
        """Draw one frame; returns the RGB array in ``rgb_array`` mode, else ``None``.

        ``state`` is ``[x, y, psi, ...]``, ``target`` is ``(tx, ty)`` and ``trail`` the recent
        ``(x, y)`` positions, oldest first.
        """
        pygame = self._pygame or _import_pygame()
        self._pygame = pygame
        if self._screen is None:
            if self.render_mode == "human":
                pygame.init()
                pygame.display.init()
                pygame.display.set_caption("URIS target following")
                self._screen = pygame.display.set_mode((self.size, self.size))
            else:
                self._screen = pygame.Surface((self.size, self.size))
        if self._clock is None:
            self._clock = pygame.time.Clock()

        x, y, psi = (float(v) for v in list(state)[:3])
        tx, ty = (float(v) for v in target)
        surf = pygame.Surface((self.size, self.size))
        surf.fill(_BACKGROUND)

        # grid every 5 units inside the start region, and its border [-20, 20]^2
        step = 5.0
        n = int(ARENA_HALF_WIDTH // step)
        for k in range(-n, n + 1):
            c = k * step
            pygame.draw.line(surf, _GRID, self._to_pixels(c, -ARENA_HALF_WIDTH), self._to_pixels(c, ARENA_HALF_WIDTH))
            pygame.draw.line(surf, _GRID, self._to_pixels(-ARENA_HALF_WIDTH, c), self._to_pixels(ARENA_HALF_WIDTH, c))
        top_left = self._to_pixels(-ARENA_HALF_WIDTH, ARENA_HALF_WIDTH)
        side = round(2 * ARENA_HALF_WIDTH * self.scale)
        pygame.draw.rect(surf, _BORDER, pygame.Rect(top_left[0], top_left[1], side, side), width=2)

        # trail of recent positions
        if len(trail) >= 2:
            pygame.draw.lines(surf, _TRAIL, False, [self._to_pixels(px, py) for px, py in trail], width=2)

        # vehicle: a disc (URIS is a sphere) with a triangle pointing along the heading
        radius = 0.8
        pygame.draw.circle(surf, _VEHICLE, self._to_pixels(x, y), max(3, round(radius * self.scale)))
        nose = (x + 2.2 * radius * math.cos(psi), y + 2.2 * radius * math.sin(psi))
        left = (x + 0.7 * radius * math.cos(psi + 2.0), y + 0.7 * radius * math.sin(psi + 2.0))
        right = (x + 0.7 * radius * math.cos(psi - 2.0), y + 0.7 * radius * math.sin(psi - 2.0))
        pygame.draw.polygon(surf, _HEADING, [self._to_pixels(*p) for p in (nose, left, right)])

        # target circle of radius TARGET_RADIUS, drawn last so it stays visible
        target_px = self._to_pixels(tx, ty)
        pygame.draw.circle(surf, _TARGET, target_px, max(2, round(TARGET_RADIUS * self.scale)), width=2)
        pygame.draw.circle(surf, _TARGET, target_px, 2)

        self._screen.blit(surf, (0, 0))
        if self.render_mode == "human":
            pygame.event.pump()
            self._clock.tick(self.render_fps)
            pygame.display.flip()
            return None
        return np.transpose(np.array(pygame.surfarray.pixels3d(self._screen), dtype=np.uint8), axes=(1, 0, 2))

    def close(self) -> None:
        """Close the window (if any) and release pygame."""
        if self._screen is not None and self._pygame is not None and self.render_mode == "human":
            self._pygame.display.quit()
            self._pygame.quit()
        self._screen = None
        self._clock = None
