"""What `tfs bench` is asked to run, as a plan: its options checked (one TfsError line each) and
turned into a `BenchPlan`, for the command and the pipeline's benches."""

from __future__ import annotations

from datetime import datetime
from pathlib import Path

from tfs_cli.bench.plan import BenchPlan, parse_list, plan_cells
from tfs_cli.config import load_preset
from tfs_cli.errors import TfsError
from tfs_cli.vocabulary import ABLATIONS, BASELINES, METHODS, OURS, SETTINGS
from tfs_cli.workspace import Workspace


def results_folder(out: Path | None, resume: bool) -> Path:
    """The results folder: `out`, else results/latest to resume, else a new results/<timestamp>."""
    if out is not None:
        return out
    workspace = Workspace()
    if resume:
        if not workspace.latest.exists():
            raise TfsError("nothing to resume: results/latest does not exist; give --out")
        return workspace.latest.resolve()
    return workspace.results / datetime.now().strftime("%Y%m%d-%H%M%S")


def bench_plan(methods: str | None = None, baselines: str = "", ablations: str = "", policy: str | None = None,
               name: str | None = None, tasks: str = "all", trials: int | None = None, runs: Path | None = None,
               out: Path | None = None, workers: int = 1, backend: str = "local", ray_address: str | None = None,
               videos: str = "none", resume: bool = False, train_seed: int = 0, seed_base: int | None = None,
               preset: str = "cpu", overrides: list[str] | None = None) -> BenchPlan:
    """The plan of `tfs bench` with these options (docs/cli.md): the cells (comma lists of methods,
    baselines, ablations and settings; a `--policy` of the user's), `trials` and `seed_base` (default:
    the preset's), the results folder (`results_folder`) and the policies' `runs` folder (default runs/)."""
    from tfs_cli.bench.user import user_policy
    from tfs_cli.sim.tasks.spec import load_task_spec, task_names

    if backend not in ("local", "ray"):
        raise TfsError(f"--backend {backend!r}: use local or ray")
    if videos not in ("none", "failures", "all"):
        raise TfsError(f"--videos {videos!r}: use failures, all or none")
    if name and not policy:
        raise TfsError("--name names a --policy: give the --policy too")
    user = user_policy(policy, name) if policy else None
    chosen = parse_list(methods or ("" if ablations or user else OURS), METHODS, "--methods")
    chosen += [b for b in parse_list(baselines, BASELINES, "--baselines", BASELINES) if b not in chosen]
    chosen += [user.name] if user else []
    settings = parse_list(tasks, tuple(task_names()), "--tasks", SETTINGS)
    cells = plan_cells(chosen, parse_list(ablations, ABLATIONS, "--ablations", ABLATIONS), settings)
    if not cells:
        raise TfsError("nothing to run: give --methods, --baselines or --ablations")
    config = load_preset(preset, overrides or [])
    sizes = config["bench"]
    return BenchPlan(cells=cells, specs={s: load_task_spec(s) for s in dict.fromkeys(s for _, s in cells)},
                     preset_name=preset, preset=config, out=results_folder(out, resume), runs=runs or Workspace().runs,
                     trials=trials or sizes["trials"], seed_base=sizes["seed_base"] if seed_base is None else seed_base,
                     batch=sizes["batch"], workers=workers, backend=backend, ray_address=ray_address, videos=videos,
                     resume=resume, policies={user.name: user} if user else {}, train_seed=train_seed)
