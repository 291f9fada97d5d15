"""Vision encoders: DINOv2 weight loading in every key naming, frozen behaviour, the trained encoders'
crops and shapes, and caching features in a training store."""

from __future__ import annotations

import h5py
import numpy as np
import pytest
import torch
from safetensors.torch import save_file
from torch import nn

from tfs_cli.data.store import STORE_SCHEMA, TrainingStore
from tfs_cli.errors import TfsError
from tfs_cli.nets.vision import SpatialSoftmax, dinov2_small, make_vision_encoder
from tfs_cli.train.features import cache_vision_features, has_features

DINO = {"name": "dinov2_small", "image_size": 224}


def images(batch: int, side: int = 96, seed: int = 0) -> torch.Tensor:
    return torch.randint(0, 256, (batch, side, side, 3), generator=torch.Generator().manual_seed(seed),
                         dtype=torch.uint8)


def to_meta_names(state: dict[str, torch.Tensor]) -> dict[str, torch.Tensor]:
    """The inverse of the loader's conversion: Dinov2Model names → facebookresearch/dinov2 names."""
    out = {}
    renames = [("embeddings.cls_token", "cls_token"), ("embeddings.mask_token", "mask_token"),
               ("embeddings.position_embeddings", "pos_embed"),
               ("embeddings.patch_embeddings.projection.", "patch_embed.proj."), ("encoder.layer.", "blocks."),
               (".attention.o_proj.", ".attn.proj."), (".layer_scale1.lambda1", ".ls1.gamma"),
               (".layer_scale2.lambda1", ".ls2.gamma"), ("layernorm.", "norm.")]
    for key, value in state.items():
        if ".attention.q_proj." in key:
            parts = [state[key.replace(".q_proj.", f".{p}_proj.")] for p in "qkv"]
            key, value = key.replace(".attention.q_proj.", ".attn.qkv."), torch.cat(parts)
        elif ".attention.k_proj." in key or ".attention.v_proj." in key:
            continue
        for old, new in renames:
            key = key.replace(old, new)
        out[key] = value
    return out


def to_hub_names(state: dict[str, torch.Tensor]) -> dict[str, torch.Tensor]:
    """The names of the Hub's facebook/dinov2-small checkpoint (attention.attention.query, ...), prefixed."""
    renames = [(".attention.q_proj.", ".attention.attention.query."), (".attention.k_proj.", ".attention.attention.key."),
               (".attention.v_proj.", ".attention.attention.value."), (".attention.o_proj.", ".attention.output.dense.")]
    out = {}
    for key, value in state.items():
        for old, new in renames:
            key = key.replace(old, new)
        out[f"dinov2.{key}"] = value
    return out


def imagenet_cls(model: nn.Module, rgb: torch.Tensor) -> torch.Tensor:
    """The final-layernormed [CLS] token of `model` on `rgb` resized to 224 px and ImageNet-normalised,
    written out here independently of the encoder's own preprocessing."""
    x = nn.functional.interpolate(rgb.permute(0, 3, 1, 2).float() / 255, size=(224, 224), mode="bilinear",
                                  antialias=True)
    x = (x - torch.tensor([0.485, 0.456, 0.406]).view(3, 1, 1)) / torch.tensor([0.229, 0.224, 0.225]).view(3, 1, 1)
    with torch.no_grad():
        hidden = model(pixel_values=x).last_hidden_state
    assert hidden.shape == (len(rgb), 1 + 16 * 16, 384)
    return hidden[:, 0]


@pytest.fixture(scope="module")
def reference():
    """(state dict, [CLS] features of `images(2)`) of a DINOv2-small with random weights (norm scales and
    layer scales near 1, everything else N(0, 0.02²), all distinct, so a swapped or mis-split key changes
    the output). Filled on the meta device: the library's own initialisation takes seconds."""
    net = dinov2_small(device="meta")
    generator = torch.Generator().manual_seed(0)
    state = {k: 0.02 * torch.randn(v.shape, generator=generator) + k.endswith(("norm1.weight", "norm2.weight",
                                                                              "layernorm.weight", "lambda1"))
             for k, v in net.model.state_dict().items()}
    net.model.load_state_dict(state, assign=True)
    return state, imagenet_cls(net.model, images(2))


