"""`tfs view`: a synchronised video (or a contact sheet) of one episode.

Each frame shows the wrist RGB, both fingers' tactile fields (dz as a heat map on one scale
for the whole episode, shear as arrows), the wrench traces with a moving cursor and the
perturbation events, and the task's score so far. Drawn with OpenCV; written as mp4v (or
avc1) under a temporary name and renamed when complete.
"""

from __future__ import annotations

import os
from pathlib import Path

import cv2
import numpy as np

from tfs_cli.atomic import atomic_path
from tfs_cli.data.episode import Episode
from tfs_cli.errors import TfsError

RGB_SCALE, TAXEL = 3, 8                        # px per RGB pixel, px per taxel
PLOT_H = 170
COLOURS = [(60, 60, 230), (60, 180, 60), (230, 120, 40)]     # BGR for x, y, z


def _tactile_image(field: np.ndarray, vmax: float, arrow_mm: float, label: str) -> np.ndarray:
    """One finger (35, 20, 3) mm → BGR image, rows growing upward (toward the gripper base)."""
    dz = np.clip(field[..., 2] / vmax, 0, 1)
    heat = cv2.applyColorMap((dz * 255).astype(np.uint8), cv2.COLORMAP_INFERNO)
    heat = cv2.resize(heat[::-1], (20 * TAXEL, 35 * TAXEL), interpolation=cv2.INTER_NEAREST)
    for i in range(1, 35, 3):
        for j in range(1, 20, 3):
            u, v = field[i, j, 0], field[i, j, 1]
            x0, y0 = int((j + 0.5) * TAXEL), int((34 - i + 0.5) * TAXEL)
            x1, y1 = int(x0 + u / arrow_mm * 2.5 * TAXEL), int(y0 - v / arrow_mm * 2.5 * TAXEL)
            cv2.arrowedLine(heat, (x0, y0), (x1, y1), (255, 255, 0), 1, tipLength=0.3)
    cv2.putText(heat, label, (4, 14), cv2.FONT_HERSHEY_SIMPLEX, 0.4, (255, 255, 255), 1, cv2.LINE_AA)
    return heat


def _wrench_plot(wrench: np.ndarray, times: np.ndarray, events: list[dict], width: int) -> np.ndarray:
    """The whole episode's forces (solid) and torques ×10 (thin) as a BGR strip; x = time."""
    img = np.full((PLOT_H, width, 3), 255, np.uint8)
    # scale to the 99th percentile so that one impact does not flatten the rest (peaks are clipped)
    span = 1.2 * max(float(np.percentile(np.abs(wrench[:, :3]), 99)), float(np.percentile(np.abs(wrench[:, 3:] * 10), 99)), 0.5)
    x = ((times - times[0]) / max(times[-1] - times[0], 1e-6) * (width - 1)).astype(np.int32)
    mid = PLOT_H // 2
    cv2.line(img, (0, mid), (width, mid), (200, 200, 200), 1)
    for col in range(6):
        values = wrench[:, col] * (1 if col < 3 else 10)
        y = np.clip(mid - values / span * (PLOT_H / 2 - 12), 2, PLOT_H - 3).astype(np.int32)
        cv2.polylines(img, [np.stack([x, y], 1)], False, COLOURS[col % 3], 2 if col < 3 else 1, cv2.LINE_AA)
    for event in events:
        ex = int((event["time"] - times[0]) / max(times[-1] - times[0], 1e-6) * (width - 1))
        cv2.line(img, (ex, 0), (ex, PLOT_H), (0, 0, 255), 2)
        cv2.putText(img, event["type"], (ex + 3, 12), cv2.FONT_HERSHEY_SIMPLEX, 0.4, (0, 0, 255), 1, cv2.LINE_AA)
    cv2.putText(img, f"wrench: fx fy fz (N, thick), tx ty tz (x10 N*m, thin); +/-{span:.1f}", (4, PLOT_H - 6),
                cv2.FONT_HERSHEY_SIMPLEX, 0.38, (80, 80, 80), 1, cv2.LINE_AA)
    return img


