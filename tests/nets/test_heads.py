"""Action heads: the conditional temporal U-Net, flow matching, DDPM/DDIM diffusion."""

from __future__ import annotations

import pytest
import torch
from torch import nn

from tfs_cli.errors import TfsError
from tfs_cli.nets.diffusion import Diffusion
from tfs_cli.nets.flow import BETA_CUTOFF, FlowMatching
from tfs_cli.nets.unet import ConditionalResidualBlock, ConditionalUnet1D, SinusoidalEmbedding

MODES = 0.7
NOISE = 0.05
POSITIVE = torch.tensor([0.3, 0.8])            # P(chunk = +0.7) for condition 0 and 1


@pytest.fixture(autouse=True, scope="module")
def one_thread():
    """The nets here are tiny: one thread avoids oversubscription stalls on a shared CPU."""
    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(threads)


class ChunkMLP(nn.Module):
    """A fast stand-in with the U-Net's forward signature: (B, L, A), (B,), (B, C) → (B, L, A)."""

    def __init__(self, length: int, action_dim: int, cond_dim: int, width: int = 128):
        super().__init__()
        self.embed = SinusoidalEmbedding(32)
        self.net = nn.Sequential(nn.Linear(length * action_dim + 32 + cond_dim, width), nn.Mish(),
                                 nn.Linear(width, width), nn.Mish(), nn.Linear(width, length * action_dim))

    def forward(self, sample: torch.Tensor, timestep: torch.Tensor, cond: torch.Tensor) -> torch.Tensor:
        return self.net(torch.cat([sample.flatten(1), self.embed(timestep), cond], dim=-1)).reshape(sample.shape)


def one_hot(which: torch.Tensor) -> torch.Tensor:
    return nn.functional.one_hot(which, 2).float()


def toy_chunks(n: int, generator: torch.Generator) -> tuple[torch.Tensor, torch.Tensor]:
    """(n, 8, 1) chunks, each a constant ±0.7 plus N(0, 0.05²), the mode's odds set by a one-hot condition."""
    which = torch.randint(0, 2, (n,), generator=generator)
    sign = torch.where(torch.rand(n, generator=generator) < POSITIVE[which], MODES, -MODES)
    return sign[:, None, None] + NOISE * torch.randn(n, 8, 1, generator=generator), one_hot(which)


def train(head, net: nn.Module, steps: int, lr: float = 3e-3) -> list[float]:
    generator = torch.Generator().manual_seed(0)
    optimizer = torch.optim.Adam(net.parameters(), lr)
    schedule = torch.optim.lr_scheduler.CosineAnnealingLR(optimizer, steps)
    losses = []
    for _ in range(steps):
        actions, cond = toy_chunks(256, generator)
        loss = head.loss(net, actions, cond, generator)
        optimizer.zero_grad()
        loss.backward()
        optimizer.step()
        schedule.step()
        losses.append(loss.item())
    return losses


def small_unet(cond_dim: int = 6) -> ConditionalUnet1D:
    return ConditionalUnet1D(action_dim=3, cond_dim=cond_dim, down_dims=(16, 32, 64), kernel=3, step_embed=16)


# U-Net

def test_unet_shape_and_length_check():
    torch.manual_seed(0)
    net = small_unet()
    out = net(torch.randn(2, 16, 3), torch.tensor([0.0, 50.0]), torch.randn(2, 6))
    assert out.shape == (2, 16, 3)
    with pytest.raises(ValueError, match="divisible by 4"):
        net(torch.randn(2, 10, 3), torch.tensor([0.0, 50.0]), torch.randn(2, 6))


def test_unet_condition_and_step_act_only_through_film():
    torch.manual_seed(0)
    net = small_unet().eval()
    x, t = torch.randn(1, 16, 3), torch.tensor([10.0])
    cond_a, cond_b = torch.randn(1, 6), torch.randn(1, 6)
    assert not torch.allclose(net(x, t, cond_a), net(x, t, cond_b), atol=1e-4)
    assert not torch.allclose(net(x, t, cond_a), net(x, torch.tensor([90.0]), cond_a), atol=1e-4)
    films = [m.film[1] for m in net.modules() if isinstance(m, ConditionalResidualBlock)]
    assert len(films) == 2 * 3 + 2 + 2 * 2                       # two per level down, two mid, two per level up
    with torch.no_grad():
        for film in films:
            film.weight.zero_()
    torch.testing.assert_close(net(x, t, cond_a), net(x, torch.tensor([90.0]), cond_b), rtol=0, atol=0)


def test_unet_gradient_reaches_every_parameter():
    torch.manual_seed(0)
    net = small_unet()
    net(torch.randn(4, 8, 3), torch.rand(4) * 100, torch.randn(4, 6)).square().mean().backward()
    missing = [name for name, p in net.named_parameters()                # every output row, FiLM scales included
               if p.grad is None or not (p.grad.reshape(len(p), -1).abs().sum(1) > 0).all()]
    assert missing == []


# flow matching

def test_flow_beta_time_law_favours_the_noisy_end():
    generator = torch.Generator().manual_seed(0)
    tau = FlowMatching(time_law="beta").times(20000, generator)
    assert 0 < tau.min() and tau.max() <= BETA_CUTOFF
    assert abs(tau.mean().item() - BETA_CUTOFF * (1 - 0.6)) < 0.02
    torch.manual_seed(0)
    reference = BETA_CUTOFF * (1 - torch.distributions.Beta(1.5, 1.0).sample((20000,)))
    levels = torch.linspace(0.05, 0.95, 19)
    torch.testing.assert_close(tau.quantile(levels), reference.quantile(levels), rtol=0, atol=0.02)
    uniform = FlowMatching(time_law="uniform").times(20000, generator)
    assert abs(uniform.mean().item() - 0.5) < 0.02
    with pytest.raises(ValueError):
        FlowMatching(time_law="logit")


