"""`TfsEnv`: one task setting as a Gymnasium environment, stepping exactly as a `tfs bench` trial."""

from __future__ import annotations

import gymnasium as gym
import numpy as np

from tfs_cli.bench.rollout import CameraPool
from tfs_cli.config import load_preset
from tfs_cli.envs.episode import EnvEpisode
from tfs_cli.envs.spaces import action_space, observation_space
from tfs_cli.errors import TfsError
from tfs_cli.sim.sensors.camera import Camera
from tfs_cli.sim.tasks.spec import load_task_spec

SEEDS = 2**31      # reset() without a seed draws the episode's from [0, SEEDS)


class TfsEnv(gym.Env):
    """A task setting (name or task YAML) under a preset (name or YAML path, plus `dotted.key=value`
    overrides). `reset(seed=s)` starts bench seed s's trial; each step runs one 30 Hz frame with a
    7-D action; the reward is the completion score's increase, so an episode's return is its score.
    `rgb=False` leaves the wrist image out of the observation (and renders nothing for it);
    `render_mode="rgb_array"` renders the third-person view at the preset's `render` size."""

    metadata = {"render_modes": ["rgb_array"], "render_fps": 30}

    def __init__(self, setting: str, preset: str = "cpu", overrides: list[str] | tuple[str, ...] = (),
                 rgb: bool = True, render_mode: str | None = None):
        if render_mode not in (None, *self.metadata["render_modes"]):
            raise TfsError(f"render_mode {render_mode!r}: use rgb_array or None")
        self.config = load_preset(preset, list(overrides))
        self.task_spec = load_task_spec(setting)
        sim = self.config["sim"]
        self.metadata = self.metadata | {"render_fps": sim["rates"]["frame_hz"]}
        self.observation_space = observation_space(sim, rgb)
        self.action_space = action_space()
        self.rgb, self.render_mode = rgb, render_mode
        self.cameras = CameraPool(sim["camera"]["width"], sim["camera"]["height"]) if rgb else None
        self.overview: Camera | None = None
        self.episode: EnvEpisode | None = None

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        """Start the trial of `seed` (None: one drawn from `np_random`); returns (observation, info)."""
        super().reset(seed=seed)
        if seed is None:
            seed = int(self.np_random.integers(SEEDS))
        self.episode = EnvEpisode(self.task_spec, self.config["sim"], seed, self.rgb, self.cameras)
        return self.episode.observation, self.episode.info()

    def step(self, action: np.ndarray):
        """(observation, reward, terminated, truncated, info) after one frame of `action` (7,)."""
        episode = self.episode
        reward = episode.step(action)
        return episode.observation, reward, episode.terminated, episode.truncated, episode.info()

    def render(self) -> np.ndarray | None:
        """The third-person view (H, W, 3) uint8 of the current state, with `render_mode="rgb_array"`."""
        if self.render_mode is None:
            return None
        cell, view = self.episode.row.loop.cell, self.config["render"]
        if self.overview is None:
            self.overview = Camera(cell, view["width"], view["height"], camera="overview", skybox=True)
        elif self.overview.cell is not cell:                # a new episode
            self.overview.use(cell)
        return self.overview.render()

    def close(self) -> None:
        if self.cameras is not None:
            self.cameras.close()
        if self.overview is not None:
            self.overview.close()
            self.overview = None
