"""`tfs collect`: record expert episodes of a task setting into a dataset folder.

Workers (processes, one renderer each) record episodes into hidden temporary files beside the
final ones; the main process alone renames a finished file into place and rewrites the
manifest right after, so at any instant the folder holds only complete episode files and a
manifest that lists them (`scan` closes the microseconds between the two renames after a
crash). Seeds are base_seed + k, k = 0, 1, ...; a seed is used once, whether its episode
succeeded or not, so `--resume` continues without repeating one. `--resume` is the one command
that repairs a dataset folder: it removes the temporaries of a killed run and moves an episode
file it cannot read into `quarantine/` (kept, never deleted), so that its seed is recorded again.
"""

from __future__ import annotations

import multiprocessing as mp
import os
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path

from tfs_cli.config import load_preset
from tfs_cli.data.episode import write_episode
from tfs_cli.data.manifest import (
    EPISODES,
    MANIFEST,
    EpisodeEntry,
    Manifest,
    episode_name,
    quarantine,
    remove_temporaries,
    scan,
    warn,
)
from tfs_cli.data.schema import check_appendable
from tfs_cli.errors import TfsError
from tfs_cli.workspace import Workspace

MAX_ATTEMPTS_PER_EPISODE = 3      # give up when successes are this rare


@dataclass
class CollectPlan:
    spec: dict
    sim_cfg: dict
    preset: str
    out: Path
    episodes: int
    base_seed: int | None = None          # None: 0 for a new dataset, the manifest's on resume
    workers: int = 1
    rgb: bool = True
    keep_failures: bool = False
    resume: bool = False


def collect_plan(task: str, episodes: int, out: Path | None = None, preset: str = "cpu",
                 overrides: list[str] | None = None, seed: int | None = None, workers: int = 1, resume: bool = False,
                 keep_failures: bool = False, rgb: bool = True) -> CollectPlan:
    """What `tfs collect` records: a task setting's (or task YAML file's) spec, the sim section of the
    preset with `overrides`, into `out` (default data/<task>; refused when it is a file)."""
    from tfs_cli.sim.tasks.spec import load_task_spec

    spec = load_task_spec(task)
    sim_cfg = load_preset(preset, overrides or [])["sim"]
    out = out or Workspace().dataset(spec["name"])
    if out.exists() and not out.is_dir():
        raise TfsError(f"--out {out} is a file: give a folder")
    return CollectPlan(spec=spec, sim_cfg=sim_cfg, preset=preset, out=out, episodes=episodes, base_seed=seed,
                       workers=workers, rgb=rgb, keep_failures=keep_failures, resume=resume)


def open_dataset(plan: CollectPlan) -> Manifest:
    """The manifest to continue (with --resume) or a new one; refuses to mix datasets or schemas."""
    folder = plan.out
    if (folder / MANIFEST).exists():
        if not plan.resume:
            raise TfsError(f"{folder} already holds a dataset: add --resume to continue it, or choose another --out")
        manifest = Manifest.load(folder)
        check_appendable(folder, manifest.schema_version, "collect into a new folder (another --out)")
        if manifest.task != plan.spec["name"] or manifest.preset != plan.preset or manifest.rgb != plan.rgb:
            raise TfsError(f"{folder} holds {manifest.task!r} (preset {manifest.preset}, rgb {manifest.rgb}): "
                           "resume it with the same --task, --preset and rgb setting, or choose another --out")
        if plan.base_seed not in (None, manifest.base_seed):
            raise TfsError(f"--seed {plan.base_seed} differs from the first seed of {folder}, {manifest.base_seed}: "
                           "drop --seed to resume (seeds continue from the dataset's), or choose another --out")
    else:
        if folder.exists() and any(folder.iterdir()):
            raise TfsError(f"{folder} exists and is not a tfs dataset: choose an empty or new --out")
        manifest = Manifest(task=plan.spec["name"], setting=plan.spec["setting"], preset=plan.preset, rgb=plan.rgb,
                            base_seed=plan.base_seed or 0, task_spec=plan.spec, sim=plan.sim_cfg)
    (folder / EPISODES).mkdir(parents=True, exist_ok=True)
    remove_temporaries(folder)
    manifest, unreadable = scan(folder, manifest)
    for path, why in unreadable.items():
        warn(f"{path} is not a readable episode ({why}): moved it to {quarantine(folder, path)} (kept); its seed "
             "counts as unused again")
    manifest.save(folder)
    return manifest


