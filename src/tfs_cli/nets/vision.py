"""Wrist-camera encoders for the policies: uint8 (B, H, W, 3) images → float32 (B, out_dim) features.

`small_cnn` (a fast strided CNN for the CPU preset) and `resnet18` (Diffusion Policy's ResNet-18 from
scratch, GroupNorm in place of BatchNorm) are trained with the policy: random square crops in train
mode, the centre crop in eval mode. Their last feature map is pooled by `pool`: `spatial_softmax`
(Diffusion Policy's and robomimic's keypoint pooling, which keeps where things are in the image)
or `avg` (global average pooling, nearly blind to position).
`dinov2_small` is DINOv2 ViT-S/14, frozen, its final-layernormed
[CLS] token; its weights are the one file this module reads.
"""

from __future__ import annotations

import os
import pickle
import re
from collections.abc import Callable
from pathlib import Path

import torch
from safetensors import SafetensorError
from safetensors.torch import load_file
from torch import nn
from torch.nn import functional as F

from tfs_cli.errors import TfsError, first_line

VISION_ENCODERS = ("small_cnn", "resnet18", "dinov2_small", "spatial_ae")
POOLS = ("spatial_softmax", "avg")
IMAGENET_MEAN = (0.485, 0.456, 0.406)
IMAGENET_STD = (0.229, 0.224, 0.225)
SMALL_CNN_WIDTHS = (16, 32, 64, 128)   # small_cnn of a run recorded before policy.vision.widths existed
WEIGHTS_ENV = "TFS_DINOV2_WEIGHTS"
# facebook/dinov2-small (mlp_ratio 4 gives the 1536-wide MLP; this transformers has no intermediate_size)
DINOV2_SMALL = {"hidden_size": 384, "num_hidden_layers": 12, "num_attention_heads": 6, "mlp_ratio": 4,
                "patch_size": 14, "image_size": 518, "layerscale_value": 1.0, "layer_norm_eps": 1e-6,
                "hidden_act": "gelu", "qkv_bias": True, "use_swiglu_ffn": False, "drop_path_rate": 0.0}
WEIGHTS_HELP = (f"pass --vision-weights FILE or set {WEIGHTS_ENV} (a .safetensors or .pth state dict of "
                "facebook/dinov2-small or Meta's dinov2_vits14_pretrain.pth)")


class PooledOutput(nn.Module):
    """A transformers vision model as (B, 3, H, W) → (B, D): its pooled output, flattened, or with
    `pool` given, that module applied to its last feature map (B, C, h, w)."""

    def __init__(self, model: nn.Module, pool: nn.Module | None = None):
        super().__init__()
        self.model, self.pool = model, pool

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        out = self.model(pixel_values=x)
        return out.pooler_output.flatten(1) if self.pool is None else self.pool(out.last_hidden_state)


class VisionEncoder(nn.Module):
    """uint8 (B, H, W, 3) → float32 (B, out_dim): crop (side round(crop·min(H, W)); random per sample in
    train mode, centred in eval mode), optional bilinear resize to `image_size`, /255, ImageNet
    normalisation, then `net` on (B, 3, h, w). A frozen encoder stays in eval mode and runs without grad."""

    def __init__(self, name: str, net: nn.Module, out_dim: int, crop: float = 1.0, image_size: int | None = None,
                 frozen: bool = False):
        super().__init__()
        self.name, self.net, self.out_dim, self.crop, self.image_size, self.frozen = (
            name, net, out_dim, crop, image_size, frozen)
        self.keep, self.kept = False, None   # keep: hold the last train-mode output in `kept` (nets.poses)
        mean, std = torch.tensor(IMAGENET_MEAN).view(1, 3, 1, 1), torch.tensor(IMAGENET_STD).view(1, 3, 1, 1)
        self.register_buffer("scale", 1.0 / (255.0 * std), persistent=False)     # (v / 255 - mean) / std, fused
        self.register_buffer("shift", -mean / std, persistent=False)
        if frozen:
            self.requires_grad_(False)
            self.eval()

    def train(self, mode: bool = True) -> VisionEncoder:
        return super().train(mode and not self.frozen)

    def forward(self, rgb: torch.Tensor) -> torch.Tensor:
        with torch.set_grad_enabled(torch.is_grad_enabled() and not self.frozen):
            features = self.net(self.pixels(rgb))
        if self.keep and self.training:
            self.kept = features             # what an auxiliary objective reads after the policy's forward
        return features

    def pixels(self, rgb: torch.Tensor) -> torch.Tensor:
        """uint8 (B, H, W, 3) → the network's normalised float input (B, 3, h, w)."""
        x = self.cropped(rgb).permute(0, 3, 1, 2).float()
        if self.image_size is not None and x.shape[-2:] != (self.image_size, self.image_size):
            x = F.interpolate(x, size=(self.image_size, self.image_size), mode="bilinear", align_corners=False,
                              antialias=True)
        return torch.addcmul(self.shift, x, self.scale)

    def cropped(self, rgb: torch.Tensor) -> torch.Tensor:
        """The square crop of every image, (B, S, S, 3): a random offset per sample in train mode."""
        b, h, w = rgb.shape[:3]
        side = round(self.crop * min(h, w))
        if side == h == w:
            return rgb
        if not self.training:
            top, left = (h - side) // 2, (w - side) // 2
            return rgb[:, top: top + side, left: left + side]
        top = torch.randint(0, h - side + 1, (b,), device=rgb.device).tolist()
        left = torch.randint(0, w - side + 1, (b,), device=rgb.device).tolist()
        # one slice per sample: 15x faster on a CPU than an advanced-indexing gather, the same crops
        return torch.stack([rgb[i, y: y + side, x: x + side] for i, (y, x) in enumerate(zip(top, left, strict=True))])


