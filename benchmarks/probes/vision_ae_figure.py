"""A picture of the frozen in-domain camera encoder (`tfs train vision`): wrist frames of a few episodes
with the encoder's keypoints drawn on them, beside the decoder's reconstruction from those keypoints alone.

    python benchmarks/probes/vision_ae_figure.py runs/vision/default data/wiping data/swiping data/locking \\
        --out docs/img/spatial_ae.png
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import torch

from tfs_cli.checkpoints import load_weights, read_config
from tfs_cli.data.episode import read_episode
from tfs_cli.nets.vision import make_vision_encoder
from tfs_cli.plots import plt, save_figure
from tfs_cli.train.vision import SpatialAutoencoder


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run", type=Path)
    parser.add_argument("datasets", type=Path, nargs="+")
    parser.add_argument("--frame", type=int, default=150, help="frame of each dataset's first episode")
    parser.add_argument("--out", type=Path, required=True)
    args = parser.parse_args()
    config = read_config(args.run)
    vision, side = config["preset"]["policy"]["vision"], config["preset"]["train_vision"]["decoder_side"]
    model = SpatialAutoencoder(make_vision_encoder(vision), side)
    load_weights(model, args.run)
    model.eval()
    fig, axes = plt.subplots(2, len(args.datasets), figsize=(2.6 * len(args.datasets), 5.4), squeeze=False)
    for col, folder in enumerate(args.datasets):
        episode = read_episode(sorted((folder / "episodes").glob("*.h5"))[0])
        rgb = episode.arrays["obs/rgb"]
        frame = rgb[min(args.frame, len(rgb) - 1)]
        with torch.no_grad():
            batch = torch.from_numpy(frame[None])
            keypoints = model.encoder(batch).view(-1, 2).numpy()
            image = model.decoder(model.encoder(batch)).view(3, side, side)
        shown = image * model.encoder.scale.new_tensor([0.229, 0.224, 0.225]).view(3, 1, 1)
        shown = (shown + model.encoder.scale.new_tensor([0.485, 0.456, 0.406]).view(3, 1, 1)).clamp(0, 1)
        h, w = frame.shape[:2]
        axes[0, col].imshow(frame)
        axes[0, col].scatter((keypoints[:, 0] + 1) / 2 * (w - 1), (keypoints[:, 1] + 1) / 2 * (h - 1), s=9,
                             c=np.arange(len(keypoints)), cmap="tab20", edgecolors="white", linewidths=0.4)
        axes[0, col].set_title(f"{folder.name}, frame {min(args.frame, len(rgb) - 1)}", fontsize=8)
        axes[1, col].imshow(shown.permute(1, 2, 0).numpy(), interpolation="nearest")
        axes[1, col].set_title(f"decoded from {len(keypoints)} keypoints", fontsize=8)
        for ax in axes[:, col]:
            ax.axis("off")
    fig.suptitle("Frozen in-domain encoder: keypoints (top) and what they reconstruct (bottom)", fontsize=9)
    save_figure(fig, args.out)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
