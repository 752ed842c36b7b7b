"""The tactile layout as a picture: which pad each 4x4 block of the 16x16 tactile image shows.

The dataset card embeds it, so that a reader of a published dataset sees how the 720 values of
``observation.tactile`` map to the hand without reading code. Drawn from `block_sensor_table`,
the same table `tactile_image` uses, so the figure cannot drift from the data.
"""

from __future__ import annotations

import io

from tdex_data.contract import AXES, FINGER_PADS, TAXEL_GRID
from tdex_data.tactile_image import IMAGE_PADS, IMAGE_SIZE, block_sensor_table

FINGER_COLOURS = {"thumb": "#f4a582", "index": "#92c5de", "middle": "#b8e186", "ring": "#d8b4e2"}
PNG_METADATA = {"Software": None}  # no matplotlib version in the bytes: same layout, same file


def pad_label(sensor: int) -> tuple[str, str]:
    """``(finger, position)`` of a pad, e.g. ``("index", "tip")`` or ``("ring", "pad 3")``."""
    for finger, pads in FINGER_PADS.items():
        if sensor in pads:
            position = pads.index(sensor)
            return finger, "tip" if position == 0 else f"pad {position + 1}"
    raise ValueError(f"no finger holds sensor {sensor}")


def tactile_layout_png(dpi: int = 110) -> bytes:
    """PNG bytes of the 16x16 layout: blocks labelled with sensor, finger and position."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Rectangle

    table = block_sensor_table()
    fig, ax = plt.subplots(figsize=(6.2, 6.6), dpi=dpi)
    for row in range(IMAGE_PADS):
        for col in range(IMAGE_PADS):
            sensor = int(table[row, col])
            x, y = col * TAXEL_GRID, row * TAXEL_GRID
            if sensor < 0:
                ax.add_patch(Rectangle((x, y), TAXEL_GRID, TAXEL_GRID, facecolor="white", hatch="//", edgecolor="0.6"))
                ax.text(
                    x + 2, y + 2, "zero pad", ha="center", va="center", fontsize=9, color="0.3", backgroundcolor="w"
                )
                continue
            finger, position = pad_label(sensor)
            ax.add_patch(Rectangle((x, y), TAXEL_GRID, TAXEL_GRID, facecolor=FINGER_COLOURS[finger], edgecolor="k"))
            ax.text(x + 2, y + 1.6, f"s{sensor}", ha="center", va="center", fontsize=12, weight="bold")
            ax.text(x + 2, y + 2.8, f"{finger} {position}", ha="center", va="center", fontsize=8)
    for line in range(IMAGE_SIZE + 1):  # taxel grid
        width = 1.6 if line % TAXEL_GRID == 0 else 0.3
        ax.axhline(line, color="k", linewidth=width)
        ax.axvline(line, color="k", linewidth=width)
    ax.set(xlim=(0, IMAGE_SIZE), ylim=(IMAGE_SIZE, 0), aspect="equal")
    ax.set_xticks(range(0, IMAGE_SIZE, TAXEL_GRID), [f"{c}" for c in range(0, IMAGE_SIZE, TAXEL_GRID)])
    ax.set_yticks(range(0, IMAGE_SIZE, TAXEL_GRID), [f"{r}" for r in range(0, IMAGE_SIZE, TAXEL_GRID)])
    ax.set_xlabel("pixel column")
    ax.set_ylabel("pixel row")
    ax.set_title(
        f"T-Dex tactile image: 16x16 px, channels {', '.join(AXES)} (x, y shear; z normal)\n"
        "block = one XELA pad of 4x4 taxels (taxel = row*4 + col)\nsN = pad N of observation.tactile",
        fontsize=9,
    )
    fig.tight_layout()
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", metadata=PNG_METADATA)
    plt.close(fig)
    return buffer.getvalue()