def pending_seeds(manifest: Manifest, wanted: int) -> Iterator[int]:
    """Unused seeds in order, as many as could still be needed."""
    used, seed = manifest.used_seeds, manifest.base_seed
    budget = MAX_ATTEMPTS_PER_EPISODE * wanted - len(manifest.failed_seeds)
    while budget > 0:
        if seed not in used:
            budget -= 1
            yield seed
        seed += 1


_recorder = None


def _init_worker(spec: dict, sim_cfg: dict, rgb: bool) -> None:
    global _recorder
    os.environ.setdefault("MUJOCO_GL", "egl")
    from tfs_cli.sim.episode import Recorder

    _recorder = Recorder(spec, sim_cfg, rgb)


def _record(args: tuple[int, str]) -> tuple[int, str, dict]:
    seed, folder = args
    episode = _recorder.record(seed)
    tmp = str(Path(folder) / f".{episode_name(seed)}.{os.getpid()}.tmp")     # created with the umask's mode
    try:
        write_episode(tmp, episode)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return seed, tmp, episode.attrs


def collect(plan: CollectPlan, on_episode: Callable[[Manifest, dict], None] | None = None) -> Manifest:
    """Record until the dataset holds `plan.episodes` episodes (successes unless keep_failures)."""
    manifest = open_dataset(plan)
    folder, episodes_dir = plan.out, plan.out / EPISODES

    def have() -> int:
        return sum(e.success or plan.keep_failures for e in manifest.episodes)

    if have() >= plan.episodes:
        return manifest
    seeds = pending_seeds(manifest, plan.episodes)
    context = mp.get_context("spawn")
    with context.Pool(plan.workers, initializer=_init_worker, initargs=(plan.spec, plan.sim_cfg, plan.rgb)) as pool:
        inflight: list = []
        try:
            while have() < plan.episodes:
                while len(inflight) < 2 * plan.workers and have() + len(inflight) < plan.episodes:
                    seed = next(seeds, None)
                    if seed is None:
                        break
                    inflight.append(pool.apply_async(_record, ((seed, str(episodes_dir)),)))
                if not inflight:
                    rate = manifest.counts()["success_rate"] or 0.0
                    raise TfsError(f"only {have()} of {plan.episodes} episodes after {manifest.counts()['attempts']} "
                                   f"attempts (success rate {rate:.0%}): check the task or use --keep-failures")
                done = _wait_first(inflight)
                inflight.remove(done)
                seed, tmp, attrs = done.get()
                if attrs["success"] or plan.keep_failures:
                    name = episode_name(seed)
                    os.replace(tmp, episodes_dir / name)
                    manifest.episodes.append(EpisodeEntry.from_attrs(f"{EPISODES}/{name}", attrs))
                else:
                    Path(tmp).unlink(missing_ok=True)
                    manifest.failed_seeds.append(seed)
                manifest.save(folder)
                if on_episode is not None:
                    on_episode(manifest, attrs)
        finally:
            pool.terminate()
            pool.join()
            for tmp in episodes_dir.glob(".*.tmp"):
                tmp.unlink(missing_ok=True)
    return manifest


def _wait_first(results: list):
    """The first finished AsyncResult (polling; results finish in any order)."""
    while True:
        for result in results:
            if result.ready():
                return result
        results[0].wait(0.05)
