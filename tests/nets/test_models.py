"""World-model building blocks: causality, identity at init, SIGReg, size."""

import pytest
import torch

from tfs_cli.config import load_preset
from tfs_cli.nets.force import ForceEncoder
from tfs_cli.nets.predictor import AdaLNZeroBlock
from tfs_cli.nets.sigreg import sigreg
from tfs_cli.nets.wm import TacForceWM
from tfs_cli.vocabulary import WM_CONDITIONS


def test_force_encoder_is_causal():
    torch.manual_seed(0)
    encoder = ForceEncoder(32, 16, [1, 2, 4, 8]).eval()
    wrench = torch.randn(2, 64, 6)
    out = encoder(wrench)
    assert out.shape == (2, 16, 32)
    for frame in (0, 5, 11):
        changed = wrench.clone()
        changed[:, 4 * frame + 1:] = torch.randn_like(changed[:, 4 * frame + 1:]) * 10   # everything after sample 4k
        again = encoder(changed)
        torch.testing.assert_close(again[:, : frame + 1], out[:, : frame + 1], rtol=0, atol=0)
        assert not torch.allclose(again[:, frame + 1:], out[:, frame + 1:])


def test_adaln_zero_block_is_the_identity_at_init():
    torch.manual_seed(0)
    block = AdaLNZeroBlock(32, 4)
    x, condition = torch.randn(3, 8, 32), torch.randn(3, 8, 32)
    torch.testing.assert_close(block(x, condition), x, rtol=0, atol=0)


def test_sigreg_separates_gaussian_from_collapsed():
    generator = torch.Generator().manual_seed(0)
    gaussian = torch.randn(512, 64, generator=generator)
    collapsed = torch.zeros(512, 64) + 0.3
    low_rank = torch.randn(512, 2, generator=generator) @ torch.randn(2, 64, generator=generator)
    scores = [sigreg(x, 256, torch.Generator().manual_seed(1)).item() for x in (gaussian, collapsed, low_rank)]
    assert scores[0] < 2.0                                   # the statistic's noise level for N = 512
    assert scores[1] > 50 * scores[0] and scores[2] > 20 * scores[0]


def test_paper_preset_has_the_papers_size():
    model = TacForceWM(load_preset("paper")["wm"])
    assert abs(sum(p.numel() for p in model.parameters()) / 1e6 - 11.8) <= 0.3


@pytest.mark.parametrize("condition", WM_CONDITIONS)
def test_every_condition_runs_and_the_loss_backpropagates(condition):
    cfg = load_preset("test")["wm"]
    model = TacForceWM(cfg, condition)
    h, ahead = cfg["horizon"], cfg["horizon"] + cfg["offset"]
    batch = {"tactile": torch.randn(2, ahead, 2, 35, 20, 3) * 0.1, "wrench": torch.randn(2, 4 * ahead, 6),
             "state": torch.randn(2, ahead, 17), "rgb": torch.randint(0, 255, (2, ahead, 32, 32, 3), dtype=torch.uint8)}
    loss, parts = model.loss(batch, 1.0, 0.09, 16, torch.Generator().manual_seed(0))
    loss.backward()
    assert set(parts) == {"loss", "mse", "dyn", "sigreg"} and torch.isfinite(loss)
    predicted, z = model(batch)
    assert predicted.shape == (2, h, cfg["dim"]) and z.shape == (2, ahead, cfg["dim"])


def test_streaming_step_matches_the_batch_forward():
    """Frame by frame with cached latents gives the same forecast as the whole chunk at once."""
    from tfs_cli.nets.wm import StreamingWM

    torch.manual_seed(0)
    cfg = load_preset("test")["wm"]
    model = TacForceWM(cfg).eval()
    h = cfg["horizon"]
    tactile, wrench = torch.randn(h + 3, 2, 35, 20, 3) * 0.2, torch.randn(h + 3, 4, 6)
    stream = StreamingWM(model)
    for k in range(h + 3):
        predicted, _ = stream.step(tactile[k], wrench[k])
    with torch.no_grad():
        batch = {"tactile": tactile[None, 3:], "wrench": wrench[None, 3:].reshape(1, -1, 6)}
        expected = model.predictor(model.tokenizer(batch["tactile"]), model.encode_condition(batch))[0]
    torch.testing.assert_close(predicted, expected, rtol=1e-5, atol=1e-5)
