"""`tfs sim render` and `tfs sim probe`."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import numpy as np
import typer
from rich.console import Console
from rich.table import Table

from tfs_cli.cli.common import Overrides, Preset, Seed
from tfs_cli.config import load_preset
from tfs_cli.errors import TfsError

app = typer.Typer(no_args_is_help=True, help="The simulated cell: render it, probe its sensors.")


def _out_file(out: Path, suffixes: tuple[str, ...]) -> Path:
    if out.suffix.lower() not in suffixes:
        raise TfsError(f"--out {out} must end in {' or '.join(suffixes)}")
    if out.exists() and out.is_dir():
        raise TfsError(f"--out {out} is a folder: give a file name such as {out / 'cell.png'}")
    return out


@app.command("render", help="Render the cell or a task scene: a third-person view beside the wrist camera.")
def render(
    out: Annotated[Path, typer.Option("--out", help="Image to write (.png or .pdf).")] = Path("cell.png"),
    preset: Preset = "cpu",
    overrides: Overrides = None,
    settle_frames: Annotated[int, typer.Option("--settle-frames", min=0,
                                               help="Frames simulated before the picture.")] = 15,
    task: Annotated[str, typer.Option("--task",
                                      help="Render a task scene (see `tfs tasks`) instead of the probe rig.")] = None,
    seed: Seed = 0,
) -> None:
    from tfs_cli.plots import side_by_side
    from tfs_cli.sim.cell import Cell
    from tfs_cli.sim.loop import EpisodeLoop
    from tfs_cli.sim.probe import add_probe_objects
    from tfs_cli.sim.sensors.camera import Camera

    out = _out_file(out, (".png", ".pdf"))
    cfg = load_preset(preset, overrides or [])
    sim_cfg, view = cfg["sim"], cfg["render"]
    if task is None:
        cell = Cell.build(sim_cfg, add_probe_objects)
        loop = EpisodeLoop(cell, sim_cfg)
        loop.reset()
        pos, rot = cell.tcp_pose()
        loop.hold(settle_frames, pos, rot, 0.085)
    else:
        from tfs_cli.sim.registry import make_task
        from tfs_cli.sim.tasks.spec import load_task_spec

        scene = make_task(load_task_spec(task), seed)
        cell = Cell.build(sim_cfg, scene.add_objects)
        scene.bind(cell)
        loop = EpisodeLoop(cell, sim_cfg, seed=seed)
        scene.reset(loop)              # the episode's first frame: tool in the grasp at the start pose
    overview = Camera(cell, view["width"], view["height"], camera="overview", skybox=True)
    wrist = Camera(cell, sim_cfg["camera"]["width"], sim_cfg["camera"]["height"])
    images = [overview.render(), wrist.render()]
    side_by_side(images, [f"cell ({view['width']}x{view['height']})",
                          f"wrist camera ({sim_cfg['camera']['width']}x{sim_cfg['camera']['height']})"], out)
    Console().print(f"wrote {out}")


@app.command("probe", help="Press, slide (±x) and twist on a test block; write a figure and the measured figures.")
def probe(
    out: Annotated[Path, typer.Option("--out", help="Folder for probe.png and probe.json.")] = Path("probe"),
    preset: Preset = "cpu",
    overrides: Overrides = None,
    seed: Seed = 0,
) -> None:
    from rich.progress import Progress, SpinnerColumn, TextColumn, TimeElapsedColumn

    from tfs_cli.atomic import write_json
    from tfs_cli.plots import probe_figure
    from tfs_cli.sim import probe as experiments

    if out.exists() and not out.is_dir():
        raise TfsError(f"--out {out} is a file: give a folder for probe.png and probe.json")
    sim_cfg = load_preset(preset, overrides or [])["sim"]
    steps = [("free space", experiments.free_space), ("squeeze 2-20 N", experiments.squeeze_levels),
             ("slide ±x", experiments.slide), ("twist", experiments.twist),
             ("controller step", experiments.controller_step), ("fingertip press", experiments.fingertip_press),
             ("touch down", experiments.touch_down)]
    keys = ["free_space", "squeeze", "slide", "twist", "controller_step", "fingertip_press", "touch_down"]
    results: dict = {}
    with Progress(SpinnerColumn(), TextColumn("{task.description}"), TimeElapsedColumn()) as bar:
        task = bar.add_task("building the probe cell", total=len(steps))
        rig = experiments.Rig.build(sim_cfg, seed)
        for (label, run), key in zip(steps, keys, strict=False):
            bar.update(task, description=label)
            if key == "controller_step":
                rig.hold(10, *rig.home_pose, 0.085, "release")
            results[key] = run(rig)
            bar.advance(task)
    out.mkdir(parents=True, exist_ok=True)
    wrench = np.concatenate([f.wrench for f in rig.frames])
    times = np.concatenate([f.wrench_time for f in rig.frames])
    starts = [(rig.frames[i].time, p) for i, p in enumerate(rig.phases) if i == 0 or rig.phases[i - 1] != p]
    probe_figure(results, times, wrench, _major_phases(starts), out / "probe.png")
    report = experiments.checks(results)
    write_json(out / "probe.json", {"checks": [c.__dict__ for c in report], "figures": _plain(results),
                                    "frames": len(rig.frames), "wrench_samples": len(times), "seed": seed})
    table = Table(title=f"sensor probe — {out / 'probe.png'}", title_justify="left")
    for column in ("check", "measured", "criterion", ""):
        table.add_column(column)
    for c in report:
        table.add_row(c.name, c.value, c.criterion, "[green]pass" if c.passed else "[red]FAIL")
    Console().print(table)
    if not all(c.passed for c in report):
        raise typer.Exit(1)


def _major_phases(starts: list[tuple[float, str]]) -> list[tuple[float, str]]:
    """Phase starts for the figure, dropping repeats of movement labels."""
    seen, out = set(), []
    for time, name in starts:
        if name not in seen:
            seen.add(name)
            out.append((time, name))
    return out


def _plain(obj):
    """Results without the arrays (fields are in the figure), as JSON-ready values."""
    if isinstance(obj, dict):
        return {k: _plain(v) for k, v in obj.items() if not isinstance(v, np.ndarray) and k != "fields"}
    if isinstance(obj, (list, tuple)):
        return [_plain(v) for v in obj]
    if isinstance(obj, np.generic):
        return obj.item()
    return obj
