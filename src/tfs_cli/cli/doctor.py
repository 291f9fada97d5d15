"""`tfs doctor`: what this machine offers the toolkit, and whether headless rendering works."""

from __future__ import annotations

import os
import platform

import typer
from rich.console import Console
from rich.table import Table


def _render_check() -> tuple[bool, str]:
    """Render a 32 x 32 wrist frame of the cell; ok when the image is not blank."""
    try:
        import numpy as np

        from tfs_cli.config import load_preset
        from tfs_cli.sim.cell import Cell
        from tfs_cli.sim.sensors.camera import Camera

        sim_cfg = load_preset("test")["sim"]
        cell = Cell.build(sim_cfg)
        cell.reset(np.asarray(sim_cfg["controller"]["home"], dtype=float))
        camera = Camera(cell, 32, 32)
        image = camera.render()
        camera.close()
    except Exception as exc:  # any backend failure is reported, not raised
        return False, f"{type(exc).__name__}: {str(exc).splitlines()[0] if str(exc) else ''}"
    if int(image.max()) == int(image.min()):
        return False, "rendered a blank image"
    return True, f"ok ({image.shape[1]}x{image.shape[0]} frame, mean {image.mean():.0f})"


def doctor() -> None:
    """Print versions, the rendering backend and whether it works, CPU threads and GPUs."""
    import mujoco
    import torch

    from tfs_cli import __version__

    console = Console()
    backend = os.environ.get("MUJOCO_GL", "(unset: platform default)")
    render_ok, render_msg = _render_check()
    cuda = torch.cuda.is_available()
    gpus = ", ".join(torch.cuda.get_device_name(i) for i in range(torch.cuda.device_count())) if cuda else "none"
    table = Table(title="tfs doctor", show_header=False, title_justify="left")
    table.add_column("item", style="bold")
    table.add_column("value")
    rows = [
        ("tfs", __version__),
        ("python", f"{platform.python_version()} ({platform.machine()})"),
        ("torch", torch.__version__),
        ("mujoco", mujoco.__version__),
        ("rendering backend", f"MUJOCO_GL={backend}"),
        ("rendering", ("[green]" if render_ok else "[red]") + render_msg),
        ("cpu threads", f"{os.cpu_count()} logical, torch uses {torch.get_num_threads()}"),
        ("gpu", gpus),
    ]
    for row in rows:
        table.add_row(*row)
    console.print(table)
    if not render_ok:
        Console(stderr=True).print(
            "[bold red]error:[/] headless rendering failed — install Mesa's EGL "
            "(apt-get install libegl1 libgl1-mesa-dri) and run with MUJOCO_GL=egl, or use MUJOCO_GL=osmesa"
        )
        raise typer.Exit(1)