def test_flow_sampling_is_row_independent():
    torch.manual_seed(0)
    net = small_unet().eval()
    head = FlowMatching(steps=4)
    noise, cond = torch.randn(3, 8, 3), torch.randn(3, 6)
    together = head.sample(net, cond, (8, 3), noise=noise)
    for b in range(3):
        alone = head.sample(net, cond[b: b + 1], (8, 3), noise=noise[b: b + 1])
        torch.testing.assert_close(together[b: b + 1], alone, rtol=0, atol=1e-6)
    generator = torch.Generator().manual_seed(1)
    drawn = head.sample(net, cond, (8, 3), generator=generator)
    torch.testing.assert_close(drawn, head.sample(net, cond, (8, 3), noise=torch.randn(3, 8, 3, generator=(
        torch.Generator().manual_seed(1)))), rtol=0, atol=0)


def test_flow_matching_learns_a_two_mode_conditional_distribution():
    torch.manual_seed(0)
    net, head = ChunkMLP(8, 1, 2), FlowMatching()
    losses = train(head, net, 1000)
    assert losses[-1] < 0.5 * losses[0]
    generator = torch.Generator().manual_seed(1)
    for which, positive in enumerate(POSITIVE.tolist()):
        chunks = head.sample(net, one_hot(torch.full((2000,), which)), (8, 1), generator)
        means = chunks.mean(dim=(1, 2))
        up = means > 0
        assert abs(up.float().mean().item() - positive) < 0.15
        for mode, sign in ((up, 1.0), (~up, -1.0)):
            assert abs(means[mode].mean().item() - sign * MODES) < 0.1
            assert means[mode].std().item() < 0.2
        within = (chunks - chunks.mean(dim=1, keepdim=True)).std().item()
        assert 0.5 * NOISE < within < 2 * NOISE


# diffusion

def test_diffusion_corruption_inverts_with_the_schedule():
    head = Diffusion()
    torch.testing.assert_close(head.sample_scheduler.alphas_cumprod, head.train_scheduler.alphas_cumprod)
    x0 = torch.rand(512, 16, 7, dtype=torch.float64) * 2 - 1
    noisy, timesteps, epsilon = head.corrupt(x0, torch.Generator().manual_seed(0))
    assert timesteps.min() == 0 and timesteps.max() == head.train_steps - 1
    alpha = head.train_scheduler.alphas_cumprod.double()[timesteps][:, None, None]
    recovered = (noisy - (1 - alpha).sqrt() * epsilon) / alpha.sqrt()
    torch.testing.assert_close(recovered, x0, rtol=0, atol=1e-5)
    assert (noisy - x0).abs().mean() > 0.1


def test_ddim_with_an_oracle_recovers_the_chunk():
    head = Diffusion(inference_steps=8)
    x0 = torch.rand(4, 16, 7, generator=torch.Generator().manual_seed(0)) * 1.8 - 0.9
    alphas, seen = head.train_scheduler.alphas_cumprod, []

    def oracle(x: torch.Tensor, timestep: torch.Tensor, cond: torch.Tensor) -> torch.Tensor:
        seen.append(timestep[0].item())
        alpha = alphas[timestep.long()][:, None, None]
        return (x - alpha.sqrt() * x0) / (1 - alpha).sqrt()

    sampled = head.sample(oracle, torch.zeros(4, 1), (16, 7), torch.Generator().manual_seed(1))
    assert len(seen) == 8 and seen[0] == head.train_steps - 1 and seen == sorted(seen, reverse=True)
    torch.testing.assert_close(sampled, x0, rtol=0, atol=1e-3)


def test_diffusion_loss_falls_and_samples_rows_independently():
    torch.manual_seed(0)
    net, head = ChunkMLP(8, 1, 2), Diffusion()
    losses = train(head, net, 150)
    assert sum(losses[-10:]) < 0.5 * sum(losses[:10])
    noise, cond = torch.randn(3, 8, 1), one_hot(torch.tensor([0, 1, 1]))
    together = head.sample(net, cond, (8, 1), noise=noise)
    for b in range(3):
        torch.testing.assert_close(together[b: b + 1], head.sample(net, cond[b: b + 1], (8, 1), noise=noise[b: b + 1]),
                                   rtol=0, atol=1e-6)


def test_sample_prediction_recovers_the_chunk_from_an_oracle_and_learns():
    head = Diffusion(inference_steps=8, prediction="sample")
    x0 = torch.rand(4, 16, 7, generator=torch.Generator().manual_seed(0)) * 1.8 - 0.9
    sampled = head.sample(lambda x, t, cond: x0, torch.zeros(4, 1), (16, 7), torch.Generator().manual_seed(1))
    torch.testing.assert_close(sampled, x0, rtol=0, atol=1e-4)
    torch.manual_seed(0)
    net = ChunkMLP(8, 1, 2)
    losses = train(head, net, 150)
    assert sum(losses[-10:]) < 0.5 * sum(losses[:10])


def test_a_bad_prediction_type_is_one_clear_error():
    with pytest.raises(TfsError, match="baselines.dp.prediction must be one of epsilon, sample"):
        Diffusion.from_config({"train_steps": 100, "inference_steps": 8, "prediction": "velocity"}, "dp")
    assert Diffusion.from_config({"train_steps": 100, "inference_steps": 8}, "dp").prediction == "epsilon"