@pytest.fixture(scope="module")
def hf_file(reference, tmp_path_factory):
    path = tmp_path_factory.mktemp("dinov2") / "model.safetensors"
    save_file(reference[0], str(path))
    return path


def placeholders(state: dict[str, torch.Tensor]) -> dict[str, torch.Tensor]:
    """The same keys and shapes as views of one zero (a few bytes when saved): for the error paths."""
    return {k: torch.zeros(()).expand(v.shape) for k, v in state.items()}


def test_dinov2_loads_hf_and_original_key_names_to_identical_outputs(reference, hf_file, tmp_path, monkeypatch):
    """Current Hugging Face names (via $TFS_DINOV2_WEIGHTS), the Hub checkpoint's names and Meta's names
    all load the same tensors; the output is the layernormed [CLS] token of the resized image."""
    state, expected = reference
    save_file(to_hub_names(state), str(tmp_path / "hub.safetensors"))
    meta = to_meta_names(state)
    assert "blocks.3.attn.qkv.weight" in meta and meta["blocks.3.attn.qkv.weight"].shape == (1152, 384)
    assert len(meta) == len(state) - 4 * 12
    torch.save(meta, tmp_path / "dinov2_vits14_pretrain.pth")
    monkeypatch.setenv("TFS_DINOV2_WEIGHTS", str(hf_file))
    for weights, run in ((None, True), (tmp_path / "hub.safetensors", False),
                         (tmp_path / "dinov2_vits14_pretrain.pth", True)):
        encoder = make_vision_encoder(DINO, weights)
        loaded = encoder.net.model.state_dict()
        assert loaded.keys() == state.keys() and all(torch.equal(loaded[k], state[k]) for k in state)
        storages = {p.untyped_storage().data_ptr() for p in encoder.parameters()}
        assert len(storages) == len(state)          # split qkv owns its memory: the model saves as safetensors
        if run:
            out = encoder(images(2))
            assert out.shape == (2, 384) and out.dtype == torch.float32 and not out.requires_grad
            torch.testing.assert_close(out, expected, rtol=0, atol=1e-5)


def test_dinov2_is_22m_parameters_frozen_and_stays_in_eval(hf_file):
    encoder = make_vision_encoder(DINO, hf_file)
    count = sum(p.numel() for p in encoder.parameters())
    assert abs(count - 22.06e6) < 0.05e6, count
    assert encoder.frozen and not any(p.requires_grad for p in encoder.parameters())
    parent = nn.Sequential(encoder, nn.Linear(384, 4)).train()
    assert parent.training and parent[1].training
    assert not any(m.training for m in encoder.modules())


def test_dinov2_without_weights_is_a_one_line_error_naming_the_fix(tmp_path, monkeypatch):
    monkeypatch.delenv("TFS_DINOV2_WEIGHTS", raising=False)
    with pytest.raises(TfsError, match="--vision-weights FILE or set TFS_DINOV2_WEIGHTS") as exc:
        make_vision_encoder(DINO)
    assert "\n" not in str(exc.value)
    with pytest.raises(TfsError, match="not found.*TFS_DINOV2_WEIGHTS"):
        make_vision_encoder(DINO, tmp_path / "absent.safetensors")
    monkeypatch.setenv("TFS_DINOV2_WEIGHTS", str(tmp_path / "absent.pth"))
    with pytest.raises(TfsError, match="absent.pth.*TFS_DINOV2_WEIGHTS"):
        make_vision_encoder(DINO)


@pytest.mark.parametrize(("edit", "message"), [
    ({"encoder.layer.5.mlp.fc1.weight": None}, r"lacks DINOv2-small keys \(encoder\.layer\.5\.mlp\.fc1\.weight\)"),
    ({"head.weight": torch.zeros(2)}, r"has unexpected DINOv2-small keys \(head\.weight\)"),
    ({"encoder.layer.5.mlp.fc1.weight": torch.zeros(3, 3)}, r"has misshapen DINOv2-small keys"),
])
def test_dinov2_key_problems_are_one_line_errors(reference, tmp_path, edit, message):
    state = placeholders(reference[0])
    for key, value in edit.items():
        state.pop(key) if value is None else state.update({key: value})
    torch.save(state, tmp_path / "w.pt")
    with pytest.raises(TfsError, match=message) as exc:
        make_vision_encoder(DINO, tmp_path / "w.pt")
    assert "\n" not in str(exc.value) and "TFS_DINOV2_WEIGHTS" in str(exc.value)


