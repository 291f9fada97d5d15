"""Where an Adjustment policy fails: per trial, stage 1 (upright) — the smallest tube tilt
reached while held and whether the tube ever touched the fixture; stage 2 (insertion, after
upright) — the tube end's lowest height above the rack's rim and, while it is within 10 mm
above the rim, its smallest horizontal offset from the hole's centre, with the tilt then.
Reads the simulator's privileged state every frame of the same rollout `tfs bench` runs
(seeds seed_base + k).

    python benchmarks/probes/adjustment_probe.py runs/policy/tacforesight/adjustment [--trials 20]

Reference: stage 1 needs |tilt| ≤ 3° for 0.5 s; the tube (16 mm square) enters the 17 mm hole
when its end is within 0.5 mm of the centre on both axes and it is upright.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from probe_rollout import probe_rollout
from tfs_cli.sim.tasks.adjustment import rot_z


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("policy", type=Path, help="an Adjustment checkpoint folder")
    parser.add_argument("--trials", type=int, default=20)
    parser.add_argument("--preset", default="cpu")
    parser.add_argument("--setting", default="adjustment")
    args = parser.parse_args()
    stats: dict[int, dict] = {}

    def measure(row):
        task, data, m = row.task, row.task.cell.data, row.task.cell.model
        s = stats.setdefault(row.outcome.result.seed, {"tilt": np.inf, "touched": False, "height": np.inf,
                                                "offset": np.inf, "offset_tilt": np.nan})
        held = np.linalg.norm(data.geom_xpos[task.tube_geom] - task.cell.tcp_pose()[0]) < 0.04
        tilt = abs(np.degrees(task.tilt()))
        if held:
            s["tilt"] = min(s["tilt"], tilt)
        fixture = m.geom("fixture").id
        for c in data.contact[:data.ncon]:
            if {c.geom1, c.geom2} == {task.tube_geom, fixture}:
                s["touched"] = True
        if task.stage_reached >= 1:
            rim, yaw = task.rack_pose()
            rel = rot_z(yaw).T @ (task.tube_end() - rim)
            s["height"] = min(s["height"], rel[2])
            offset = float(max(abs(rel[0]), abs(rel[1])))
            if rel[2] < 0.01 and offset < s["offset"]:
                s["offset"], s["offset_tilt"] = offset, tilt

    outcomes = probe_rollout(args.policy, args.setting, args.trials, args.preset, measure)
    print(f"{'seed':>7}{'score':>7}{'min tilt (deg)':>16}{'touched':>9}{'lowest end (mm)':>17}"
          f"{'offset near rim (mm)':>22}{'tilt then (deg)':>17}")
    for out in outcomes:
        s = stats[out.result.seed]
        print(f"{out.result.seed:>7}{out.result.score:>7.2f}{s['tilt']:>16.1f}{'yes' if s['touched'] else 'no':>9}"
              f"{1000 * s['height']:>17.1f}{1000 * s['offset']:>22.1f}{s['offset_tilt']:>17.1f}")


if __name__ == "__main__":
    main()
