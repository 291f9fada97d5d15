"""Export to a LeRobot dataset v3.0 folder (the layout lerobot ≥ 0.4 reads from a local root).

  meta/info.json                          codebase_version "v3.0", fps 30, features, totals, paths
  meta/stats.json                         per feature and dimension: min, max, mean, std, count, q01…q99
  meta/tasks.parquet                      index `task` (text) → task_index
  meta/episodes/chunk-000/file-000.parquet  one row per episode: length, data and video locations
  data/chunk-000/file-000.parquet         one row per frame, every episode in one file
  videos/observation.images.wrist/chunk-000/file-000.mp4   the wrist RGB of every episode, back to back

LeRobot has one frame rate per dataset, so the 120 Hz wrench of each 30 Hz frame is a (4, 6)
feature, and the tactile field a (2, 35, 20, 3) float array (never video). The video is MPEG-4
Part 2 (`mp4v`), which OpenCV writes everywhere and LeRobot's PyAV/FFmpeg decoders read.
"""

from __future__ import annotations

import json
import shutil
from collections.abc import Callable
from pathlib import Path

import cv2
import numpy as np
import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq

from tfs_cli.data.export import _episodes
from tfs_cli.data.store import episode_files

FPS = 30
VIDEO_KEY = "observation.images.wrist"
ARRAYS = {"observation.state": "obs/state", "observation.tactile": "obs/tactile", "observation.wrench": "obs/wrench",
          "action": "action"}
QUANTILES = {"q01": 0.01, "q10": 0.10, "q50": 0.50, "q90": 0.90, "q99": 0.99}


def _stats(rows: np.ndarray) -> dict:
    """LeRobot's per-dimension statistics of rows (N, ...)."""
    rows = rows.astype(np.float64)
    out = {"min": rows.min(0), "max": rows.max(0), "mean": rows.mean(0), "std": rows.std(0),
           "count": np.array([len(rows)])}
    out.update({name: np.quantile(rows, q, axis=0) for name, q in QUANTILES.items()})
    return {k: v.tolist() for k, v in out.items()}