def test_dinov2_unreadable_weights_are_one_line_errors(tmp_path):
    (tmp_path / "garbage.pth").write_bytes(b"not a checkpoint")
    (tmp_path / "garbage.safetensors").write_bytes(b"not a checkpoint")
    for name in ("garbage.pth", "garbage.safetensors"):
        with pytest.raises(TfsError, match="cannot be read as a state dict") as exc:
            make_vision_encoder(DINO, tmp_path / name)
        assert "\n" not in str(exc.value)


def test_resnet18_is_groupnorm_11m_and_512_wide():
    encoder = make_vision_encoder({"name": "resnet18", "dim": 64, "crop": 0.9})
    assert not any(isinstance(m, nn.modules.batchnorm._BatchNorm) for m in encoder.modules())
    norms = [m for m in encoder.modules() if isinstance(m, nn.GroupNorm)]
    assert len(norms) == 20 and all(m.num_groups == m.num_channels // 16 for m in norms)
    assert sum(p.numel() for p in encoder.parameters()) == 11_176_512
    assert not encoder.frozen and all(p.requires_grad for p in encoder.parameters())
    x = images(2, side=64)
    encoder.train()
    first, second = encoder(x), encoder(x)
    assert first.shape == (2, 512) and not torch.allclose(first, second)
    encoder.eval()
    with torch.no_grad():
        torch.testing.assert_close(encoder(x), encoder(x), rtol=0, atol=0)


def test_crops_are_centred_in_eval_and_random_windows_in_train():
    torch.manual_seed(0)
    encoder = make_vision_encoder({"name": "small_cnn", "dim": 8, "crop": 0.9})
    whole = make_vision_encoder({"name": "small_cnn", "dim": 8, "crop": 1.0})
    whole.load_state_dict(encoder.state_dict())
    x = images(3, side=20)
    with torch.no_grad():
        torch.testing.assert_close(encoder.eval()(x), whole.eval()(x[:, 1:19, 1:19].contiguous()))
    grid = torch.stack(torch.meshgrid(torch.arange(20), torch.arange(20), indexing="ij"), -1)
    coords = torch.cat([grid, torch.zeros(20, 20, 1, dtype=torch.long)], -1).to(torch.uint8).expand(32, -1, -1, -1)
    crops = encoder.train().cropped(coords).long()
    assert crops.shape == (32, 18, 18, 3)
    top, left = crops[:, 0, 0, 0], crops[:, 0, 0, 1]
    assert torch.equal(crops[..., 0], top[:, None, None] + torch.arange(18)[None, :, None].expand(32, 18, 18))
    assert torch.equal(crops[..., 1], left[:, None, None] + torch.arange(18)[None, None, :].expand(32, 18, 18))
    assert top.max() <= 2 and left.max() <= 2 and len(set(zip(top.tolist(), left.tolist(), strict=True))) > 1


def test_spatial_softmax_follows_a_feature_across_the_image():
    pool = SpatialSoftmax(channels=1, keypoints=1)
    with torch.no_grad():
        pool.keypoints.weight.fill_(20.0)
        pool.keypoints.bias.zero_()
    maps = torch.zeros(3, 1, 9, 9)
    maps[0, 0, 4, 1] = maps[1, 0, 4, 7] = maps[2, 0, 8, 4] = 1.0      # left, right, bottom
    (lx, ly), (rx, ry), (bx, by) = pool(maps).tolist()
    assert lx < -0.6 and rx > 0.6 and abs(ly) < 0.05 and abs(ry) < 0.05     # x follows the feature
    assert by > 0.9 and abs(bx) < 0.05                                      # y grows downward


def test_the_pool_option_builds_both_trained_encoders():
    net = make_vision_encoder({"name": "resnet18", "pool": "spatial_softmax", "keypoints": 8})
    assert net.out_dim == 16 and net(images(2, side=64)).shape == (2, 16)
    with pytest.raises(ValueError, match="spatial_softmax"):
        make_vision_encoder({"name": "small_cnn", "dim": 8, "pool": "max"})
    recorded = make_vision_encoder({"name": "small_cnn", "dim": 8})       # a run recorded before `pool`
    assert not any(isinstance(m, SpatialSoftmax) for m in recorded.modules())
    assert {"net.14.weight", "net.14.bias"} <= set(recorded.state_dict())  # the layout its weights have


@pytest.mark.parametrize("pool", ["spatial_softmax", "avg"])
def test_small_cnn_output_and_gradients(pool):
    encoder = make_vision_encoder({"name": "small_cnn", "dim": 32, "crop": 0.9, "pool": pool}).train()
    out = encoder(images(4))
    assert out.shape == (4, 32) and out.dtype == torch.float32 and encoder.out_dim == 32
    out.square().mean().backward()
    assert all(p.grad is not None and p.grad.abs().sum() > 0 for p in encoder.parameters())
    with pytest.raises(ValueError, match="small_cnn"):
        make_vision_encoder({"name": "vit_huge"})


def test_small_cnn_widths_set_its_channels_and_a_recorded_run_keeps_its_own():
    narrow = make_vision_encoder({"name": "small_cnn", "dim": 8, "widths": [8, 16, 32, 64]})
    recorded = make_vision_encoder({"name": "small_cnn", "dim": 8})          # a run recorded before `widths`
    convs = [[m.out_channels for m in e.modules() if isinstance(m, torch.nn.Conv2d) and m.stride == (2, 2)]
             for e in (narrow, recorded)]
    assert convs == [[8, 16, 32, 64], [16, 32, 64, 128]]
    assert narrow(images(2)).shape == recorded(images(2)).shape == (2, 8)
    with pytest.raises(ValueError, match="multiples of 8"):
        make_vision_encoder({"name": "small_cnn", "dim": 8, "widths": [8, 12]})


def tiny_store(path, rgb: np.ndarray | None) -> None:
    """A minimal schema-1 store of two episodes: frames/obs/rgb (when given), obs/state and the episode table."""
    with h5py.File(path, "w") as f:
        if rgb is not None:
            f.create_dataset("frames/obs/rgb", data=rgb, chunks=(4,) + rgb.shape[1:])
        f["frames/obs/state"] = np.zeros((11, 17), np.float32)
        for field, values in (("start", [0, 6]), ("length", [6, 5]), ("split", [0, 1])):
            f[f"episodes/{field}"] = np.asarray(values)
        f.create_group("features")
        f.attrs["schema_version"] = STORE_SCHEMA


def test_cache_vision_features_matches_the_encoder(tmp_path):
    torch.manual_seed(0)
    path = tmp_path / "store.h5"
    rgb = images(11, side=32).numpy()
    tiny_store(path, rgb)
    encoder = make_vision_encoder({"name": "small_cnn", "dim": 16, "crop": 0.9}).train()
    done = []
    assert not has_features(path, "vision/cnn")
    cache_vision_features(path, encoder, "cnn", batch=4, progress=done.append)
    assert done == [4, 8, 11] and encoder.training
    with torch.no_grad():
        expected = encoder.eval()(torch.from_numpy(rgb)).numpy()
    assert has_features(path, "vision/cnn")
    store = TrainingStore(path)
    features = store.file["features/vision/cnn"]
    assert features.dtype == np.float32 and features.shape == (11, 16)
    np.testing.assert_allclose(features[()], expected, rtol=0, atol=1e-6)
    assert dict(features.attrs) == {"encoder": "small_cnn", "out_dim": 16}
    assert list(store.file["features/vision"]) == ["cnn"]
    store.close()
    cache_vision_features(path, make_vision_encoder({"name": "small_cnn", "dim": 8, "crop": 0.9}), "cnn")
    with h5py.File(path, "r") as f:
        assert f["features/vision/cnn"].shape == (11, 8) and list(f["features/vision"]) == ["cnn"]


def test_cache_vision_features_needs_rgb(tmp_path):
    tiny_store(tmp_path / "store.h5", None)
    with pytest.raises(TfsError, match="no RGB stream.*collect"):
        cache_vision_features(tmp_path / "store.h5", make_vision_encoder({"name": "small_cnn", "dim": 8}), "cnn")
    with pytest.raises(TfsError, match="rebuild"):
        has_features(tmp_path / "absent.h5", "vision/cnn")


def test_the_in_domain_encoder_learns_and_policies_read_it_frozen(demos, tmp_path):
    """`tfs train vision` lowers its reconstruction error on held-out frames; a policy with
    policy.vision.name=spatial_ae trains on the cached features of exactly that encoder, keeps its copy,
    and at run time computes from the image the features it trained on."""
    import json
    import shutil

    from tests.helpers import policy_preset
    from tfs_cli.methods.load import load_policy
    from tfs_cli.train.policy import train_policy
    from tfs_cli.train.vision import encoder_name, train_vision

    store = tmp_path / "store.h5"
    shutil.copy(demos[0], store)                     # the session's store stays as it is
    cfg = policy_preset()
    final = train_vision(store, cfg, tmp_path / "vision")
    metrics = [json.loads(line) for line in (tmp_path / "vision/metrics.jsonl").read_text().splitlines()]
    assert final["mse"] < 0.8 * metrics[0]["val_mse"]
    weights = tmp_path / "vision/encoder.safetensors"
    cfg["policy"]["vision"]["name"] = "spatial_ae"
    cfg["train_policy"].update(steps=10, batch=8, val_every=10)
    train_policy(store, cfg, "dp", tmp_path / "dp", tasks=["swiping"], vision_weights=str(weights))
    key = f"features/vision/{encoder_name(weights)}"
    with h5py.File(store, "r") as f:
        cached, frame = f[key][7], f["frames/obs/rgb"][7]
    policy = load_policy(tmp_path / "dp")
    assert policy.vision.frozen and not any(p.requires_grad for p in policy.vision.parameters())
    assert (tmp_path / "dp/vision/encoder.safetensors").read_bytes() == weights.read_bytes()
    with torch.no_grad():
        live = policy.vision(torch.from_numpy(frame[None])).numpy()[0]
    np.testing.assert_allclose(live, cached, atol=1e-5)
    assert policy.model.vision is None and policy.model.spec.rgb == 0        # no CNN in the trained network
    missing = tmp_path / "nothing.safetensors"
    with pytest.raises(TfsError, match="tfs train vision"):
        make_vision_encoder({"name": "spatial_ae", "keypoints": 32}, missing)


def test_pose_targets_are_in_the_tcp_frame():
    """An object 10 cm along the TCP's own x axis, turned as the TCP is, is at (0.1, 0, 0) with identity
    rotation columns in the TCP's frame, whatever the TCP's pose; an unused slot is absent."""
    import mujoco

    from tfs_cli.sim.spatial import rotation_matrix
    from tfs_cli.train.features import pose_targets

    tcp_rot = rotation_matrix(np.array([0.4, -0.3, 1.1]))
    tcp = np.array([0.4, -0.1, 0.3])
    state = np.zeros((1, 17))
    state[0, :3], state[0, 3:9] = tcp, np.r_[tcp_rot[:, 0], tcp_rot[:, 1]]
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, tcp_rot.flatten())
    poses = np.zeros((1, 21))
    poses[0, :7] = np.r_[tcp + tcp_rot @ [0.1, 0.0, 0.0], quat]
    targets, present = pose_targets(poses, state)
    np.testing.assert_allclose(targets[0, :9], [0.1, 0, 0, 1, 0, 0, 0, 1, 0], atol=1e-6)
    assert present[0, :9].all() and not present[0, 9:].any() and not targets[0, 9:].any()


def test_the_pose_objective_locates_the_objects(demos, tmp_path):
    """With train_vision.pose_weight the encoder's keypoints come to predict where the reader is relative to the
    TCP better than its mean position does, on frames it did not train on."""
    import shutil

    from tests.helpers import policy_preset
    from tfs_cli.train.vision import train_vision

    store = tmp_path / "store.h5"
    shutil.copy(demos[0], store)
    cfg = policy_preset(train_vision={"steps": 150, "pose_weight": 1.0, "reconstruction_weight": 0.0})
    untrained = train_vision(store, policy_preset(train_vision={"steps": 1, "pose_weight": 1.0,
                                                                "reconstruction_weight": 0.0}), tmp_path / "v0")
    final = train_vision(store, cfg, tmp_path / "v1")
    assert final["pose_mm"] < 0.7 * untrained["pose_mm"]
    with pytest.raises(TfsError, match="both 0"):
        train_vision(store, policy_preset(train_vision={"pose_weight": 0.0, "reconstruction_weight": 0.0}),
                     tmp_path / "v2")
