"""The benchmark's vocabulary: every method, task setting and world-model condition by name, in the
paper's table order, with the title its tables print. Imports nothing, so the bench's main process
and the report read it without loading torch; the method registry, the task registry, the trainer
and the tables all take their names from here."""

from __future__ import annotations

OURS = "tacforesight"
EXPERT = "expert"
ZERO, MEAN, REPLAY = "zero", "mean", "replay"

BASELINES = {"dp": "DP", "dp_tf": "DP+Tactile+Force", "kinedex": "KineDex", "foar": "FoAR", "rdp": "RDP"}
ABLATIONS = {"parallel_fusion": "Parallel fusion", "no_force_condition": "w/o force condition",
             "no_predicted_tactile": "w/o predicted tactile", "no_cross_attention": "w/o cross-attention",
             "no_adaptive_gate": "w/o adaptive gate"}
# reference rows beside the expert's, never ranked: hold the pose, the demos' mean action, one demo open-loop
REFERENCES = {ZERO: "Hold still (zero)", MEAN: "Mean action (mean)", REPLAY: "Open-loop replay (replay)"}
# the upper bound that reads the objects' true poses instead of the camera (methods/privileged): never ranked
PRIVILEGED = "privileged"
UNRANKED = (EXPERT, *REFERENCES, PRIVILEGED)     # the rows under the rule, in this order
NO_CHECKPOINT = (EXPERT, ZERO)           # run without a run folder
TITLES = {OURS: "Ours", **ABLATIONS, **BASELINES, EXPERT: "Expert (scripted ceiling)", **REFERENCES,
          PRIVILEGED: "DP+T+F on true object poses (privileged)"}
METHODS = tuple(TITLES)                  # every name `tfs bench --methods` accepts

KINDS = {OURS: "ours", **dict.fromkeys(ABLATIONS, "ablation"), **dict.fromkeys(BASELINES, "baseline"),
         EXPERT: "expert", **dict.fromkeys(REFERENCES, "reference"), PRIVILEGED: "privileged"}
LEARNED = ("ours", "ablation", "baseline", "privileged")   # the kinds trained by gradient steps, with seeds


def kind(method: str) -> str:
    """What a method is: ours, ablation, baseline, expert, reference (fitted from the demos without
    gradient steps, or none: zero), privileged, or user (a `tfs bench --policy` name the package does
    not know). Every question about a method's kind is answered here, not by membership tests."""
    return KINDS.get(method, "user")


def is_ours(method: str) -> bool:
    """TacForeSight itself (the paired tables' reference row), not one of its ablations."""
    return kind(method) == "ours"


def is_expert(method: str) -> bool:
    return kind(method) == "expert"


def is_reference(method: str) -> bool:
    return kind(method) == "reference"


def is_learned(method: str) -> bool:
    """A method with trained weights: it has training seeds and a run folder per seed."""
    return kind(method) in LEARNED


def is_ranked(method: str) -> bool:
    """Whether the method's row takes part in a table's ranking (the expert, references and privileged row do not)."""
    return kind(method) in ("ours", "ablation", "baseline", "user")


def has_run_folder(method: str) -> bool:
    """Whether benching the method reads a run folder (the expert and zero need none; a user policy has its own)."""
    return method not in NO_CHECKPOINT and kind(method) != "user"


TABLE_I_METHODS = (*BASELINES, OURS)       # Table I's rows, top to bottom
TABLE_III_METHODS = (*ABLATIONS, OURS)     # Table III's rows

NOMINAL = {"wiping": "Wiping", "swiping": "Swiping", "adjustment": "Adjustment", "locking": "Locking",
           "insertion": "Insertion"}
PERTURBED = {"wiping_p": "Wiping-P", "swiping_p": "Swiping-P", "adjustment_p": "Adjustment-P"}
SETTINGS = {**NOMINAL, **PERTURBED}         # Table I's columns, left to right
ABLATION_SETTINGS = ("wiping", "wiping_p", "swiping_p")   # Table III's columns

# what the world model's predictor is conditioned on (Table II's rows, top to bottom)
WM_CONDITIONS = {"none": "w/o Condition", "rgb": "RGB Image", "state": "Robot State", "wrench": "Wrist Wrench"}
WRENCH = "wrench"                          # TacForeSight's condition, the default
STREAMED_CONDITIONS = (WRENCH, "none")     # the conditions a policy reads at run time (touch and the wrench only)


def seeded(name: str, seed: int) -> str:
    """The folder name of training seed `seed` of a run or cell named `name`: the name itself for seed 0."""
    return f"{name}-seed{seed}" if seed else name
