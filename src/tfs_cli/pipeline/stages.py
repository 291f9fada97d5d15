"""A stage of `tfs pipeline`: a `tfs` command as a call of the library function that does its work, with
its estimate, whether its outputs are complete, and the stages it waits for."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path


@dataclass(frozen=True)
class Command:
    """A `tfs` command as a call: the words that name it, the library function that does its work
    (`tfs_cli.pipeline.commands`), its arguments (in the order its command line gives them) and how
    that line spells each (`flags`: "" a positional argument; `--x` an option, repeated for a list, or a
    boolean off by default, shown when true; `--x/--no-x` a boolean on by default, shown as `--no-x`
    when false)."""

    words: str
    function: Callable[..., None]
    arguments: dict
    flags: dict[str, str] = field(default_factory=dict)

    def __call__(self) -> None:
        self.function(**self.arguments)

    def line(self) -> str:
        """The command line that runs the same; an argument that is None is left out."""
        parts = ["tfs", self.words]
        for name, value in self.arguments.items():
            flag, values = self.flags[name], value if isinstance(value, list) else [value]
            if not flag:
                parts += map(str, values)
            elif isinstance(value, bool):
                on, _, off = flag.partition("/")
                if value != bool(off):                  # a boolean with an off spelling is on by default
                    parts.append(on if value else off)
            elif value is not None:
                parts += [str(part) for v in values for part in (flag, v)]
        return " ".join(parts)


@dataclass
class Stage:
    """One stage of the plan: its name (unique), its command and what the schedule needs of it."""

    name: str
    command: Command
    estimate_s: float          # seconds it takes on this machine when it runs (what is left of it)
    done: bool                 # its outputs are complete: skipped
    parallel: bool = False     # a single-thread training job that runs beside another (else: alone, on every core)
    needs: tuple[str, ...] = ()    # stages it waits for besides every earlier stage that runs alone
    run: Path | None = None    # the run folder whose metrics.jsonl shows its progress
    steps: int = 0             # its training steps, for the progress
    group: int = 0             # among ready jobs a lower group starts first: the world models, then setting by setting
    recorded: bool = False     # skipped though its outputs are absent: every stage that needs it is done
    reads: Path | None = None  # the world-model run whose latents of the store it reads (computing them when absent)


def users(stages: list[Stage], stage: Stage) -> list[Stage]:
    """The stages that need `stage`."""
    return [s for s in stages if stage.name in s.needs]


def restorable(stages: list[Stage]) -> list[Stage]:
    """The jobs not done whose records may come back from an archive: every user not done writes into
    the job's own run folder (a world model's evaluation) — with that record restored, nothing needs
    the job."""
    return [s for s in stages if s.parallel and not s.done and s.run is not None and s.steps
            and all(u.done or u.run == s.run for u in users(stages, s))]
