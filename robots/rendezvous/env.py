"""``tmarl/Rendezvous-v0``: seed 000's two-robot rendezvous as a Gymnasium env on pymunk.

Two circular dynamic bodies on a frictionless plane without gravity; each step applies both
robots' forces for ``substeps`` fixed pymunk steps (T = 0.4 s in all). The viscous damping is
pymunk's ``space.damping`` (see ``robots.rendezvous.dynamics`` for why this makes the pymunk
bodies follow the closed-form model exactly). The robots share a collision group, so they
pass through each other: both must end on the origin, and the seed models no collisions.

Action: ``MultiDiscrete([25, 25])``, one force index per robot (``RendezvousModel.forces``);
with ``action="force"``, a ``Box`` (2, 2) of each robot's force (N) within the force levels.
Observation: [x1, y1, vx1, vy1, x2, y2, vx2, vy2], float64, clipped to the bounds (the state
never leaves them, by the config's validation). Reward: the team reward of
``robots.rendezvous.dynamics``. Terminated when both robots have arrived; truncated after
``max_steps`` steps.

``info``: ``arrived`` (per robot), ``arrival_step`` (the step a robot arrived, -1 before),
``distance`` (m, per robot), ``steps``.
"""

from __future__ import annotations

import math
from dataclasses import replace
from typing import Any

import gymnasium as gym
import numpy as np
import pymunk
from gymnasium import spaces

from controllers.errors import ConfigError
from robots.rendezvous.config import RendezvousConfig
from robots.rendezvous.dynamics import RendezvousModel
from robots.reset_options import start_option


class RendezvousEnv(gym.Env):
    """Both robots driven by force; see the module docstring. ``reset(options={"start": s})`` overrides the start."""

    metadata = {"render_modes": [], "render_fps": 2.5}

    def __init__(self, config: RendezvousConfig | None = None, **overrides: Any) -> None:
        self.config = replace(config or RendezvousConfig(), **overrides)
        self.model = RendezvousModel(self.config)
        high = self.config.state_high()
        self.observation_space = spaces.Box(-high, high, dtype=np.float64)
        n = self.model.n_actions
        if self.config.action == "force":
            levels = self.config.force_levels
            self.action_space = spaces.Box(min(levels), max(levels), (2, 2), dtype=np.float64)
        else:
            self.action_space = spaces.MultiDiscrete([n, n])
        self._space = pymunk.Space()
        self._space.gravity = (0.0, 0.0)
        self._space.damping = math.exp(-self.config.damping / self.config.mass)
        self._bodies: list[pymunk.Body] = []
        group = pymunk.ShapeFilter(group=1)
        for _ in range(2):
            body = pymunk.Body(self.config.mass, math.inf)
            shape = pymunk.Circle(body, self.config.robot_radius)
            shape.filter = group
            self._space.add(body, shape)
            self._bodies.append(body)
        self._arrival = [-1, -1]
        self._steps = 0
        self._over = True

    @property
    def state(self) -> np.ndarray:
        """The exact 8-dim state of the pymunk bodies."""
        return np.array([c for b in self._bodies for c in (*b.position, *b.velocity)], dtype=float)

    def set_state(self, state: np.ndarray) -> None:
        for body, s in zip(self._bodies, np.asarray(state, dtype=float).reshape(2, 4)):
            body.position = (float(s[0]), float(s[1]))
            body.velocity = (float(s[2]), float(s[3]))

    def reset(self, *, seed: int | None = None, options: dict | None = None) -> tuple[np.ndarray, dict]:
        super().reset(seed=seed)
        start = start_option(options)
        if start is not None:
            start = self.config.check_state(start, "start")
        elif self.config.random_start:
            start = self._random_start()
        else:
            start = self.config.start
        state = np.array(start, dtype=float).reshape(2, 4)
        arrived = self.model.in_goal(state)
        state[arrived, 2:] = 0.0  # a robot starting in the goal is docked at once, as in the model
        self.set_state(state)
        self._arrival = [0 if a else -1 for a in arrived]
        self._steps = 0
        self._over = bool(arrived.all())
        return self._observe(), self._info()

    def _random_start(self) -> np.ndarray:
        bx, by = self.config.bounds  # type: ignore[misc]
        v = self.config.random_speed
        lo = np.array([-bx, -by, -v, -v])
        s = self.np_random.uniform(lo, -lo, size=(2, 4))
        return s.ravel()

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict]:
        if self.config.action == "force":
            forces = np.asarray(action, dtype=float)
            space = self.action_space
            slack = 1e-9 * (space.high - space.low)  # an interpolated force may miss a bound by rounding
            if forces.shape != (2, 2) or not np.all((forces >= space.low - slack) & (forces <= space.high + slack)):
                raise ValueError(
                    f"action: must be two robots' (fx, fy) in [{space.low.min():g}, {space.high.max():g}] N, "
                    f"shape (2, 2), got {action!r}"
                )
            return self._apply_forces(np.clip(forces, space.low, space.high))
        acts = np.asarray(action)
        if acts.shape != (2,) or not self.action_space.contains(acts.astype(np.int64)):
            raise ValueError(f"action: must be two force indices in [0, {self.model.n_actions - 1}], got {action!r}")
        return self._apply_forces(self.model.forces[acts.astype(np.intp)])

    def _apply_forces(self, forces: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict]:
        """A step with (2, 2) forces (N): the force action, or the index action's forces."""
        if self._over:
            raise RuntimeError("step: the episode is over (or never began); call reset() first")
        forces = np.asarray(forces, dtype=float)
        if forces.shape != (2, 2) or not np.all(np.isfinite(forces)):
            raise ConfigError("forces", f"must be a finite (2, 2) array, got {forces!r}")
        cfg = self.config
        before = self.model.in_goal(self.state.reshape(2, 4))
        bounds = self.model.bounds
        for _ in range(cfg.substeps):
            for body, f, docked in zip(self._bodies, forces, before):
                body.force = (0.0, 0.0) if docked else (float(f[0]), float(f[1]))
            self._space.step(cfg.dt)
            for body in self._bodies:
                p, v = np.array(body.position), np.array(body.velocity)
                if np.any(np.abs(p) >= bounds):
                    p, v = self.model.wall(p[None], v[None])
                    body.position, body.velocity = tuple(p[0]), tuple(v[0])
        after = self.model.in_goal(self.state.reshape(2, 4))
        for i, body in enumerate(self._bodies):
            if before[i]:
                body.velocity = (0.0, 0.0)
            elif after[i]:
                body.velocity = (0.0, 0.0)
                self._arrival[i] = self._steps + 1
        self._steps += 1
        arrived = before | after
        reward = 0.0 if before.all() else -1.0 - cfg.sync_penalty * float(arrived[0] != arrived[1])
        terminated = bool(arrived.all())
        truncated = not terminated and self._steps >= cfg.max_steps
        self._over = terminated or truncated
        return self._observe(), reward, terminated, truncated, self._info()

    def _observe(self) -> np.ndarray:
        high = self.observation_space.high
        return np.clip(self.state, -high, high)

    def _info(self) -> dict:
        s = self.state.reshape(2, 4)
        return {
            "arrived": [a >= 0 for a in self._arrival],
            "arrival_step": list(self._arrival),
            "distance": [float(d) for d in np.hypot(s[:, 0], s[:, 1])],
            "steps": self._steps,
            "positions": s[:, :2].tolist(),  # [[x1, y1], [x2, y2]], m: for recordings and plots
            "velocities": s[:, 2:].tolist(),  # m/s
        }
