"""A flat schematic of the Allegro hand's 15 tactile pads, for drawing readings in 2D.

Fingers stand side by side as columns (thumb, index, middle, ring, as the tactile image
orders them), fingertip pad on top; the thumb sits lower, as on the hand. Units are pad
widths; y grows downwards (image convention).
"""

from __future__ import annotations

import numpy as np

from tdex_data.contract import FINGER_PADS, NUM_PADS

PAD_PITCH = 1.2  # distance between pad centres along a finger
FINGER_PITCH = 1.5  # distance between fingers
PAD_HALF = 0.5  # half the side of a drawn pad
THUMB_DROP = 2.0  # the thumb starts this far below the other fingertips
FINGER_COLUMNS = ("thumb", "index", "middle", "ring")


def pad_centres() -> np.ndarray:
    """(15, 2) centre of every pad, in pad order."""
    centres = np.zeros((NUM_PADS, 2), dtype=np.float32)
    for column, finger in enumerate(FINGER_COLUMNS):
        drop = THUMB_DROP if finger == "thumb" else 0.0
        for along, pad in enumerate(FINGER_PADS[finger]):  # fingertip first
            centres[pad] = (column * FINGER_PITCH, drop + along * PAD_PITCH)
    return centres


def pad_labels() -> list[str]:
    """Name of every pad, e.g. ``index tip``, ``index 2``."""
    labels = [""] * NUM_PADS
    for finger, pads in FINGER_PADS.items():
        for along, pad in enumerate(pads):
            labels[pad] = f"{finger} {'tip' if along == 0 else along + 1}"
    return labels
