"""Throughput peer: robosuite's Lift task (Panda arm, OSC_POSE controller).

Runs inside .venv-robosuite (see setup_robosuite.sh), not the tfs venv.
Builds Lift at control_freq 20 with one eye-in-hand camera (or none), warms
up, then times N env.step calls with small random actions. Env creation and
any resets are kept out of the timed region. Prints one JSON line on stdout;
robosuite's own logging goes to stderr.

    MUJOCO_GL=egl .venv-robosuite/bin/python benchmarks/performance/peers/robosuite_lift.py --frames 300
"""

import argparse
import contextlib
import json
import logging
import os
import sys
import time

os.environ.setdefault("MUJOCO_GL", "egl")

import numpy as np

WARMUP_STEPS = 10
CAMERA = "robot0_eye_in_hand"


def controller_config():
    """Panda's composite config with its right arm explicitly set to OSC_POSE."""
    from robosuite.controllers import load_composite_controller_config, load_part_controller_config

    config = load_composite_controller_config(robot="Panda")
    arm = load_part_controller_config(default_controller="OSC_POSE")
    arm["gripper"] = {"type": "GRIP"}
    config["body_parts"]["right"] = arm
    return config


def make_env(camera_size, seed):
    import robosuite

    if camera_size is None:
        camera = dict(has_offscreen_renderer=False, use_camera_obs=False, camera_names=[])
    else:
        camera = dict(
            has_offscreen_renderer=True,
            use_camera_obs=True,
            camera_names=CAMERA,
            camera_heights=camera_size,
            camera_widths=camera_size,
        )
    return robosuite.make(
        "Lift",
        robots="Panda",
        controller_configs=controller_config(),
        control_freq=20,
        has_renderer=False,
        seed=seed,
        **camera,
    )


def run(env, frames, rng):
    """Time `frames` steps (after warm-up); reset time is excluded."""
    low, high = env.action_spec

    def act():
        return np.clip(rng.uniform(-0.1, 0.1, size=low.shape), low, high)

    env.reset()
    for _ in range(WARMUP_STEPS):
        env.step(act())
    env.reset()

    elapsed = 0.0
    for _ in range(frames):
        action = act()
        start = time.perf_counter()
        _, _, done, _ = env.step(action)
        elapsed += time.perf_counter() - start
        if done:
            env.reset()
    return elapsed


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=600)
    parser.add_argument("--camera-size", type=int, default=96)
    parser.add_argument("--no-camera", action="store_true")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    camera_size = None if args.no_camera else args.camera_size

    # robosuite logs (and sometimes prints) on import and env creation.
    with contextlib.redirect_stdout(sys.stderr):
        import mujoco
        import robosuite

        logging.getLogger("robosuite_logs").setLevel(logging.ERROR)
        env = make_env(camera_size, args.seed)
        seconds = run(env, args.frames, np.random.default_rng(args.seed))
        env.close()

    print(json.dumps({
        "peer": "robosuite Lift (Panda, OSC_POSE)",
        "frames": args.frames,
        "fps": round(args.frames / seconds, 1),
        "seconds": round(seconds, 3),
        "control_hz": 20,
        "camera": camera_size,
        "robosuite": robosuite.__version__,
        "mujoco": mujoco.__version__,
    }))


if __name__ == "__main__":
    main()
