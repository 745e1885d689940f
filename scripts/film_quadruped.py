"""Film one quadruped trial: a filmstrip image (like the thesis's Figure 3.5) or a video.

Usage::

    python scripts/film_quadruped.py out.png                 # 16-frame filmstrip of the default gait
    python scripts/film_quadruped.py out.mp4 --policy fast   # video of FAST_ACTION (needs imageio-ffmpeg)
    python scripts/film_quadruped.py out.gif --variant 2 --seed 3

The format follows the file's extension: ``.png``/``.jpg`` give a filmstrip, ``.mp4``/``.gif`` a video.
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")  # offscreen; must precede the first mujoco import

import numpy as np

from envs._mujoco.film import is_video, write_frames
from envs.quadruped import QuadrupedEnv
from envs.quadruped.gait import FAST_ACTION, default_action


def trial_postures(env: QuadrupedEnv, action: np.ndarray, seed: int) -> tuple[np.ndarray, float]:
    """``qpos`` at every simulation step of one trial (segments joined) and the trial's score."""
    env.reset(seed=seed)
    postures, done = [], False
    while not done:
        _, _, terminated, truncated, info = env.step(action)
        postures.append(info["qpos"] if not postures else info["qpos"][1:])
        done = terminated or truncated
    return np.concatenate(postures), info["score"]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("output", type=Path, help="output file (.png/.jpg filmstrip, .mp4/.gif video)")
    parser.add_argument("--policy", choices=("default", "fast"), default="default", help="default gait or FAST_ACTION")
    parser.add_argument("--variant", type=int, default=0, choices=range(4), help="Quadruped<variant>-v0")
    parser.add_argument("--seed", type=int, default=0, help="reset seed (noise of Quadruped2/3)")
    parser.add_argument("--frames", type=int, default=16, help="frames of the filmstrip")
    parser.add_argument("--fps", type=int, default=30, help="video frame rate (real time)")
    parser.add_argument("--width", type=int, default=320)
    parser.add_argument("--height", type=int, default=240)
    args = parser.parse_args()

    env = QuadrupedEnv(args.variant, render_mode="rgb_array", width=args.width, height=args.height)
    action = FAST_ACTION if args.policy == "fast" else default_action()
    postures, score = trial_postures(env, action, args.seed)
    n_frames = round(len(postures) * env.dt * args.fps) if is_video(args.output) else args.frames
    picks = np.linspace(0, len(postures) - 1, n_frames).round().astype(int)
    frames = [env.render_posture(postures[i]) for i in picks]
    env.close()

    write_frames(args.output, frames, args.fps)
    print(f"{args.output}: {len(frames)} frames of Quadruped{args.variant}, {args.policy} gait, score {score:.2f} m")


if __name__ == "__main__":
    main()
