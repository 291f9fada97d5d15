"""`TfsVectorEnv`: the bench's lockstep batch as a `gymnasium.vector.VectorEnv`.

`num_envs` trials of one setting in one process, each with its own task, cell, loop and noise
streams, stepped together; the observation is the one `tfs bench` stacks for a batched `act()`.
`reset(seed=s)` starts seeds s, s + 1, …: with the bench's seed base, the block of trials
0 … num_envs − 1. Autoreset is disabled, as in the bench: a row that ended is no longer
simulated and keeps returning its last observation, reward 0 and its end flags, until
`reset(options={"reset_mask": mask})` restarts it. For autoresetting batches use
`gymnasium.make_vec(..., vectorization_mode="sync" | "async")` over the single env.
"""

from __future__ import annotations

import numpy as np
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from tfs_cli.bench.rollout import CameraPool, stack_observations
from tfs_cli.config import load_preset
from tfs_cli.envs.env import SEEDS
from tfs_cli.envs.episode import EnvEpisode
from tfs_cli.envs.spaces import action_space, observation_space
from tfs_cli.sim.tasks.spec import load_task_spec


class TfsVectorEnv(VectorEnv):
    """`num_envs` rows of a task setting under a preset (arguments as `TfsEnv`'s)."""

    metadata = {"autoreset_mode": AutoresetMode.DISABLED}

    def __init__(self, setting: str, num_envs: int = 1, preset: str = "cpu",
                 overrides: list[str] | tuple[str, ...] = (), rgb: bool = True):
        self.config = load_preset(preset, list(overrides))
        self.task_spec = load_task_spec(setting)
        sim = self.config["sim"]
        self.num_envs, self.rgb = num_envs, rgb
        self.single_observation_space = observation_space(sim, rgb)
        self.single_action_space = action_space()
        self.observation_space = batch_space(self.single_observation_space, num_envs)
        self.action_space = batch_space(self.single_action_space, num_envs)
        self.cameras = CameraPool(sim["camera"]["width"], sim["camera"]["height"]) if rgb else None
        self.episodes: list[EnvEpisode] = []

    def reset(self, *, seed: int | list[int | None] | None = None, options: dict | None = None):
        """Start rows (all, or those of `options["reset_mask"]`): row i gets seed + i, seed[i], or
        one drawn from `np_random` (None); returns the batch's (observations, infos)."""
        super().reset(seed=seed if isinstance(seed, int) else None)
        if seed is None or isinstance(seed, int):
            seeds = [None if seed is None else seed + i for i in range(self.num_envs)]
        else:
            seeds = list(seed)
        mask = (options or {}).get("reset_mask", np.ones(self.num_envs, bool))
        episodes = self.episodes or [None] * self.num_envs
        for i in np.flatnonzero(mask):
            row_seed = int(self.np_random.integers(SEEDS)) if seeds[i] is None else seeds[i]
            episodes[i] = EnvEpisode(self.task_spec, self.config["sim"], row_seed, self.rgb, self.cameras, index=i)
        self.episodes = episodes
        return self._observations(), self._infos()

    def step(self, actions: np.ndarray):
        """One frame of every running row with its action of `actions` (num_envs, 7)."""
        actions = np.asarray(actions).reshape(self.num_envs, 7)
        rewards = np.array([e.step(a) for e, a in zip(self.episodes, actions, strict=True)])
        terminated = np.array([e.terminated for e in self.episodes])
        truncated = np.array([e.truncated for e in self.episodes])
        return self._observations(), rewards, terminated, truncated, self._infos()

    def _observations(self) -> dict[str, np.ndarray]:
        rows = [e.row for e in self.episodes]
        return stack_observations(rows, rows[0].observation)

    def _infos(self) -> dict:
        infos: dict = {}
        for i, episode in enumerate(self.episodes):
            infos = self._add_info(infos, episode.info(), i)
        return infos

    def close_extras(self, **kwargs) -> None:
        if self.cameras is not None:
            self.cameras.close()
