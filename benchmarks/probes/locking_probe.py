"""Where a Locking policy misses: per trial, the bulb's lowest pin height above the socket floor,
and at that moment the bulb axis's horizontal offset from the socket axis and the pin-yaw error
(mod 180°, the two pins are symmetric). Reads the simulator's privileged state every frame of
the same rollout `tfs bench` runs (seeds seed_base + k).

    python benchmarks/probes/locking_probe.py runs/policy/tacforesight/locking [--trials 6]

Reference: the base seats when its axis is within 1.5 mm of the socket's (radius 15 mm in a
16.5 mm bore); the pins ride 3.5–8.5 mm above the floor in the channel; the wall is 25 mm tall.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from probe_rollout import probe_rollout
from tfs_cli.sim.tasks.locking import wrap


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("policy", type=Path, help="a Locking checkpoint folder")
    parser.add_argument("--trials", type=int, default=6)
    parser.add_argument("--preset", default="cpu")
    args = parser.parse_args()
    lowest: dict[int, tuple[float, float, float]] = {}      # seed -> (pin height, offset, yaw error)

    def measure(row):
        task, data = row.task, row.task.cell.data
        origin, _ = task.socket_pose()
        height = min(data.geom_xpos[p][2] for p in task.pins) - origin[2] - 0.004
        if height < lowest.get(row.outcome.result.seed, (np.inf,))[0]:
            twist, _ = task.pin_state()
            offset = float(np.hypot(*(data.xpos[task.bulb_body][:2] - origin[:2])))
            lowest[row.outcome.result.seed] = (height, offset, float(np.degrees(wrap(2 * twist) / 2)))

    outcomes = probe_rollout(args.policy, "locking", args.trials, args.preset, measure)
    print(f"{'seed':>7}{'score':>7}{'lowest pin (mm)':>17}{'axis offset (mm)':>18}{'yaw error (deg)':>17}")
    for out in outcomes:
        height, offset, yaw = lowest[out.result.seed]
        print(f"{out.result.seed:>7}{out.result.score:>7.2f}{1000 * height:>17.1f}{1000 * offset:>18.1f}{yaw:>+17.1f}")


if __name__ == "__main__":
    main()
