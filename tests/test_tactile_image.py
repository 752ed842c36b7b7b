import numpy as np
import pytest

from tdex_data.contract import FINGER_PADS, NUM_PADS, TACTILE_DIM, tactile_names
from tdex_data.tactile_image import block_sensor_table, normalize, pad_block, tactile_image

# REFERENCE.md section 2: sensor shown in each 4x4 block, -1 = the all-zero pad
LAYOUT = [
    [-1, 3, 7, 11],
    [0, 4, 8, 12],
    [1, 5, 9, 13],
    [2, 6, 10, 14],
]


def test_block_table_matches_reference_layout():
    np.testing.assert_array_equal(block_sensor_table(), LAYOUT)


def test_column_blocks_are_fingers_with_the_tip_first_where_there_is_room():
    for col, finger in enumerate(["thumb", "index", "middle", "ring"]):
        shown = [s for s in np.array(LAYOUT)[:, col] if s >= 0]
        assert tuple(shown) == FINGER_PADS[finger]


@pytest.mark.parametrize("sensor", range(NUM_PADS))
def test_each_pad_lights_only_its_block_in_row_major_taxel_order(sensor):
    tactile = np.zeros((NUM_PADS, 16, 3), dtype=np.float32)
    tactile[sensor, :, 2] = np.arange(16) + 1  # taxel t gets value t + 1 on z
    image = tactile_image(tactile.reshape(TACTILE_DIM))
    row, col = pad_block(sensor)
    block = image[4 * row : 4 * row + 4, 4 * col : 4 * col + 4, 2]
    np.testing.assert_array_equal(block, (np.arange(16) + 1).reshape(4, 4))
    assert image[..., 2].sum() == block.sum()
    assert not image[..., :2].any()


def test_zero_pad_and_batch_shape():
    batch = np.random.default_rng(0).normal(size=(5, TACTILE_DIM)).astype(np.float32)
    images = tactile_image(batch)
    assert images.shape == (5, 16, 16, 3) and images.dtype == np.float32
    assert not images[:, :4, :4].any()
    np.testing.assert_array_equal(images[3], tactile_image(batch[3]))


def test_names_spell_out_storage_order():
    names = tactile_names()
    assert len(names) == TACTILE_DIM
    assert names[0] == "pad00_taxel00_x"
    assert names[3 * 16 * 3 + 7 * 3 + 2] == "pad03_taxel07_z"


def test_normalize_is_the_original_fixed_scaling():
    np.testing.assert_allclose(normalize(np.array([-2000.0, -1000.0, 0.0, 500.0, 1e6])), [0, 0, 0.5, 0.75, 1])
