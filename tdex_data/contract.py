"""The data contract of tdex: raw file layout, stream names and dataset features.

Everything that names a file, a key, a feature or a value lives here and is imported
elsewhere, never retyped. The raw layout is the Open-Teach recorder's (REFERENCE.md §1);
the dataset layout is tdex's own, written as a LeRobot v3.0 dataset.
"""

from __future__ import annotations

from dataclasses import dataclass

# --- Tactile sensor (XELA uSkin on the Allegro hand) -------------------------------------
NUM_PADS = 15  # pads 0-2 thumb, 3-6 index, 7-10 middle, 11-14 ring; first pad of a finger is its tip
TAXELS_PER_PAD = 16  # 4x4 grid, taxel = row * 4 + col
TAXEL_GRID = 4  # rows (and columns) of taxels in one pad
AXES = ("x", "y", "z")  # x, y shear; z normal force
TACTILE_DIM = NUM_PADS * TAXELS_PER_PAD * len(AXES)  # 720 values per sample

# Pads of each finger, fingertip first (REFERENCE.md §2).
FINGER_PADS: dict[str, tuple[int, ...]] = {
    "thumb": (0, 1, 2),
    "index": (3, 4, 5, 6),
    "middle": (7, 8, 9, 10),
    "ring": (11, 12, 13, 14),
}

# --- Hand and arm ---------------------------------------------------------------------------
NUM_HAND_JOINTS = 16  # joints 0-3 index, 4-7 middle, 8-11 ring, 12-15 thumb
FINGERTIP_ORDER = ("index", "middle", "ring", "thumb")  # order of the 12-D fingertip vector
ARM_POSITION_DIM = 3  # end-effector xyz, metres
ARM_ORIENTATION_DIM = 4  # quaternion x, y, z, w
STATE_DIM = NUM_HAND_JOINTS + ARM_POSITION_DIM + ARM_ORIENTATION_DIM  # 23

# --- Raw recording layout (Open-Teach) -----------------------------------------------------


@dataclass(frozen=True)
class RawStream:
    """One timestamped stream of a recording: an HDF5 file and the arrays it must hold."""

    name: str  # lineage name, used in observation.source_index
    file: str  # file name inside the recording folder
    arrays: dict[str, tuple[int, ...]]  # dataset name -> per-sample shape (all float32)
    nominal_hz: float  # the recorder's rate, for synthesis and sanity checks


TIMESTAMPS_KEY = "timestamps"  # float64 seconds in every .h5 file

TACTILE_STREAM = RawStream(
    name="tactile",
    file="touch_sensor_values.h5",
    arrays={"sensor_values": (NUM_PADS, TAXELS_PER_PAD, len(AXES))},
    nominal_hz=100.0,
)
HAND_STREAM = RawStream(
    name="hand",
    file="allegro_joint_states.h5",
    arrays={
        "positions": (NUM_HAND_JOINTS,),
        "velocitys": (NUM_HAND_JOINTS,),  # sic: the recorder's spelling
        "efforts": (NUM_HAND_JOINTS,),
    },
    nominal_hz=300.0,
)
HAND_COMMAND_STREAM = RawStream(
    name="hand_command",
    file="allegro_commanded_joint_states.h5",
    arrays={"positions": (NUM_HAND_JOINTS,)},
    nominal_hz=300.0,
)
ARM_STREAM = RawStream(
    name="arm",
    file="kinova_cartesian_states.h5",
    arrays={"positions": (ARM_POSITION_DIM,), "orientations": (ARM_ORIENTATION_DIM,)},
    nominal_hz=60.0,
)
H5_STREAMS = (TACTILE_STREAM, HAND_STREAM, HAND_COMMAND_STREAM, ARM_STREAM)

CAMERA_HZ = 30.0  # nominal camera rate
CAMERA_VIDEO_FILE = "cam_{camera}_rgb_video.avi"  # XVID, one frame per metadata timestamp
CAMERA_METADATA_FILE = "cam_{camera}_rgb_video.metadata"  # pickled dict
CAMERA_TIMESTAMPS_KEY = "timestamps"  # per-frame times in the metadata, milliseconds
CAMERA_MS_PER_S = 1000.0  # metadata milliseconds per second (divide: exact for whole ms)


def camera_stream_name(camera: int) -> str:
    """Lineage name of a camera stream, e.g. ``cam_0``."""
    return f"cam_{camera}"


def stream_file(name: str) -> str:
    """The raw file holding a stream's timestamps: ``arm`` -> ``kinova_cartesian_states.h5``."""
    for stream in H5_STREAMS:
        if stream.name == name:
            return stream.file
    if name.startswith("cam_") and name[4:].isdigit():
        return CAMERA_METADATA_FILE.format(camera=int(name[4:]))
    raise KeyError(f"unknown stream {name!r}")


