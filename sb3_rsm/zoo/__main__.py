"""``python -m sb3_rsm.zoo {train,enjoy,record_video,...} [rl-zoo3 options]``: see :mod:`sb3_rsm.zoo`."""

from sb3_rsm.zoo import main

if __name__ == "__main__":  # SubprocVecEnv workers import this module as __mp_main__: do nothing then
    main()
