"""The episode recording renders in the real (native, headless, Vulkan) Rerun viewer, not blank."""

from __future__ import annotations

import shutil
import subprocess

import cv2
import numpy as np
import pytest

from pipelines.cli import main
from tdex_viz.viewer import rerun_binary
from tests.viz.test_episode import _free_port

VULKAN_PACKAGE = "mesa-vulkan-drivers"  # installed by `make test` (Makefile: system-deps)


def _has_vulkan_drivers() -> bool:
    dpkg = shutil.which("dpkg-query")
    if dpkg is None:
        return False
    status = subprocess.run([dpkg, "-W", "-f=${Status}", VULKAN_PACKAGE], capture_output=True, text=True)
    return "install ok installed" in status.stdout


@pytest.mark.slow
def test_headless_viewer_screenshot_shows_the_episode(dataset, tmp_path):
    if not _has_vulkan_drivers():
        pytest.skip(f"Debian package {VULKAN_PACKAGE} is not installed (make test installs it)")
    rrd, shot = tmp_path / "e.rrd", tmp_path / "shot.png"
    assert main(["viz", "episode", str(dataset), f"--save={rrd}"]) == 0
    command = [rerun_binary(), "--headless", "--renderer", "vulkan", "--window-size", "1280x720"]
    command += ["--bind", "127.0.0.1", "--port", str(_free_port()), "--screenshot-to", str(shot), str(rrd)]
    result = subprocess.run(command, capture_output=True, text=True, timeout=180)
    assert result.returncode == 0 and shot.is_file(), result.stderr[-2000:]
    image = cv2.imread(str(shot))
    assert image is not None and image.shape[1] >= 1280
    height, width = image.shape[:2]
    # the first camera view sits left of centre near the top (the blueprint's first column)
    camera_view = image[int(0.1 * height) : int(0.3 * height), int(0.17 * width) : int(0.32 * width)]
    assert camera_view.std() > 15, "the camera view is flat: nothing was drawn"
    colours = np.unique(image.reshape(-1, 3), axis=0)
    assert len(colours) > 2000, f"only {len(colours)} colours: a blank or welcome screen"
    # the viewer's own UI is grey; camera frames, heat maps and plot lines bring colour
    # (measured: welcome screen 0.5 % of pixels, this recording ~6.6 %)
    hsv = cv2.cvtColor(image, cv2.COLOR_BGR2HSV)
    coloured = float(((hsv[..., 1] > 80) & (hsv[..., 2] > 60)).mean())
    assert coloured > 0.02, f"only {100 * coloured:.1f} % coloured pixels: nothing of the recording is drawn"
