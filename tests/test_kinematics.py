import json

import numpy as np
import pytest

from tdex_data.kinematics import KINEMATICS_FILE, allegro_right_hand, fingertips

TOLERANCE_M = 1e-9  # the reference poses were cross-checked with ikpy and MuJoCo


def _poses():
    data = json.loads(KINEMATICS_FILE.read_text())
    return [(p["name"], np.array(p["q"]), np.array(p["fingertips"])) for p in data["test_poses"]]


@pytest.mark.parametrize(("name", "q", "tips"), _poses(), ids=[p[0] for p in _poses()])
def test_fingertips_match_known_poses(name, q, tips):
    assert np.abs(fingertips(q) - tips).max() < TOLERANCE_M


def test_batch_equals_single_pose():
    q = np.stack([p[1] for p in _poses()])
    batch = fingertips(q)
    assert batch.shape == (len(q), 12)
    for row, pose in zip(batch, q, strict=True):
        np.testing.assert_array_equal(row, fingertips(pose))


def test_angles_are_clipped_to_limits_as_open_teach():
    hand = allegro_right_hand()
    beyond = hand.upper + 0.5
    np.testing.assert_allclose(fingertips(beyond), fingertips(hand.upper), atol=1e-12)


def test_fingers_move_independently():
    q = np.clip(np.zeros(16), allegro_right_hand().lower, allegro_right_hand().upper)
    bent = q.copy()
    bent[5] += 0.8  # middle finger proximal joint
    delta = np.linalg.norm((fingertips(bent) - fingertips(q)).reshape(4, 3), axis=1)
    assert delta[1] > 0.03  # middle tip moved centimetres
    assert np.allclose(delta[[0, 2, 3]], 0.0)


def test_rejects_wrong_joint_count():
    with pytest.raises(ValueError, match="16"):
        fingertips(np.zeros(15))