class EpisodeFrames:
    """Composes frame k of an episode as a BGR image."""

    def __init__(self, episode: Episode):
        arrays, attrs = episode.arrays, episode.attrs
        self.arrays, self.attrs = arrays, attrs
        tactile = arrays["obs/tactile"]
        self.vmax = max(float(np.percentile(tactile[..., 2], 99.5)), 0.05)
        self.arrow_mm = max(float(np.percentile(np.linalg.norm(tactile[..., :2], axis=-1), 99.5)), 0.02)
        self.rgb = arrays.get("obs/rgb")
        side = 96 * RGB_SCALE if self.rgb is None else self.rgb.shape[2] * RGB_SCALE
        self.width = side + 2 * 20 * TAXEL + 20
        self.plot = _wrench_plot(arrays["obs/wrench"], arrays["time/wrench"], attrs.get("events", []), self.width)
        self.top_h = max(35 * TAXEL, side)
        self.height = self.top_h + PLOT_H + 24
        self.height += self.height % 2

    def __len__(self) -> int:
        return len(self.arrays["time/frame"])

    def __getitem__(self, k: int) -> np.ndarray:
        canvas = np.full((self.height, self.width, 3), 30, np.uint8)
        if self.rgb is not None:
            rgb = cv2.resize(self.rgb[k], None, fx=RGB_SCALE, fy=RGB_SCALE, interpolation=cv2.INTER_NEAREST)
            canvas[: rgb.shape[0], : rgb.shape[1]] = rgb[..., ::-1]
        x = (self.rgb.shape[2] if self.rgb is not None else 96) * RGB_SCALE + 10
        for finger, name in enumerate(("left", "right")):
            img = _tactile_image(self.arrays["obs/tactile"][k, finger], self.vmax, self.arrow_mm, name)
            canvas[: img.shape[0], x: x + img.shape[1]] = img
            x += img.shape[1] + 10
        plot = self.plot.copy()
        t = self.arrays["time/frame"]
        cx = int((t[k] - t[0]) / max(t[-1] - t[0], 1e-6) * (self.width - 1))
        cv2.line(plot, (cx, 0), (cx, PLOT_H), (0, 0, 0), 1)
        canvas[self.top_h + 24: self.top_h + 24 + PLOT_H] = plot
        text = f"{self.attrs.get('task')} seed {self.attrs.get('seed')}  t = {t[k]:5.2f} s"
        if "privileged/progress" in self.arrays:
            text += f"  score {self.arrays['privileged/progress'][k]:.0%}  stage {self.arrays['privileged/stage'][k]}"
        cv2.putText(canvas, text, (6, self.top_h + 17), cv2.FONT_HERSHEY_SIMPLEX, 0.45, (255, 255, 255), 1,
                    cv2.LINE_AA)
        return canvas


def write_video(frames: EpisodeFrames, path: Path, fps: float, progress=None) -> str:
    """Encode all frames to `path` (mp4); returns the codec used."""
    with atomic_path(path) as tmp:
        for codec in ("mp4v", "avc1"):
            writer = cv2.VideoWriter(str(tmp), cv2.VideoWriter_fourcc(*codec), fps, (frames.width, frames.height))
            if writer.isOpened():
                break
        else:
            raise TfsError("OpenCV cannot encode mp4 here (neither mp4v nor avc1): use --png for a contact sheet")
        for k in range(len(frames)):
            writer.write(frames[k])
            if progress is not None:
                progress()
        writer.release()
        if os.path.getsize(tmp) == 0:
            raise TfsError("the video encoder wrote nothing: use --png for a contact sheet")
    return codec


def write_contact_sheet(frames: EpisodeFrames, path: Path, count: int = 8) -> None:
    """`count` evenly spaced frames at half size in a grid of 4 columns, as one PNG."""
    picks = np.linspace(0, len(frames) - 1, count).round().astype(int)
    tiles = [cv2.resize(frames[k], None, fx=0.5, fy=0.5, interpolation=cv2.INTER_AREA) for k in picks]
    rows = [np.hstack(tiles[i: i + 4] + [np.zeros_like(tiles[0])] * (4 - len(tiles[i: i + 4])))
            for i in range(0, len(tiles), 4)]
    with atomic_path(path) as tmp:
        if not cv2.imwrite(str(tmp.with_suffix(".png")) if tmp.suffix != ".png" else str(tmp), np.vstack(rows)):
            raise TfsError(f"could not write {path}")
        if tmp.suffix != ".png":
            tmp.with_suffix(".png").replace(tmp)
