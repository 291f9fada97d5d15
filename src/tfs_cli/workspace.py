"""The working-folder convention: where each stage reads and writes by default, and the names of the
files in a run folder and a results folder. The CLI's defaults, the pipeline's plan, the trainer, the
run time and the bench all take their paths from here.

    data/<task>/              a dataset (`tfs collect`); data/store.h5, the training store over all of them
    runs/wm/<run>/            a world model: `default` (the wrench condition) or the condition's name,
                              `-seed<s>` after it for another training seed (Table II)
    runs/policy/<m>/<s>/      a policy of method m for task setting s
    results/<name>/           a benchmark run; results/latest links the newest, results/pipeline the pipeline's
                              (one folder per cell: results/pipeline/<setting>/<method>)
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from tfs_cli.vocabulary import WRENCH, seeded

# a run folder (docs/interfaces.md#run-folders)
CONFIG = "config.yaml"                 # everything needed to rebuild the model
MODEL = "model.safetensors"            # the weights inference uses (a policy's EMA weights)
TRAIN_WEIGHTS = "train.safetensors"    # a policy's raw weights, for --resume
STATE = "state.pt"                     # optimizer, scheduler and step, for --resume
METRICS = "metrics.jsonl"              # one line per logged step
EVAL = "eval.json"                     # `tfs eval wm --json`, as the pipeline writes it
LATENTS = "latents.h5"                 # a world model's latents of every store frame, the policies' inputs
WM = "wm"                              # a policy run's copy of the world model it reads
VISION = "vision"                      # a policy run's copy of the frozen in-domain camera encoder it reads
POSES = "poses.h5"                     # a pose-probe policy run's labels: the objects' true poses of every store frame
ENCODER = "encoder.safetensors"        # `tfs train vision`'s encoder weights
STORE = "store.h5"                     # a training store built from dataset folders
# a results folder (docs/interfaces.md#benchmark-records)
TRIALS, PLAN, VIDEOS, LATEST = "trials.jsonl", "bench.json", "videos", "latest"
REPORT, FIGURES = "report.md", "figures"
STUDY = "results.json"                 # the world-model condition study's table (tfs_cli.evaluate.conditions)


@dataclass(frozen=True)
class Workspace:
    """The three top folders of a working folder (relative to the current one by default)."""

    data: Path = Path("data")
    runs: Path = Path("runs")
    results: Path = Path("results")

    @classmethod
    def under(cls, folder: Path) -> Workspace:
        """The working folder `folder`'s data/, runs/ and results/."""
        return cls(folder / "data", folder / "runs", folder / "results")

    def dataset(self, task: str) -> Path:
        return self.data / task

    @property
    def store(self) -> Path:
        return self.data / STORE

    def wm_run(self, condition: str, seed: int = 0) -> Path:
        """runs/wm/default (wrench) or runs/wm/<condition>; another training seed s adds `-seed<s>`."""
        name = "default" if condition == WRENCH else condition
        return self.runs / "wm" / seeded(name, seed)

    def vision_run(self) -> Path:
        """`tfs train vision`'s default run folder: runs/vision/default."""
        return self.runs / VISION / "default"

    def policy_run(self, method: str, setting: str, seed: int = 0) -> Path:
        """runs/policy/<method>/<setting>; another training seed s adds `-seed<s>` (`seeded`)."""
        return self.runs / "policy" / method / seeded(setting, seed)

    @property
    def conditions_study(self) -> Path:
        return self.runs / "wm_conditions"

    @property
    def stage_times(self) -> Path:
        """The pipeline's log of stage runs: one line per stage run (name, status, wall_s)."""
        return self.runs / "pipeline_stage_times.jsonl"

    @property
    def latest(self) -> Path:
        return self.results / LATEST

    @property
    def pipeline_results(self) -> Path:
        return self.results / "pipeline"

    def bench_cell(self, method: str, setting: str, seed: int = 0) -> Path:
        """results/pipeline/<setting>/<method>: the pipeline's bench of one cell (training seed s: `<method>-seed<s>`)."""
        return self.pipeline_results / setting / seeded(method, seed)
