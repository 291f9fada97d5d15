"""Batch-invariant inference: a batched policy called one row at a time.

Batched float kernels pick other reduction orders for other batch sizes, so a policy's row b acts
slightly differently (1e-8) in a batch of 10 than alone, and a closed loop can amplify that into
another outcome (docs/benchmark.md#batch-size-spread). `RowWise` gives every row its own copy of
the policy, reset with that row's seed and called with that row alone, so a row's actions are
those of a batch of one whatever the batch is (`bench.row_wise`). It costs a policy call per row
instead of one per batch."""

from __future__ import annotations

import copy

import numpy as np


class RowWise:
    """The runtime interface over per-row copies of `policy` (each holds its own histories)."""

    def __init__(self, policy):
        self.template, self.rows = policy, []
        self.needs_rgb = bool(getattr(policy, "needs_rgb", True))
        self.privileged = bool(getattr(policy, "privileged", False))
        self.last_latency = (0.0, False)

    def reset(self, seeds: list[int], tasks=None) -> None:
        self.rows = [copy.deepcopy(self.template) for _ in seeds]
        for b, (row, seed) in enumerate(zip(self.rows, seeds, strict=True)):
            row.reset([seed], [tasks[b]]) if self.privileged else row.reset([seed])

    def act(self, observation: dict[str, np.ndarray]) -> np.ndarray:
        actions = [row.act({key: value[b: b + 1] for key, value in observation.items()})
                   for b, row in enumerate(self.rows)]
        latencies = [getattr(row, "last_latency", (0.0, False)) for row in self.rows]
        self.last_latency = (sum(t for t, _ in latencies), any(r for _, r in latencies))
        return np.concatenate(actions)
