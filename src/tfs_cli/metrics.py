"""How a model's output compares with the truth, for the trainer's validation and for `tfs eval`: the
latent metrics of a world model's forecast (with the copy-the-present baseline), and the action error
of a policy's sampled chunks."""

from __future__ import annotations

import numpy as np
import torch
from torch.nn import functional as F


def latent_metrics(predicted: torch.Tensor, target: torch.Tensor) -> dict[str, float]:
    """MSE, relative MSE (over the target's variance), cosine similarity and symmetric KL.

    KL_sym is taken between the softmax distributions of each predicted and target latent
    vector over its dimensions: ½[KL(p‖q) + KL(q‖p)], averaged over vectors.
    """
    mse = F.mse_loss(predicted, target).item()
    variance = target.reshape(-1, target.shape[-1]).var(0).mean().item()
    cosine = F.cosine_similarity(predicted, target, dim=-1).mean().item()
    log_p, log_q = F.log_softmax(predicted, -1), F.log_softmax(target, -1)
    kl = 0.5 * ((log_p.exp() * (log_p - log_q)).sum(-1) + (log_q.exp() * (log_q - log_p)).sum(-1)).mean().item()
    return {"mse": mse, "rel_mse": mse / max(variance, 1e-12), "cosine": cosine, "kl_sym": kl}


def forecast_metrics(model, sampler, batches: int, size: int, device: torch.device, per_window: bool = False) -> dict:
    """Latent metrics of a `TacForceWM`'s forecast on a `WindowSampler`'s windows, and of the copy baseline.

    The copy baseline forecasts each frame t + Δ as the latent of frame t; `skill` is
    1 − MSE / copy MSE, positive when the model beats copying the present. `per_window` adds
    `window_mse` (batches·size,): each window's MSE in batch order, whose mean is `mse` — the same
    windows for every model on one sampler seed, so two runs on one tokenizer compare window by window.
    """
    model.eval()
    predicted, target, copied = [], [], []
    with torch.no_grad():
        for k in range(batches):
            batch = {n: v.to(device) for n, v in sampler.batch(k, size).items()}
            zhat, z = model(batch)
            predicted.append(zhat.float().cpu())
            target.append(z[:, model.offset: model.offset + model.horizon].float().cpu())
            copied.append(z[:, : model.horizon].float().cpu())
    target, predicted = torch.cat(target), torch.cat(predicted)
    metrics = latent_metrics(predicted, target)
    copy = latent_metrics(torch.cat(copied), target)
    windows = {"window_mse": [float(f"{v:.6g}") for v in (predicted - target).pow(2).flatten(1).mean(1).tolist()]}
    return {**metrics, "copy_mse": copy["mse"], "copy_cosine": copy["cosine"],
            "skill": 1.0 - metrics["mse"] / max(copy["mse"], 1e-12), **(windows if per_window else {})}


@torch.no_grad()
def action_error(model, sampler, batches: int, size: int, device: torch.device, seed: int) -> dict:
    """Mean absolute error (in normalised action units, [−1, 1] per channel) of a `ChunkPolicy`'s sampled
    chunks against the demonstrated ones, and the head's loss, over fixed batches of a `PolicySampler`."""
    model.eval()
    errors, losses = [], []
    for k in range(batches):
        batch = {n: v.to(device) for n, v in sampler.batch(k, size).items()}
        generator = torch.Generator().manual_seed(seed + k)
        noise = torch.randn(size, sampler.spec.actions, batch["action"].shape[-1], generator=generator).to(device)
        predicted = model.sample(batch, noise=noise)
        norm = model.normalizer
        errors.append((norm.action(predicted) - norm.action(batch["action"])).abs().mean().item())
        losses.append(model.loss(batch, torch.Generator().manual_seed(seed + k))[0].item())
    return {"action_error": float(np.mean(errors)), "loss": float(np.mean(losses))}


@torch.no_grad()
def pose_error(model, sampler, batches: int, size: int, device: torch.device) -> float:
    """Mean position error (mm) of a `ChunkPolicy`'s pose probe (`nets.poses`) on the current frames of fixed
    batches of a `PolicySampler`, its camera encoder in eval mode (the centre crop the policy acts on)."""
    model.eval()
    encoder, errors = model.camera_encoder(), []
    for k in range(batches):
        batch = {n: v.to(device) for n, v in sampler.batch(k, size).items()}
        errors.append(model.pose_probe.position_error_mm(encoder(batch["rgb"][:, -1]), batch["pose_targets"],
                                                        batch["pose_present"]))
    return float(np.nanmean(errors))