def export_lerobot(sources: list[Path], out: Path, progress: Callable[[], None] | None = None) -> dict:
    files = [p for s in sources for p in episode_files(s)]
    tmp = out.with_name(f".{out.name}.tmp")
    shutil.rmtree(tmp, ignore_errors=True)
    (tmp / "meta" / "episodes" / "chunk-000").mkdir(parents=True)
    (tmp / "data" / "chunk-000").mkdir(parents=True)
    try:
        frames, episodes, tasks, names = [], [], {}, {}
        columns: dict[str, list[np.ndarray]] = {k: [] for k in ARRAYS}
        rgb_sample, writer, video_time, index = [], None, 0.0, 0
        shape = None
        for episode_index, (_, episode) in enumerate(_episodes(sources)):
            arrays, n = episode.arrays, episode.frames
            task = f"{episode.attrs.get('task')} ({episode.attrs.get('setting')})"
            task_index = tasks.setdefault(task, len(tasks))
            for key, source in ARRAYS.items():
                columns[key].append(arrays[source].astype(np.float32))
            names.setdefault("observation.state", episode.names.get("obs/state"))
            row = {"episode_index": episode_index, "tasks": [task], "length": n, "dataset_from_index": index,
                   "dataset_to_index": index + n, "data/chunk_index": 0, "data/file_index": 0}
            if "obs/rgb" in arrays:
                rgb = arrays["obs/rgb"]
                if writer is None:
                    shape = rgb.shape[1:]
                    video = tmp / "videos" / VIDEO_KEY / "chunk-000" / "file-000.mp4"
                    video.parent.mkdir(parents=True)
                    writer = cv2.VideoWriter(str(video), cv2.VideoWriter_fourcc(*"mp4v"), FPS, (shape[1], shape[0]))
                for image in rgb:
                    writer.write(image[..., ::-1])
                rgb_sample.append(rgb[:: max(1, n // 20)].reshape(-1, 3) / 255.0)
                row.update({f"videos/{VIDEO_KEY}/chunk_index": 0, f"videos/{VIDEO_KEY}/file_index": 0,
                            f"videos/{VIDEO_KEY}/from_timestamp": video_time,
                            f"videos/{VIDEO_KEY}/to_timestamp": video_time + n / FPS})
                video_time += n / FPS
            frames.append(pd.DataFrame({
                "timestamp": (np.arange(n) / FPS).astype(np.float32), "frame_index": np.arange(n, dtype=np.int64),
                "episode_index": np.full(n, episode_index, np.int64), "index": np.arange(index, index + n, dtype=np.int64),
                "task_index": np.full(n, task_index, np.int64)}))
            episodes.append(row)
            index += n
            if progress is not None:
                progress()
        if writer is not None:
            writer.release()
        data = pd.concat(frames, ignore_index=True)
        table = pa.Table.from_pandas(data, preserve_index=False)
        stats = {}
        for key, parts in columns.items():
            stacked = np.concatenate(parts)
            table = table.append_column(key, _nested(stacked))        # fixed-shape arrays, as nested lists
            stats[key] = _stats(stacked)
        pq.write_table(table, tmp / "data" / "chunk-000" / "file-000.parquet")
        _to_parquet(pd.DataFrame(episodes), tmp / "meta" / "episodes" / "chunk-000" / "file-000.parquet")
        _to_parquet(pd.DataFrame({"task_index": list(tasks.values())}, index=pd.Index(list(tasks), name="task")),
                    tmp / "meta" / "tasks.parquet")
        for key in ("timestamp", "frame_index", "episode_index", "index", "task_index"):
            stats[key] = _stats(data[key].to_numpy()[:, None])
        features = _features(columns, names, shape)
        if rgb_sample:
            image = _stats(np.concatenate(rgb_sample))
            stats[VIDEO_KEY] = {k: np.asarray(v).reshape(-1, 1, 1).tolist() for k, v in image.items() if k != "count"}
            stats[VIDEO_KEY]["count"] = image["count"]
        info = {"codebase_version": "v3.0", "robot_type": "xarm7_2f85_xense_sim", "total_episodes": len(episodes),
                "total_frames": index, "total_tasks": len(tasks), "chunks_size": 1000, "data_files_size_in_mb": 100,
                "video_files_size_in_mb": 200, "fps": FPS, "splits": {"train": f"0:{len(episodes)}"},
                "data_path": "data/chunk-{chunk_index:03d}/file-{file_index:03d}.parquet",
                "video_path": "videos/{video_key}/chunk-{chunk_index:03d}/file-{file_index:03d}.mp4" if rgb_sample else None,
                "features": features}
        (tmp / "meta" / "info.json").write_text(json.dumps(info, indent=2))
        (tmp / "meta" / "stats.json").write_text(json.dumps(stats, indent=2))
        shutil.rmtree(out, ignore_errors=True)
        tmp.rename(out)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return {"episodes": len(files), "frames": index, "tasks": len(tasks)}


def _to_parquet(frame: pd.DataFrame, path: Path) -> None:
    frame.to_parquet(path)


def _nested(array: np.ndarray) -> pa.Array:
    """(N, d1, …, dk) → a column of N nested lists (list<…list<float>>), as HF datasets' ArrayKD stores them."""
    column = pa.array(np.ascontiguousarray(array).reshape(-1))
    for dim in reversed(array.shape[1:]):
        count = len(column) // dim
        column = pa.ListArray.from_arrays(pa.array(np.arange(count + 1, dtype=np.int32) * dim), column)
    return column


def _features(columns: dict, names: dict, shape: tuple | None) -> dict:
    features = {}
    if shape is not None:
        features[VIDEO_KEY] = {"dtype": "video", "shape": list(shape), "names": ["height", "width", "channels"],
                               "info": {"video.fps": FPS, "video.codec": "mpeg4", "video.pix_fmt": "yuv420p",
                                        "video.is_depth_map": False, "has_audio": False}}
    dims = {"observation.tactile": ["finger", "row", "col", "channel"], "observation.wrench": ["sample", "axis"]}
    for key, parts in columns.items():
        item_shape = list(parts[0].shape[1:])
        feature_names = names.get(key) or dims.get(key) or [f"{key.split('.')[-1]}_{i}" for i in range(item_shape[0])]
        if key == "action":
            feature_names = ["d_pos_x", "d_pos_y", "d_pos_z", "d_rot_x", "d_rot_y", "d_rot_z", "gripper_width"]
        features[key] = {"dtype": "float32", "shape": item_shape, "names": feature_names}
    for key in ("timestamp",):
        features[key] = {"dtype": "float32", "shape": [1], "names": None}
    for key in ("frame_index", "episode_index", "index", "task_index"):
        features[key] = {"dtype": "int64", "shape": [1], "names": None}
    return features