# --- Dataset features (LeRobot v3.0) -------------------------------------------------------
TACTILE = "observation.tactile"
STATE = "observation.state"
EFFORT = "observation.effort"
FINGERTIPS = "observation.fingertips"
ACTION = "action"
SOURCE_TIME = "observation.source_time"
SOURCE_INDEX = "observation.source_index"
CAMERA_KEY = "observation.images.cam_{camera}"

# What each feature holds, for dataset cards and docs.
FEATURE_DESCRIPTIONS = {
    TACTILE: "the raw XELA `sensor_values` sample, flattened (pad, taxel, axis); names like `pad03_taxel07_z`",
    STATE: "16 hand joint positions (rad), arm xyz (m), arm quaternion xyzw",
    EFFORT: "hand joint efforts (the torque of the NN-Torque baseline)",
    FINGERTIPS: "FK of the hand state: index, middle, ring, thumb tip xyz in the palm frame (m)",
    ACTION: "commanded hand joints, then arm xyz and quaternion, at the same step",
    SOURCE_TIME: "the step's time on the recording clock (s); exact only through `tdex_data.read_columns`",
    SOURCE_INDEX: "the raw row used in each stream (lineage): `tactile, hand, hand_command, arm, cam_<i>...`",
}

DATASET_KINDS = ("play", "demo")  # one descriptor per kind in datasets/<kind>.json
TDEX_META_FILE = "meta/tdex_ingest.json"  # our own metadata (lerobot drops unknown info.json keys)
ROBOT_TYPE = "allegro_kinova"


def camera_key(camera: int) -> str:
    """Dataset feature of a camera, e.g. ``observation.images.cam_0``."""
    return CAMERA_KEY.format(camera=camera)


def tactile_names() -> list[str]:
    """Names of the 720 tactile values in storage order (pad, taxel, axis)."""
    return [
        f"pad{pad:02d}_taxel{taxel:02d}_{axis}"
        for pad in range(NUM_PADS)
        for taxel in range(TAXELS_PER_PAD)
        for axis in AXES
    ]


ARM_NAMES = ["arm_x", "arm_y", "arm_z", "arm_qx", "arm_qy", "arm_qz", "arm_qw"]
STATE_NAMES = [f"hand_joint_{j:02d}" for j in range(NUM_HAND_JOINTS)] + ARM_NAMES
ACTION_NAMES = [f"hand_command_{j:02d}" for j in range(NUM_HAND_JOINTS)] + ARM_NAMES
EFFORT_NAMES = [f"hand_effort_{j:02d}" for j in range(NUM_HAND_JOINTS)]
FINGERTIP_NAMES = [f"{finger}_{c}" for finger in FINGERTIP_ORDER for c in "xyz"]


def source_index_names(cameras: list[int]) -> list[str]:
    """Names of the ``observation.source_index`` columns: one raw row per used stream."""
    return [s.name for s in H5_STREAMS] + [camera_stream_name(c) for c in cameras]


def dataset_features(camera_sizes: dict[int, tuple[int, int]]) -> dict[str, dict]:
    """LeRobot feature spec of a tdex dataset with cameras ``{camera: (height, width)}``.

    Every array feature is 1-D (lerobot's edit tools reject N-D features) and no non-image
    feature has "image" in its name (lerobot would treat it as an image).
    """
    cameras = sorted(camera_sizes)
    features: dict[str, dict] = {
        TACTILE: {"dtype": "float32", "shape": (TACTILE_DIM,), "names": tactile_names()},
        STATE: {"dtype": "float32", "shape": (STATE_DIM,), "names": STATE_NAMES},
        EFFORT: {"dtype": "float32", "shape": (NUM_HAND_JOINTS,), "names": EFFORT_NAMES},
        FINGERTIPS: {"dtype": "float32", "shape": (len(FINGERTIP_NAMES),), "names": FINGERTIP_NAMES},
        ACTION: {"dtype": "float32", "shape": (STATE_DIM,), "names": ACTION_NAMES},
        SOURCE_TIME: {"dtype": "float64", "shape": (1,), "names": ["seconds"]},
        SOURCE_INDEX: {
            "dtype": "int64",
            "shape": (len(source_index_names(cameras)),),
            "names": source_index_names(cameras),
        },
    }
    for camera in cameras:
        height, width = camera_sizes[camera]
        features[camera_key(camera)] = {
            "dtype": "video",
            "shape": (height, width, 3),
            "names": ["height", "width", "channels"],
        }
    return features
