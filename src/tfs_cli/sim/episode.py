"""Record one expert episode of a task setting: the recorder a `tfs collect` worker runs."""

from __future__ import annotations

import numpy as np

from tfs_cli import __version__
from tfs_cli.data.episode import ACTION_ABS_NAMES, ACTION_NAMES, SCHEMA_VERSION, Episode
from tfs_cli.sim.actions import action_from_command
from tfs_cli.sim.cell import Cell
from tfs_cli.sim.loop import STATE_NAMES, EpisodeLoop, Recording, SimulationUnstable
from tfs_cli.sim.registry import make_expert, make_task
from tfs_cli.sim.sensors.camera import Camera


class Recorder:
    """Records episodes of one task setting; keeps one wrist camera (GL context) across them."""

    def __init__(self, spec: dict, sim_cfg: dict, rgb: bool = True):
        self.spec, self.sim_cfg, self.rgb = spec, sim_cfg, rgb
        self.camera: Camera | None = None

    def record(self, seed: int) -> Episode:
        """Run the scripted expert on the episode drawn for `seed` until it finishes or times out."""
        sim_cfg = self.sim_cfg
        frame_hz = sim_cfg["rates"]["frame_hz"]
        task = make_task(self.spec, seed)
        cell = Cell.build(sim_cfg, task.add_objects)
        task.bind(cell)
        if self.rgb:
            if self.camera is None:
                self.camera = Camera(cell, sim_cfg["camera"]["width"], sim_cfg["camera"]["height"])
            else:
                self.camera.use(cell)
        loop = EpisodeLoop(cell, sim_cfg, seed=seed, camera=self.camera if self.rgb else None)
        task.reset(loop)
        expert = make_expert(task, frame_hz)
        recording = Recording()
        actions, targets, poses, progress, stages = [], [], [], [], []
        failure = None
        for _ in range(task.horizon_frames):
            task.before_frame(loop)
            frame = loop.observe()
            pos, rot, width = expert.act(frame)
            poses.append(task.object_poses())
            try:
                loop.advance(pos, rot, width)
            except SimulationUnstable as exc:      # recorded as a failure with its reason
                poses.pop()
                failure = f"unstable simulation: {exc}"
                break
            actions.append(action_from_command(pos, rot, width, frame.state))
            targets.append(np.r_[pos, rot[:, 0], rot[:, 1], width])
            task.after_frame(loop)
            recording.frames.append(frame)
            progress.append(task.score)
            stages.append(task.stage)
            if expert.done:
                break
        arrays = recording.stack()
        arrays.update({"action": np.array(actions), "action_abs": np.array(targets),
                       "privileged/object_poses": np.array(poses), "privileged/progress": np.array(progress),
                       "privileged/stage": np.array(stages)})
        attrs = {
            "schema_version": SCHEMA_VERSION, "tfs_version": __version__, "task": self.spec["name"],
            "task_type": self.spec["type"], "setting": self.spec["setting"], "seed": seed,
            "success": bool(task.success) and failure is None, "score": float(task.score), "stage": int(task.stage),
            "failure": failure or "",
            "events": [e.as_dict() for e in task.events], "frame_hz": frame_hz,
            "wrench_hz": sim_cfg["rates"]["wrench_hz"], "frames": len(recording.frames),
            "duration_s": len(recording.frames) / frame_hz, "sim": sim_cfg, "task_params": task.params,
            "estimate_error": getattr(expert, "estimate_error", {}),
            "expert_finished": bool(expert.done), **task.extra_attrs(),
        }
        names = {"obs/state": list(STATE_NAMES), "action": ACTION_NAMES, "action_abs": ACTION_ABS_NAMES,
                 "privileged/object_poses": task.object_names,
                 "obs/wrench": ["fx", "fy", "fz", "tx", "ty", "tz"]}
        return Episode(arrays, attrs, names)
