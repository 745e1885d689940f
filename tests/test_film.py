"""The frame writer shared by the film scripts."""

import numpy as np

from envs._mujoco.film import filmstrip, is_video, write_frames


def test_filmstrip_tiles_row_by_row_and_pads_with_white(tmp_path):
    frames = [np.full((2, 3, 3), k, dtype=np.uint8) for k in range(5)]
    sheet = filmstrip(frames, columns=2)
    assert sheet.shape == (6, 6, 3)
    assert sheet[0, 3, 0] == 1 and sheet[2, 0, 0] == 2 and sheet[4, 0, 0] == 4
    assert np.all(sheet[4:, 3:] == 255)
    write_frames(tmp_path / "sub" / "strip.png", frames)
    assert (tmp_path / "sub" / "strip.png").stat().st_size > 0
    assert is_video(tmp_path / "a.MP4") and not is_video(tmp_path / "a.png")
