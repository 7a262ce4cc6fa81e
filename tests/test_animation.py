"""plot_run.sh --animate: an animation of a run from its bag alone."""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from conftest import ROOT
from field_server.plotting import animation_frames


def test_the_frames_spread_evenly_over_the_run() -> None:
    assert np.array_equal(animation_frames(5, 15, 15.0), np.arange(5))  # fewer samples than frames: all
    frames = animation_frames(6001, 10, 20.0)
    assert len(frames) == 200 and frames[0] == 0 and frames[-1] == 6000
    assert np.ptp(np.diff(frames)) <= 1


@pytest.mark.ros
def test_plot_run_animates_a_bag(tmp_path: Path, default_run: tuple[Path, Path]) -> None:
    shutil.copytree(default_run[1], tmp_path / "run")  # the animation goes beside the bag

    def plot(*args: str) -> subprocess.CompletedProcess:
        return subprocess.run(
            [str(ROOT / "scripts" / "plot_run.sh"), str(tmp_path / "run"), *args], capture_output=True, text=True
        )

    proc = plot("--animate", "--fps", "5", "--length", "2")
    assert proc.returncode == 0, proc.stderr
    gif = tmp_path / "run" / "run.gif"  # next to the bag by default
    assert f"wrote {gif} (10 frames at 5 frames/s)" in proc.stdout and "animating [" in proc.stderr
    with Image.open(gif) as im:
        assert getattr(im, "n_frames", 1) == 10 and im.size[0] > 300
    mp4 = plot("--animate", "--format", "mp4", "--length", "1")
    if shutil.which("ffmpeg"):
        assert mp4.returncode == 0 and (tmp_path / "run" / "run.mp4").stat().st_size > 0
    else:
        assert mp4.returncode == 2 and "an MP4 needs ffmpeg" in mp4.stderr
    bad = plot("--animate", "--fps", "0")
    assert bad.returncode == 2 and "--fps 0" in bad.stderr
