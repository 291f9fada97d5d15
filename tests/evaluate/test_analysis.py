"""The figure analyses (Fig. 5, Fig. 6): the anticipation lead and silhouette metrics on synthetic
arrays, latents that match the stored ones, the plots, and the `tfs eval wm --figures` and
`tfs eval policy` commands on the small swiping demos."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import h5py
import numpy as np
import pytest
import torch

from tests.helpers import policy_preset, run
from tfs_cli.evaluate.gate import tactile_resultant
from tfs_cli.evaluate.latents import anticipation_leads, episode_forecast, episode_z, silhouette, tsne_points

torch.set_num_threads(1)


def _steps(frames: int, at: list[int], heights: list[float], width: float = 2.0) -> np.ndarray:
    t = np.arange(frames, dtype=float)
    return sum(h / (1 + np.exp(-(t - k) / width)) for k, h in zip(at, heights, strict=True))


def test_anticipation_lead_recovers_a_known_shift():
    frames, transitions = 240, np.array([60, 120, 190])
    current = _steps(frames, [62, 125, 190], [3.0, -2.0, 0.0]) + 0.01 * np.sin(np.arange(frames))
    ahead = np.concatenate([current[5:], np.repeat(current[-1], 5)])        # the forecast of t + 5, made at t
    leads = anticipation_leads(current, 0.8 * ahead + 0.3, transitions, window=30)
    assert leads[0] == pytest.approx(5.0, abs=0.05) and leads[1] == pytest.approx(5.0, abs=0.05)
    assert leads[2] is None                                                # no change there: nothing to measure
    assert anticipation_leads(current, current, transitions, 30)[:2] == [0.0, 0.0]
    late = np.concatenate([np.repeat(current[0], 3), current[:-3]])
    assert anticipation_leads(current, late, transitions, 30)[0] == pytest.approx(-3.0, abs=0.05)


def test_silhouette_is_high_on_separated_clusters_and_near_zero_on_shuffled_labels(tmp_path):
    from tfs_cli.evaluate.drawing import tsne_figure

    rng = np.random.default_rng(0)
    centres = 6.0 * rng.normal(size=(3, 16))
    kinds = ["press", "twist", "slide"]
    embeddings = np.concatenate([c + rng.normal(size=(12, 16)) for c in centres])
    labels = [k for k in kinds for _ in range(12)]
    assert silhouette(embeddings, labels) > 0.6
    assert abs(silhouette(embeddings, list(rng.permutation(labels)))) < 0.15
    assert silhouette(embeddings, ["press"] * 36) is None
    points = tsne_points(embeddings)
    assert points.shape == (36, 2) and np.allclose(points, tsne_points(embeddings))
    paths = tsne_figure(points, labels, 0.8, "synthetic", tmp_path)
    assert all(p.stat().st_size > 1000 for p in paths) and {p.suffix for p in paths} == {".png", ".pdf"}


def test_tactile_resultant_ignores_the_steady_grip_and_sees_shear():
    tactile = np.zeros((4, 2, 35, 20, 3), np.float32)
    tactile[..., 2] = 0.5                                                   # the grip
    tactile[2:, :, :, :, 1] = 0.01                                          # a load along the pads
    np.testing.assert_allclose(tactile_resultant(tactile), [0, 0, 14, 14], atol=1e-4)


def test_episode_latents_match_the_stored_ones(demos):
    from tfs_cli.checkpoints import load_wm
    from tfs_cli.data.store import TrainingStore
    from tfs_cli.workspace import LATENTS

    store_path, wm = demos
    store = TrainingStore(store_path)
    index, start, length = 1, int(store.episodes["start"][1]), int(store.episodes["length"][1])
    model = load_wm(wm)
    z = episode_z(model, store.episode("obs/tactile", index))
    ahead = episode_forecast(model, z, store.episode("obs/wrench", index))
    stored = h5py.File(wm / LATENTS, "r")
    np.testing.assert_allclose(z, stored["z"][start: start + length], atol=1e-5)
    np.testing.assert_allclose(ahead, stored["zhat"][start: start + length, -1], atol=5e-3 * (1 + np.abs(ahead).max()))
    stored.close()
    store.close()


@pytest.mark.parametrize("condition", ["state", "rgb"])
def test_a_state_or_rgb_forecast_replayed_frame_by_frame_is_the_models_own(demos, tmp_path, condition):
    """Fig. 5 for the Table II conditions other than wrench: the forecast made at frame t from the last
    H frames' condition stream equals the model's chunk forecast on that window (the training forward),
    frames before H repeating the first."""
    from tfs_cli.data.store import TrainingStore
    from tfs_cli.evaluate.latents import condition_stream
    from tfs_cli.train.wm import train_wm

    store_path, wm = demos
    cfg = policy_preset(train_wm={"steps": 3})
    _, model = train_wm(store_path, cfg, condition, tmp_path / condition, tokenizer=wm, latents=False)
    model.eval()
    torch.manual_seed(0)
    with torch.no_grad():                            # AdaLN-Zero starts blind to the condition: make it see
        for weight in model.predictor.parameters():
            weight.add_(0.05 * torch.randn_like(weight))
    store = TrainingStore(store_path)
    index, h = 2, model.horizon
    stream = store.episode(condition_stream(model), index)
    z = episode_z(model, store.episode("obs/tactile", index))
    ahead = episode_forecast(model, z, stream, batch=16)             # several batches of frames
    for t in (0, h - 2, h + 5, len(z) - 1):
        rows = np.maximum(np.arange(t - h + 1, t + 1), 0)
        batch = {"z": torch.from_numpy(z[rows])[None], condition: torch.from_numpy(stream[rows])[None]}
        with torch.no_grad():
            expected = model.predictor(batch["z"], model.encode_condition(batch))[0, -1].numpy()
        np.testing.assert_allclose(ahead[t], expected, atol=1e-5)
    store.close()


def _relabelled_store(store_path, root):
    """The demo episodes copied into locking, wiping and primitives datasets (six primitives episodes,
    two of each kind), as one store."""
    from tfs_cli.data.store import build_store

    with h5py.File(store_path, "r") as f:
        files = sorted(Path(json.loads(f.attrs["sources"])[0]).glob("episodes/*.h5"))
    folders = []
    for task, count in (("locking", 1), ("wiping", 1), ("primitives", 6)):
        folder = root / task / "episodes"
        folder.mkdir(parents=True)
        for seed in range(count):
            copy = folder / f"episode_{seed:06d}.h5"
            shutil.copyfile(files[seed % len(files)], copy)
            with h5py.File(copy, "a") as f:
                f.attrs["seed"] = seed
                f.attrs["primitive"] = ("press", "twist", "slide")[seed % 3]
        folders.append(folder.parent)
    build_store(folders, root / "store.h5", valid_ratio=0.0)
    return root / "store.h5"


@pytest.mark.slow
def test_cli_eval_wm_figures(demos, tmp_path, capsys):
    store, wm = demos
    relabelled = _relabelled_store(store, tmp_path / "data")
    out = tmp_path / "figures"
    code, stdout, err = run(capsys, "eval", "wm", "--ckpt", str(wm), "--data", str(relabelled), "--split", "train",
                            "--figures", str(out))
    assert code == 0, err
    for stem in ("fig5a", "fig5b"):
        assert all((out / f"{stem}.{ext}").stat().st_size > 1000 for ext in ("png", "pdf")), stem
    timeline, tsne = json.loads((out / "fig5a.json").read_text()), json.loads((out / "fig5b.json").read_text())
    assert [e["task"] for e in timeline["episodes"]] == ["locking", "wiping"]
    assert timeline["checkpoint_step"] == 20 and timeline["perfect_forecast_lead_ms"] == pytest.approx(2000 / 30)
    assert all(e["split"] == "train" and e["transitions"] for e in timeline["episodes"])
    assert timeline["all_episodes"]["wiping"]["n_episodes"] == 1
    leads = timeline["all_episodes"]["locking"]["leads_ms"]            # every transition's lead, for intervals
    assert [e["episode"] for e in leads] == [timeline["episodes"][0]["episode"]]
    assert leads[0]["leads_ms"] == [t["lead_ms"] for t in timeline["episodes"][0]["transitions"]]
    assert timeline["n_transitions"] == sum(len(e["transitions"]) for e in timeline["episodes"])
    assert tsne["kinds"] == {"press": 2, "slide": 2, "twist": 2} and tsne["split"].startswith("all")
    assert "fig5a: anticipation lead" in stdout and "fig5b: silhouette" in stdout
    code, _, err = run(capsys, "eval", "wm", "--ckpt", str(wm), "--data", str(store), "--split", "train",
                       "--figures", str(tmp_path / "none"))
    assert code == 2 and "no locking, wiping or primitives episodes" in err and len(err.strip().splitlines()) == 1


def test_cli_eval_policy_gate_figure(demos, tmp_path, capsys):
    from tfs_cli.train.policy import train_policy

    store, wm = demos
    cfg = policy_preset(train_policy={"steps": 2, "val_every": 2})
    for method in ("tacforesight", "no_adaptive_gate"):
        train_policy(store, cfg, method, tmp_path / method, ["swiping"], wm)
    out = tmp_path / "figures"
    code, stdout, err = run(capsys, "eval", "policy", "--ckpt", str(tmp_path / "tacforesight"), "--data", str(store),
                            "--figures", str(out), "--task", "swiping")
    assert code == 0, err
    assert all((out / f"fig6.{ext}").stat().st_size > 1000 for ext in ("png", "pdf"))
    summary = json.loads((out / "fig6.json").read_text())
    with h5py.File(store, "r") as f:
        assert summary["frames"] == int(f["episodes/length"][summary["episode"]])
    assert summary["gate_channels"] == cfg["policy"]["width"] and 0 < summary["alpha_mean"] < 1
    assert summary["checkpoint_step"] == 2 and summary["split"] == "train" and "fig6: gate PC 1" in stdout
    code, _, err = run(capsys, "eval", "policy", "--ckpt", str(tmp_path / "no_adaptive_gate"), "--data", str(store),
                       "--figures", str(out), "--task", "swiping")
    assert code == 2 and "no adaptive gate" in err and len(err.strip().splitlines()) == 1
    code, _, err = run(capsys, "eval", "policy", "--ckpt", str(tmp_path / "tacforesight"), "--data", str(store),
                       "--figures", str(out))
    assert code == 2 and "no wiping_p episode" in err
