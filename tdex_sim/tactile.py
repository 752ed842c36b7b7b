"""Simulated XELA pads: 4x4 taxels x 3 axes per pad from MuJoCo's contact forces.

MuJoCo resolves each contact of a pad geom into a force (``mj_contactForce``, the same
forces its ``touch`` sensor sums: a test checks that the taxel normals of a pad add up to its
``touch`` reading). One contact is a point, far sparser than a taxel grid, so its force is
spread over the pad's taxels with a Gaussian kernel around the contact point (`KERNEL_SIGMA`,
normalised so a pad's readings add up to the contact force): a pressing fingertip lights a
blob, as on the real sensor. Axes are those of the pad geom: x, y shear (across, along the
finger), z normal, positive when pressed. Newtons become sensor counts with `COUNTS_PER_NEWTON`;
then XELA's imperfections are added: white noise, a per-episode bias left over after the
start-up bias subtraction, and a slow linear drift (`TactileNoise`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from tdex_data.contract import AXES, NUM_PADS, TAXEL_GRID, TAXELS_PER_PAD
from tdex_sim.hand import PAD_HALF_WIDTH, pads

KERNEL_SIGMA = 0.003  # m: spread of one contact over the taxels (taxel pitch ~4 mm)
COUNTS_PER_NEWTON = 150.0  # sensor counts per newton on a taxel (contacts reach hundreds, as in REFERENCE §1)


@dataclass(frozen=True)
class TactileNoise:
    """XELA-like imperfections, in sensor counts."""

    white: float = 2.5  # std of independent noise per sample
    bias: float = 8.0  # std of a per-episode offset per value
    drift_per_min: float = 6.0  # std of a per-value linear drift rate, counts per minute


def taxel_centres(half_length: float) -> np.ndarray:
    """(16, 2) taxel centres (x across, y along the finger) in the pad geom frame, taxel = row * 4 + col.

    Row 0 is at the distal end (+y), col 0 at -x.
    """
    cols = (np.arange(TAXEL_GRID) - 1.5) * (2 * PAD_HALF_WIDTH / TAXEL_GRID)
    rows = (1.5 - np.arange(TAXEL_GRID)) * (2 * half_length / TAXEL_GRID)
    return np.array([(cols[c], rows[r]) for r in range(TAXEL_GRID) for c in range(TAXEL_GRID)])


class TactileSensor:
    """Reads all 15 pads of a model: `forces` in newtons, `read` as noisy sensor counts."""

    def __init__(self, model, noise: TactileNoise | None = None, rng: np.random.Generator | None = None):
        import mujoco

        self._mujoco = mujoco
        self.model = model
        self.pads = pads()
        self.geoms = np.array([model.geom(f"pad{p.sensor:02d}").id for p in self.pads])
        self._pad_of_geom = {int(g): i for i, g in enumerate(self.geoms)}
        self._centres = [taxel_centres(p.half_length) for p in self.pads]
        self.noise = noise or TactileNoise(white=0.0, bias=0.0, drift_per_min=0.0)
        self.rng = rng or np.random.default_rng(0)
        shape = (NUM_PADS, TAXELS_PER_PAD, len(AXES))
        self._bias = self.rng.normal(0.0, self.noise.bias, shape)
        self._drift = self.rng.normal(0.0, self.noise.drift_per_min / 60.0, shape)
        self._force = np.zeros(6)

    def forces(self, data) -> np.ndarray:
        """(15, 16, 3) float64 newtons per taxel: shear x, shear y, normal (pressing positive)."""
        out = np.zeros((NUM_PADS, TAXELS_PER_PAD, len(AXES)))
        for i in range(data.ncon):
            contact = data.contact[i]
            for geom, sign in ((contact.geom2, 1.0), (contact.geom1, -1.0)):
                pad = self._pad_of_geom.get(int(geom))
                if pad is None:
                    continue
                self._mujoco.mj_contactForce(self.model, data, i, self._force)
                on_pad = sign * (contact.frame.reshape(3, 3).T @ self._force[:3])  # force on the pad, world
                rotation = data.geom_xmat[self.geoms[pad]].reshape(3, 3)
                local = rotation.T @ on_pad
                where = rotation.T @ (contact.pos - data.geom_xpos[self.geoms[pad]])
                weights = np.exp(-np.sum((self._centres[pad] - where[:2]) ** 2, axis=1) / (2 * KERNEL_SIGMA**2))
                weights /= weights.sum()
                out[pad] += weights[:, None] * np.array([local[0], local[1], -local[2]])
        return out

    def read(self, data, elapsed_s: float) -> np.ndarray:
        """(15, 16, 3) float32 sensor counts at ``elapsed_s`` seconds into the episode."""
        counts = self.forces(data) * COUNTS_PER_NEWTON + self._bias + self._drift * elapsed_s
        if self.noise.white:
            counts = counts + self.rng.normal(0.0, self.noise.white, counts.shape)
        return counts.astype(np.float32)
