"""Film one dart throw: a filmstrip image (like the thesis's Figure 3.4) or a video.

Usage::

    python scripts/film_dart.py /tmp/throw.png                       # 12 arm + 4 flight frames, good policy
    python scripts/film_dart.py /tmp/throw.png --policy default --variant 2 --seed 3
    python scripts/film_dart.py /tmp/throw.mp4 --slowmo 10           # video (needs imageio, imageio-ffmpeg)

The format follows the file's extension: ``.png``/``.jpg`` give a filmstrip, ``.mp4``/``.gif`` a video. Nothing is
written anywhere but the given path.
"""

import argparse
import os
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")  # offscreen; must precede the first mujoco import

import numpy as np

from envs._mujoco.film import is_video, write_frames
from envs.dart import DEFAULT_KNOTS, GOOD_KNOTS, DartEnv


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("output", type=Path, help="output file (.png/.jpg filmstrip, .mp4/.gif video)")
    parser.add_argument("--policy", choices=("good", "default"), default="good", help="GOOD_KNOTS or DEFAULT_KNOTS")
    parser.add_argument("--variant", type=int, default=0, choices=range(3), help="Dart<variant>-v0")
    parser.add_argument("--seed", type=int, default=0, help="reset seed (noise of Dart1/2)")
    parser.add_argument("--arm-frames", type=int, default=12, help="filmstrip frames of the throw")
    parser.add_argument("--flight-frames", type=int, default=4, help="filmstrip frames of the flight")
    parser.add_argument("--fps", type=int, default=30, help="video frame rate")
    parser.add_argument("--slowmo", type=float, default=10.0, help="video slow-motion factor")
    parser.add_argument("--width", type=int, default=320)
    parser.add_argument("--height", type=int, default=240)
    args = parser.parse_args()

    env = DartEnv(args.variant, render_mode="rgb_array", width=args.width, height=args.height)
    env.reset(seed=args.seed)
    _, score, _, _, info = env.step(GOOD_KNOTS if args.policy == "good" else DEFAULT_KNOTS)
    if is_video(args.output):
        flight_time = env.last_trial["flight"].flight_time
        flight_time = flight_time if np.isfinite(flight_time) else 0.5
        per_second = args.fps * args.slowmo
        n_arm = max(2, round(info["release_time"] * per_second))
        frames = env.film_last_trial(n_arm, max(1, round(flight_time * per_second)))
    else:
        frames = env.film_last_trial(args.arm_frames, args.flight_frames)
    env.close()

    write_frames(args.output, frames, args.fps)
    what = f"Dart{args.variant}, {args.policy} policy"
    print(f"{args.output}: {len(frames)} frames of {what}, miss {info['miss']:+.3f} m, score {score:.4f}")


if __name__ == "__main__":
    main()