class SpatialSoftmax(nn.Module):
    """(B, C, h, w) feature map → (B, 2K): the expected image position (x, y in [−1, 1]) of each of K
    learned keypoint maps — a 1×1 convolution C → K, then a softmax over the h·w cells of each map
    (Levine et al. 2016; the pooling of Diffusion Policy's image encoders)."""

    def __init__(self, channels: int, keypoints: int):
        super().__init__()
        self.keypoints = nn.Conv2d(channels, keypoints, 1)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        h, w = x.shape[-2:]
        attention = self.keypoints(x).flatten(2).softmax(-1)                       # (B, K, h·w)
        ys, xs = torch.meshgrid(torch.linspace(-1, 1, h, device=x.device, dtype=x.dtype),
                                torch.linspace(-1, 1, w, device=x.device, dtype=x.dtype), indexing="ij")
        return (attention @ torch.stack([xs.flatten(), ys.flatten()], -1)).flatten(1)


def pooling(pool: str, channels: int, keypoints: int) -> tuple[list[nn.Module], int]:
    """The layers that pool a (B, channels, h, w) map to (B, width), and that width."""
    if pool == "spatial_softmax":
        return [SpatialSoftmax(channels, keypoints)], 2 * keypoints
    if pool == "avg":
        return [nn.AdaptiveAvgPool2d(1), nn.Flatten()], channels
    raise ValueError(f"vision pool must be one of {POOLS}, not {pool!r}")


def conv_stack(widths: tuple[int, ...]) -> list[nn.Module]:
    """One stride-2 convolution per entry of `widths` (its output channels, multiples of 8; 5x5 first,
    then 3x3), each with GroupNorm (8 groups) and GELU."""
    if not widths or any(w <= 0 or w % 8 for w in widths):
        raise ValueError(f"policy.vision.widths must be multiples of 8 (GroupNorm's 8 groups), not {list(widths)}")
    layers, width = [], 3
    for i, out in enumerate(widths):
        layers += [nn.Conv2d(width, out, 5 if i == 0 else 3, stride=2, padding=2 if i == 0 else 1),
                   nn.GroupNorm(8, out), nn.GELU()]
        width = out
    return layers


def small_cnn(dim: int, pool: str = "spatial_softmax", keypoints: int = 32,
              widths: tuple[int, ...] = SMALL_CNN_WIDTHS) -> nn.Sequential:
    """(B, 3, H, W) → (B, dim): `conv_stack(widths)`, `pool` over the last map, and a Linear (built in that
    order: the order the weights are drawn in)."""
    convolutions = conv_stack(widths)
    pooled, pooled_width = pooling(pool, widths[-1], keypoints)
    return nn.Sequential(*convolutions, *pooled, nn.Linear(pooled_width, dim))


def keypoint_cnn(keypoints: int, widths: tuple[int, ...]) -> nn.Sequential:
    """(B, 3, H, W) → (B, 2·keypoints): `conv_stack(widths)` and spatial softmax — the image positions of
    `keypoints` learned feature maps (the encoder of a deep spatial autoencoder, Finn et al. 2016)."""
    return nn.Sequential(*conv_stack(widths), SpatialSoftmax(widths[-1], keypoints))


