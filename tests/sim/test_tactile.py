"""Simulated pads: each pad lights its own block of the tactile image; forces match MuJoCo's touch sensor."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from tdex_data.contract import NUM_PADS
from tdex_data.tactile_image import pad_block, tactile_image
from tdex_sim.hand import PAD_HALF_THICKNESS, pads
from tdex_sim.scene import Scene, scene_xml
from tdex_sim.tactile import COUNTS_PER_NEWTON, TactileNoise, TactileSensor, taxel_centres

PROBE = '<body name="probe" mocap="true" pos="1 1 1"><geom type="sphere" size="0.004"/></body></worldbody>'


@pytest.fixture(scope="module")
def probed():
    """The hand with a small mocap sphere that can be pressed into any pad."""
    model = mujoco.MjModel.from_xml_string(scene_xml(Scene()).replace("</worldbody>", PROBE))
    return model, mujoco.MjData(model)


def _press(model, data, sensor: int, offset=(0.002, 0.001), depth=0.0008):
    geom = model.geom(f"pad{sensor:02d}").id
    mujoco.mj_forward(model, data)
    rotation, centre = data.geom_xmat[geom].reshape(3, 3), data.geom_xpos[geom]
    data.mocap_pos[0] = centre + rotation @ np.array([*offset, PAD_HALF_THICKNESS + 0.004 - depth])
    mujoco.mj_forward(model, data)


@pytest.mark.parametrize("sensor", range(NUM_PADS))
def test_pressing_a_pad_lights_exactly_its_block(probed, sensor):
    model, data = probed
    _press(model, data, sensor)
    forces = TactileSensor(model).forces(data)
    image = tactile_image(forces.reshape(-1))
    lit = {(r // 4, c // 4) for r, c in np.argwhere(np.abs(image[..., 2]) > 1e-9)}
    assert lit == {pad_block(sensor)}
    assert forces[sensor, :, 2].sum() > 0.05  # pressing reads as positive normal force
    # the taxels add up to what MuJoCo's own touch sensor of that pad reads
    assert forces[sensor, :, 2].sum() == pytest.approx(data.sensordata[sensor], rel=1e-9)


def test_the_blob_sits_under_the_contact(probed):
    model, data = probed
    pad = pads()[3]
    centres = taxel_centres(pad.half_length)
    for offset in ((-0.006, 0.006), (0.006, -0.006)):
        _press(model, data, pad.sensor, offset=offset)
        normal = TactileSensor(model).forces(data)[pad.sensor, :, 2]
        nearest = int(np.argmin(np.sum((centres - np.array(offset)) ** 2, axis=1)))
        assert int(np.argmax(normal)) == nearest


def test_noise_bias_and_drift_are_xela_like(probed):
    model, data = probed
    data.mocap_pos[0] = (1, 1, 1)
    mujoco.mj_forward(model, data)
    noise = TactileNoise(white=2.5, bias=8.0, drift_per_min=6.0)
    sensor = TactileSensor(model, noise, np.random.default_rng(0))
    start = np.stack([sensor.read(data, 0.0) for _ in range(200)])
    later = np.stack([sensor.read(data, 600.0) for _ in range(200)])
    assert start.std(axis=0).mean() == pytest.approx(2.5, rel=0.1)  # white noise
    assert start.mean(axis=0).std() == pytest.approx(8.0, rel=0.1)  # per-episode bias
    drift = (later.mean(axis=0) - start.mean(axis=0)) / 10.0  # counts per minute
    assert drift.std() == pytest.approx(6.0, rel=0.1)
    assert COUNTS_PER_NEWTON > 0 and start.dtype == np.float32
