"""`tfs validate`, `tfs info` and `tfs view`: look at datasets and episodes."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn
from rich.table import Table

from tfs_cli.errors import TfsError, first_line

MAX_ROWS = 40


def _existing(path: Path) -> Path:
    if not path.exists():
        raise TfsError(f"{path} does not exist: give a dataset folder or an episode .h5 file")
    return path


def validate(
    path: Annotated[Path, typer.Argument(help="A dataset folder, a folder of episodes, or one episode file.")],
    as_json: Annotated[bool, typer.Option("--json", help="Print the result as JSON.")] = False,
) -> None:
    """Check episodes against their schema (and the manifest); exit 0 only when clean (and not empty)."""
    from tfs_cli.data.schema import schemas_text
    from tfs_cli.data.validate import as_json as to_json
    from tfs_cli.data.validate import validate_path

    files, problems, schemas = validate_path(_existing(path))
    if as_json:
        print(to_json(files, problems, schemas))
    else:
        console = Console()
        schema = f", schema{'s' if len(schemas) > 1 else ''} {schemas_text(schemas)}" if schemas else ""
        if problems:
            bad_files = {p.file for p in problems} & {str(f) for f in files}
            table = Table(title=f"{len(problems)} problems; {len(bad_files)} of {len(files)} episode files affected"
                                + schema, title_justify="left")
            for column in ("file", "check", "problem"):
                table.add_column(column)
            for p in problems[:MAX_ROWS]:
                table.add_row(Path(p.file).name, p.check, p.message)
            console.print(table)
            if len(problems) > MAX_ROWS:
                by_check: dict[str, int] = {}
                for p in problems:
                    by_check[p.check] = by_check.get(p.check, 0) + 1
                console.print(f"… and {len(problems) - MAX_ROWS} more (by check: "
                              + ", ".join(f"{k} {v}" for k, v in by_check.items()) + "); --json lists all")
        else:
            console.print(f"[green]clean[/]: {len(files)} episode files{schema}")
    if problems:
        raise typer.Exit(1)


def info(
    path: Annotated[Path, typer.Argument(help="A dataset folder or a folder of episode files.")],
    as_json: Annotated[bool, typer.Option("--json", help="Print the summary as JSON.")] = False,
) -> None:
    """Episodes, schema, frames, hours, settings, success and scores, per-stream statistics, disk size."""
    from tfs_cli.data.info import STREAMS, dataset_info, to_json
    from tfs_cli.data.manifest import episode_paths
    from tfs_cli.data.schema import schemas_text

    path = _existing(path)
    if path.is_file():
        raise TfsError(f"{path} is a file: `tfs info` takes a dataset folder (use `tfs view` for one episode)")
    count = len(episode_paths(path))
    if count == 0:
        raise TfsError(f"{path} holds no episode files (*.h5)")
    with Progress(TextColumn("reading"), BarColumn(), MofNCompleteColumn(), TimeRemainingColumn(),
                  transient=True, disable=as_json) as bar:
        task = bar.add_task("", total=count)
        summary = dataset_info(path, lambda: bar.advance(task))
    if as_json:
        print(to_json(summary))
        return
    data = summary.as_dict()
    console = Console()
    table = Table(title=str(path), title_justify="left", show_header=False)
    table.add_column("", style="bold")
    table.add_column("")
    table.add_row("episodes", f"{data['episodes']} ({data['frames']} frames, {data['hours'] * 60:.1f} min)")
    for setting, n in data["settings"].items():
        table.add_row("  " + setting, str(n))
    table.add_row("schema", schemas_text(summary.schemas))
    table.add_row("success rate", f"{data['success_rate']:.0%}")
    score = data["score"]
    table.add_row("score", f"mean {score['mean']:.3f}, quartiles {', '.join(f'{q:.2f}' for q in score['quartiles'])}")
    if data["primitives"]:
        table.add_row("primitives", ", ".join(f"{k} {v}" for k, v in data["primitives"].items()))
    table.add_row("disk", f"{data['disk_mb']:.1f} MB")
    console.print(table)
    streams = Table(title="streams", title_justify="left")
    for column in ("stream", "channel", "min", "max", "mean", "std"):
        streams.add_column(column, justify="left" if column in ("stream", "channel") else "right")
    for key, stats in data["streams"].items():
        for i, channel in enumerate(stats["channels"]):
            streams.add_row(STREAMS[key] if i == 0 else "", channel,
                            *(f"{stats[k][i]:.4g}" for k in ("min", "max", "mean", "std")))
    console.print(streams)


def view(
    episode: Annotated[Path, typer.Argument(help="An episode .h5 file.")],
    out: Annotated[Path, typer.Option("--out", help="Video to write (.mp4) (default: the episode's name).")] = None,
    png: Annotated[bool, typer.Option("--png",
                                      help="Write a contact sheet of 8 frames (.png) instead of a video.")] = False,
    fps: Annotated[float, typer.Option("--fps", min=1.0, help="Frames per second of the video.")] = 30.0,
) -> None:
    """A synchronised video of an episode: wrist RGB, both tactile maps, wrench traces, events, score."""
    from tfs_cli.data.episode import read_episode
    from tfs_cli.data.view import EpisodeFrames, write_contact_sheet, write_video

    episode = _existing(episode)
    if not episode.is_file():
        raise TfsError(f"{episode} is a folder: give one episode file, e.g. {episode}/episodes/episode_000000.h5")
    suffix = ".png" if png else ".mp4"
    out = out or episode.with_suffix(suffix)
    if out.suffix.lower() != suffix:
        raise TfsError(f"--out {out} must end in {suffix}" + (" (or drop --png for a video)" if png else ""))
    try:
        frames = EpisodeFrames(read_episode(episode))
    except (OSError, KeyError, ValueError) as exc:
        raise TfsError(f"{episode} cannot be read ({first_line(exc)}): run `tfs validate {episode}`") from None
    if png:
        write_contact_sheet(frames, out)
        Console().print(f"wrote {out}")
        return
    with Progress(TextColumn("encoding"), BarColumn(), MofNCompleteColumn(), TimeRemainingColumn()) as bar:
        task = bar.add_task("", total=len(frames))
        codec = write_video(frames, out, fps, lambda: bar.advance(task))
    Console().print(f"wrote {out} ({len(frames)} frames, {codec})")


dataset_app = typer.Typer(no_args_is_help=True, help="Edit datasets: merge, split, drop.")


@dataset_app.command("merge", help="Copy the episodes of several datasets into a new one.")
def dataset_merge(sources: Annotated[list[Path], typer.Argument(help="Dataset folders.")],
                  out: Annotated[Path, typer.Option("--out", help="The new dataset folder.")]) -> None:
    from tfs_cli.data.edit import merge

    merged = merge(sources, out)
    Console().print(f"wrote {out}: {len(merged.episodes)} episodes from {len(sources)} datasets")


@dataset_app.command("split", help="Record a train/valid split by episode in the manifest.")
def dataset_split(folder: Annotated[Path, typer.Argument(help="A dataset folder.")],
                  valid_ratio: Annotated[float, typer.Option("--valid-ratio", min=0.0, max=0.9)] = 0.1,
                  seed: Annotated[int, typer.Option("--seed")] = 0) -> None:
    from tfs_cli.data.edit import split

    splits = split(folder, valid_ratio, seed)
    Console().print(f"{folder}: {len(splits['train'])} train, {len(splits['valid'])} valid episodes")


@dataset_app.command("drop", help="Delete episodes by index or every failed one (file and manifest entry).")
def dataset_drop(folder: Annotated[Path, typer.Argument(help="A dataset folder.")],
                 index: Annotated[str, typer.Option("--index",
                                                    help="Comma-separated indices in manifest order.")] = None,
                 failures: Annotated[bool, typer.Option("--failures",
                                                        help="Drop every episode that failed.")] = False) -> None:
    from tfs_cli.data.edit import drop

    if index is None and not failures:
        raise TfsError("say what to drop: --index 3,7 or --failures")
    try:
        indices = [int(i) for i in index.split(",")] if index else None
    except ValueError:
        raise TfsError(f"--index {index!r} must be comma-separated integers, e.g. 3,7") from None
    dropped = drop(folder, indices, failures)
    Console().print(f"{folder}: dropped {len(dropped)} episodes")