def replace_submodules(root: nn.Module, match: Callable[[nn.Module], bool],
                       make: Callable[[nn.Module], nn.Module]) -> nn.Module:
    """Replace, in place, every submodule of `root` for which `match` holds by `make(module)`."""
    targets = [name for name, module in root.named_modules() if name and match(module)]
    for name in targets:
        parent_name, _, child = name.rpartition(".")
        parent = root.get_submodule(parent_name) if parent_name else root
        setattr(parent, child, make(getattr(parent, child)))
    return root


def resnet18(pool: str = "spatial_softmax", keypoints: int = 32) -> tuple[PooledOutput, int]:
    """(B, 3, H, W) → (B, D): ResNet-18 (random init) with GroupNorm(channels // 16) for every BatchNorm,
    its 512-channel last map pooled by `pool`; returns the network and D (512, or 2·keypoints)."""
    from transformers import ResNetConfig, ResNetModel

    config = ResNetConfig(layer_type="basic", depths=[2, 2, 2, 2], hidden_sizes=[64, 128, 256, 512],
                          embedding_size=64)
    model = replace_submodules(ResNetModel(config), lambda m: isinstance(m, nn.BatchNorm2d),
                               lambda m: nn.GroupNorm(m.num_features // 16, m.num_features))
    pooled, width = pooling(pool, 512, keypoints)
    return PooledOutput(model, nn.Sequential(*pooled)), width


def dinov2_small(device: str | torch.device | None = None) -> PooledOutput:
    """(B, 3, H, W) → (B, 384): DINOv2 ViT-S/14 (random init), its final-layernormed [CLS] token.
    `device="meta"` builds it without initialising (about 2 s saved) for `load_dinov2` to fill."""
    from transformers import Dinov2Config, Dinov2Model

    with torch.device(device or "cpu"):
        return PooledOutput(Dinov2Model(Dinov2Config(**DINOV2_SMALL)))


_QKV = re.compile(r"^blocks\.(\d+)\.attn\.qkv\.(weight|bias)$")
_META_NAMES = [(r"^cls_token$", "embeddings.cls_token"), (r"^mask_token$", "embeddings.mask_token"),
               (r"^pos_embed$", "embeddings.position_embeddings"),
               (r"^patch_embed\.proj\.", "embeddings.patch_embeddings.projection."),
               (r"^blocks\.(\d+)\.", r"encoder.layer.\1."), (r"\.attn\.proj\.", ".attention.o_proj."),
               (r"\.ls([12])\.gamma$", r".layer_scale\1.lambda1"), (r"^norm\.", "layernorm.")]
_LEGACY_HF_NAMES = [(r"\.attention\.attention\.query\.", ".attention.q_proj."),
                    (r"\.attention\.attention\.key\.", ".attention.k_proj."),
                    (r"\.attention\.attention\.value\.", ".attention.v_proj."),
                    (r"\.attention\.output\.dense\.", ".attention.o_proj.")]


def dinov2_state_dict(raw: dict[str, torch.Tensor]) -> dict[str, torch.Tensor]:
    """A DINOv2 state dict in this transformers' Dinov2Model names, from Hugging Face names (current or
    the Hub's attention.attention.query/..., optionally prefixed `dinov2.`) or the original
    facebookresearch/dinov2 names (fused qkv split into query, key, value)."""
    out = {}
    for key, value in raw.items():
        key = key.removeprefix("dinov2.")
        if match := _QKV.match(key):
            block, kind = match.groups()
            for part, tensor in zip(("q", "k", "v"), value.chunk(3, dim=0), strict=True):
                out[f"encoder.layer.{block}.attention.{part}_proj.{kind}"] = tensor
            continue
        if not key.startswith(("embeddings.", "encoder.", "layernorm.")):
            for pattern, replacement in _META_NAMES:
                key = re.sub(pattern, replacement, key)
        for pattern, replacement in _LEGACY_HF_NAMES:
            key = re.sub(pattern, replacement, key)
        out[key] = value
    return out


def dinov2_weights_path(weights: str | Path | None) -> Path:
    """The weights file: `weights`, else $TFS_DINOV2_WEIGHTS; TfsError when neither names an existing file."""
    given = weights or os.environ.get(WEIGHTS_ENV)
    if not given:
        raise TfsError(f"DINOv2-small weights not given: {WEIGHTS_HELP}")
    path = Path(given).expanduser()
    if not path.is_file():
        raise TfsError(f"DINOv2-small weights not found at {path}: {WEIGHTS_HELP}")
    return path


def read_state_dict(path: Path) -> dict[str, torch.Tensor]:
    """Tensors of a .safetensors file or of a torch .pt/.pth/.bin state dict (loaded with weights_only)."""
    try:
        if path.suffix == ".safetensors":
            state = load_file(str(path))
        elif path.suffix in (".pt", ".pth", ".bin"):
            state = torch.load(path, map_location="cpu", weights_only=True)
        else:
            raise TfsError(f"{path} is neither .safetensors nor .pt/.pth: {WEIGHTS_HELP}")
    except (OSError, RuntimeError, ValueError, EOFError, SafetensorError, pickle.UnpicklingError) as exc:
        first = first_line(exc)
        raise TfsError(f"{path} cannot be read as a state dict ({first}): {WEIGHTS_HELP}") from None
    if not isinstance(state, dict) or not all(isinstance(v, torch.Tensor) for v in state.values()):
        raise TfsError(f"{path} is not a flat state dict of tensors: {WEIGHTS_HELP}")
    return state


def load_dinov2(net: PooledOutput, path: Path) -> None:
    """Load DINOv2-small weights from `path` into `net` (float32 copies that own their memory replace its
    tensors, so `net` may live on the meta device); TfsError on missing, unexpected or misshapen keys."""
    state = dinov2_state_dict(read_state_dict(path))
    expected = {k: v.shape for k, v in net.model.state_dict().items()}
    missing = sorted(expected.keys() - state.keys())
    unexpected = sorted(state.keys() - expected.keys())
    misshapen = sorted(k for k in expected.keys() & state.keys() if state[k].shape != expected[k])
    for problem, keys in (("lacks", missing), ("has unexpected", unexpected), ("has misshapen", misshapen)):
        if keys:
            shown = ", ".join(keys[:3]) + (f" and {len(keys) - 3} more" if len(keys) > 3 else "")
            raise TfsError(f"{path} {problem} DINOv2-small keys ({shown}): {WEIGHTS_HELP}")
    net.model.load_state_dict({k: v.to(torch.float32, memory_format=torch.contiguous_format, copy=True)
                               for k, v in state.items()}, assign=True)


def make_vision_encoder(cfg: dict, weights: str | Path | None = None) -> VisionEncoder:
    """The encoder `cfg["name"]` (one of VISION_ENCODERS). cfg: `dim` (small_cnn's output width), `crop`
    (fraction of the image side the trained encoders keep), `pool` and `keypoints` (the trained
    encoders' pooling; a run recorded before `pool` existed used `avg`), `image_size` (DINOv2's input
    side, px). dinov2_small loads `weights` (or $TFS_DINOV2_WEIGHTS); the trained encoders start at
    random init."""
    name, crop = cfg["name"], cfg.get("crop", 1.0)
    pool, keypoints = cfg.get("pool", "avg"), cfg.get("keypoints", 32)
    if not 0.0 < crop <= 1.0:
        raise ValueError(f"vision crop must be in (0, 1], not {crop}")
    if name == "small_cnn":
        widths = tuple(cfg.get("widths", SMALL_CNN_WIDTHS))
        return VisionEncoder(name, small_cnn(cfg["dim"], pool, keypoints, widths), cfg["dim"], crop=crop)
    if name == "resnet18":
        net, width = resnet18(pool, keypoints)
        return VisionEncoder(name, net, width, crop=crop)
    if name == "spatial_ae":
        encoder = VisionEncoder(name, keypoint_cnn(keypoints, tuple(cfg.get("widths", SMALL_CNN_WIDTHS))), 2 * keypoints)
        if weights is not None:                   # a trained one (`tfs train vision`), frozen
            load_frozen_weights(encoder, Path(weights))
        return encoder
    if name == "dinov2_small":
        path = dinov2_weights_path(weights)
        net = dinov2_small(device="meta")
        load_dinov2(net, path)
        return VisionEncoder(name, net, DINOV2_SMALL["hidden_size"], image_size=cfg.get("image_size", 224),
                             frozen=True)
    raise ValueError(f"vision encoder must be one of {VISION_ENCODERS}, not {name!r}")


def load_frozen_weights(encoder: VisionEncoder, path: Path) -> None:
    """Fill `encoder` from a `tfs train vision` weights file and freeze it; a missing or mismatched file is
    one error line."""
    if not path.is_file():
        raise TfsError(f"{path} does not exist: train the in-domain encoder with `tfs train vision --data STORE "
                       f"--out {path.parent}`, or pass --vision-weights FILE")
    try:
        encoder.net.load_state_dict(load_file(str(path)))
    except (SafetensorError, RuntimeError, OSError) as exc:
        raise TfsError(f"{path} is not a weights file of this encoder ({first_line(exc)}): train it again with "
                       "`tfs train vision` and the same policy.vision sizes") from None
    encoder.frozen = True
    encoder.requires_grad_(False)
    encoder.eval()
