"""Training samplers above a memory budget: episodes dealt into blocks that fit half of it, read from
the store's chunks; every sample is still the store's own frames, and batch k depends on (seed, k) only."""

import numpy as np
import pytest

from tfs_cli.data.store import TrainingStore
from tfs_cli.inputs import InputSpec
from tfs_cli.train.blocks import GB, EpisodeBlocks, stream_bytes_per_frame
from tfs_cli.train.sampler import PolicySampler
from tfs_cli.train.windows import WindowSampler

KEYS = ["frames/obs/tactile", "frames/obs/wrench", "frames/obs/state"]


@pytest.fixture()
def store(demos):
    store = TrainingStore(demos[0])
    yield store
    store.close()


def budget_for(store: TrainingStore, frames: int, keys: list[str]) -> float:
    """The budget (GiB) whose half holds `frames` frames of `keys`."""
    return 2 * frames * stream_bytes_per_frame(store, keys) / GB


def test_blocks_deal_every_episode_once_per_cycle_and_fit_the_budget(store):
    episodes = np.arange(len(store.episodes["length"]))
    lengths = store.episodes["length"]
    keys = KEYS
    blocks = EpisodeBlocks(store, episodes, keys, budget_for(store, int(lengths.max()) * 2, keys), 0, 100)
    assert blocks.blocked and blocks.count >= 3
    for cycle in (0, 1):
        dealt = np.concatenate(blocks.blocks(cycle))
        assert sorted(dealt) == list(episodes)                              # each episode once per dealing
        assert all(lengths[b].sum() <= 2 * blocks.capacity for b in blocks.blocks(cycle))
    assert [list(b) for b in blocks.blocks(0)] != [list(b) for b in blocks.blocks(1)]   # a new dealing each cycle
    names = {blocks.block(k)[0] for k in range(0, 3 * blocks.batches_per_block)}
    assert len(names) == 3                                                   # a block serves `batches_per_block`
    whole = EpisodeBlocks(store, episodes, keys, 100.0, 0, 100)
    assert not whole.blocked and whole.count == 1


def test_a_blocked_window_sampler_draws_the_stores_own_windows_deterministically(store):
    budget = budget_for(store, 2 * int(store.episodes["length"].max()), KEYS)
    length = 6
    sampler = WindowSampler(store, "train", length, KEYS, seed=3, budget_gb=budget, batch_size=4)
    assert sampler.blocks.blocked
    held = sum(a.nbytes for a in sampler.data.values())
    assert held <= budget * GB / 2 + store.episodes["length"].max() * stream_bytes_per_frame(
        store, KEYS)
    tactile = store.dataset("frames/obs/tactile")[()]
    index = {tactile[r].tobytes(): r for r in range(len(tactile))}
    starts, ends = store.episodes["start"], store.episodes["start"] + store.episodes["length"]
    for k in (0, sampler.blocks.batches_per_block * 2 + 1):
        batch = sampler.batch(k, 4)
        for window in batch["tactile"].numpy():
            row = index[window[0].tobytes()]
            episode = int(np.searchsorted(starts, row, side="right") - 1)
            assert row + length <= ends[episode]                             # inside one episode
            np.testing.assert_array_equal(window, tactile[row: row + length])
    again = WindowSampler(store, "train", length, KEYS, seed=3, budget_gb=budget, batch_size=4)
    k = sampler.blocks.batches_per_block * 2 + 1                            # a resumed run jumps straight there
    assert all(np.array_equal(again.batch(k, 4)[n], sampler.batch(k, 4)[n]) for n in ("tactile", "wrench", "state"))


def test_a_split_under_the_budget_holds_its_own_frames_only(demos, tmp_path):
    """The validation split of a store whose streams would not fit twice (RGB at the cpu preset: 16 GB of
    the store against a 1.5 GB split) holds the split's rows, not the whole stream, and its windows
    are still the store's own frames of that split's episodes."""
    from tfs_cli.data.store import build_store

    build_store([demos[0].parent / "swiping"], tmp_path / "store.h5", valid_ratio=0.4, split_seed=0)
    store = TrainingStore(tmp_path / "store.h5")
    length = 6
    sampler = WindowSampler(store, "valid", length, KEYS, seed=1)
    episodes = store.split("valid")
    assert not sampler.blocks.blocked and 0 < len(episodes) < len(store.episodes["length"])
    frames = int(store.episodes["length"][episodes].sum())
    assert len(sampler.data["frames/obs/tactile"]) == frames
    tactile = store.dataset("frames/obs/tactile")[()]
    owner = np.repeat(np.arange(len(store.episodes["length"])), store.episodes["length"])
    index = {tactile[r].tobytes(): r for r in range(len(tactile))}
    for window in sampler.batch(0, 8)["tactile"].numpy():
        row = index[window[0].tobytes()]
        assert owner[row] in episodes and owner[row + length - 1] == owner[row]
        np.testing.assert_array_equal(window, tactile[row: row + length])
    store.close()


def test_a_policy_sampler_under_the_budget_is_unchanged_and_above_it_reads_blocks(store):
    spec = InputSpec(state=2, tactile=1, wrench=2, actions=4)
    episodes = np.arange(len(store.episodes["length"]))
    whole = PolicySampler(store, episodes, spec, seed=1)
    keys = ["frames/obs/state", "frames/obs/tactile", "frames/obs/wrench", "frames/action"]
    blocked = PolicySampler(store, episodes, spec, seed=1, budget_gb=budget_for(store, 700, keys), batch_size=8)
    assert not whole.blocks.blocked and blocked.blocks.blocked
    assert blocked.frames < whole.frames
    batch = blocked.batch(0, 8)
    assert batch["tactile"].shape == (8, 1, 2, 35, 20, 3) and batch["action"].shape == (8, 4, 7)
    tactile = store.dataset("frames/obs/tactile")[()]
    rows = {tactile[r].tobytes() for r in range(len(tactile))}
    assert all(frame.tobytes() in rows for frame in batch["tactile"][:, 0].numpy())


def test_a_frame_sample_spans_every_block_not_only_the_first(store):
    """What RDP fits its tactile PCA on: above the budget, frames of every block, evenly spaced over
    every training episode; under it, every frame of the block in memory."""
    spec = InputSpec(state=1, tactile=1, actions=4)
    episodes = np.arange(len(store.episodes["length"]))
    keys = ["frames/obs/state", "frames/obs/tactile", "frames/action"]
    blocked = PolicySampler(store, episodes, spec, seed=1, budget_gb=budget_for(store, 700, keys), batch_size=8)
    assert blocked.blocks.count >= 2
    tactile = store.dataset("frames/obs/tactile")[()]
    sample = blocked.frame_sample("tactile", 300)
    assert 290 <= len(sample) <= 300
    owner = np.repeat(episodes, store.episodes["length"])
    index = {tactile[r].tobytes(): r for r in range(len(tactile))}
    rows = np.array([index[frame.tobytes()] for frame in sample])
    assert set(owner[rows]) == set(episodes)                               # every episode, so every block
    assert len(blocked.data["tactile"]) < len(tactile)                      # while one block is in memory
    whole = PolicySampler(store, episodes, spec, seed=1)
    np.testing.assert_array_equal(whole.frame_sample("tactile", 300), tactile)
