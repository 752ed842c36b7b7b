"""The simulated hand: kinematics agree with the ingestion FK; the model is what the contract says."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from tdex_data.contract import FINGER_PADS, FINGERTIP_ORDER, NUM_HAND_JOINTS, NUM_PADS
from tdex_data.kinematics import allegro_right_hand, fingertips
from tdex_sim.hand import hand_joint_names, pads
from tdex_sim.scene import build_model


@pytest.fixture(scope="module")
def model():
    return build_model()


def _set_hand(model, data, q):
    for name, value in zip(hand_joint_names(), q, strict=True):
        data.qpos[model.jnt_qposadr[model.joint(name).id]] = value


def test_fingertip_sites_are_where_the_ingestion_fk_puts_them(model):
    data = mujoco.MjData(model)
    hand = allegro_right_hand()
    rng = np.random.default_rng(7)
    palm = model.body("base_link").id
    for _ in range(50):
        q = rng.uniform(hand.lower, hand.upper)
        data.qpos[:6] = rng.uniform(-0.2, 0.2, 6)  # anywhere the wrist puts the palm
        _set_hand(model, data, q)
        mujoco.mj_kinematics(model, data)
        rotation, origin = data.xmat[palm].reshape(3, 3), data.xpos[palm]
        sim = [rotation.T @ (data.site_xpos[model.site(f"{f}_tip_site").id] - origin) for f in FINGERTIP_ORDER]
        np.testing.assert_allclose(np.concatenate(sim), fingertips(q), atol=1e-6)


def test_joint_limits_and_actuators_follow_the_kinematics_file(model):
    hand = allegro_right_hand()
    names = hand_joint_names()
    assert len(names) == NUM_HAND_JOINTS and model.nu == NUM_HAND_JOINTS + 6
    for index, name in enumerate(names):
        joint = model.joint(name).id
        np.testing.assert_allclose(model.jnt_range[joint], [hand.lower[index], hand.upper[index]])
        actuator = model.actuator(f"act_{name}")
        assert model.actuator_trnid[actuator.id][0] == joint  # actuator i drives joint i of the 16-vector
        assert actuator.id == index


def test_pads_follow_the_sensor_order(model):
    listed = pads()
    assert [p.sensor for p in listed] == list(range(NUM_PADS))
    for finger, sensors in FINGER_PADS.items():
        assert [p.finger for p in listed if p.sensor in sensors] == [finger] * len(sensors)
        assert listed[sensors[0]].body == f"{finger}_tip"  # fingertip first
    for pad in listed:
        assert model.geom(f"pad{pad.sensor:02d}").bodyid == model.body(pad.body).id


def test_the_hand_does_not_touch_itself_at_rest(model):
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    assert data.ncon == 0
