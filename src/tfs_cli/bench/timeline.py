"""What a trial did over time, and why it failed, from its record alone.

`Timeline` samples a running trial every 1/`bench.timeline_hz` s (and at its last frame): the task's
completion score (progress, 0–1), the stages reached, whether the held object touches anything but the
robot (`Task.held_contact`) and the TCP speed (mm/s, over the last sample interval). It travels in the
record as columns (`timeline`), a few kB per trial, so `tfs report` draws progress and failure figures
without any checkpoint.

`tfs_cli.trials.failure_class` names how a trial ended from its record (docs/benchmark.md#failure-classes),
the first rule that holds:

| class | rule |
|---|---|
| success | the trial succeeded |
| error | it ended on anything but the horizon (an error, a NaN, the policy finishing without success) |
| no_contact | the held object never touched anything |
| stalled_before_trigger | a perturbation setting whose perturbation never fired: the policy never reached its trigger |
| lost_contact | the held object touched nothing in the last `stall_s` seconds, having touched before |
| stalled | in contact, but the progress did not rise in the last `stall_s` seconds |
| slow | the progress was still rising when the horizon came: it ran out of time |

A record without a timeline (written before it existed) is classed as far as its fields allow: `success`,
`error`, `stalled_before_trigger`, else `timeout`.
"""

from __future__ import annotations

import numpy as np


class Timeline:
    """Samples of one trial at `hz` (a divisor of `frame_hz`): call `sample` after every frame."""

    def __init__(self, hz: int, frame_hz: int, tcp_position: np.ndarray):
        if frame_hz % hz:
            raise ValueError(f"bench.timeline_hz {hz} must divide the frame rate {frame_hz}")
        self.every, self.hz, self.frame_hz = frame_hz // hz, hz, frame_hz
        self.progress: list[float] = []
        self.stage: list[int] = []
        self.contact: list[int] = []
        self.speed: list[int] = []
        self._position = np.array(tcp_position, float)      # m, at the last sample (or the start)
        self._frames_since = 0

    def sample(self, frame: int, task, last: bool = False) -> None:
        """Frame `frame` (the count of frames run) of `task` has ended; record it when due or when it is the
        trial's `last` (the TCP is read only then)."""
        self._frames_since += 1
        if frame % self.every and not last:
            return
        tcp_position = task.cell.tcp_pose()[0]
        speed = 1000.0 * float(np.linalg.norm(tcp_position - self._position)) * self.frame_hz / self._frames_since
        self._position, self._frames_since = np.array(tcp_position, float), 0
        self.progress.append(round(float(task.score), 4))
        self.stage.append(int(task.stage))
        self.contact.append(int(task.held_contact()))
        self.speed.append(int(round(speed)))

    def as_record(self) -> dict:
        return {"hz": self.hz, "every_frames": self.every, "progress": self.progress, "stage": self.stage,
                "contact": self.contact, "speed_mm_s": self.speed}
