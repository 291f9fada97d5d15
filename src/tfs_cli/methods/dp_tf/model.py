"""DP+Tactile+Force, a baseline of the paper: Diffusion Policy (`tfs_cli.methods.dp.model`) whose
observation adds the current tactile field through a tactile tokenizer and the last H frames of
120 Hz wrench through a causal wrench encoder (sizes in the preset's `baselines.dp`)."""

from __future__ import annotations

from dataclasses import replace

import torch

from tfs_cli.methods.dp.model import DiffusionPolicy
from tfs_cli.nets.force import ForceEncoder
from tfs_cli.nets.tactile import TactileTokenizer


class TactileForceDP(DiffusionPolicy):
    """DP whose features also hold h_tac (tactile tokenizer on the current fields) and h_f (the
    causal wrench encoder over `wrench_frames` frames of normalised wrench, read at the newest
    sample, the one taken with the current frame), each of width `policy.width`."""

    def __init__(self, cfg: dict, dp: dict, stats: dict, wrench_frames: int, **vision):
        width = cfg["width"]
        super().__init__(cfg, dp, stats, extra=2 * width, **vision)
        self.tactile = TactileTokenizer.from_section(dp, width, cfg["heads"])
        self.force = ForceEncoder.from_section(dp, width)
        self.spec = replace(self.spec, tactile=1, wrench=wrench_frames)

    def features(self, batch: dict[str, torch.Tensor]) -> list[torch.Tensor]:
        h_tac = self.tactile(batch["tactile"][:, -1])
        h_f = self.force(self.normalizer.wrench(batch["wrench"]), causal_windows=True)[:, -1]
        return [*super().features(batch), h_tac, h_f]
