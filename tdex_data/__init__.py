"""tdex_data: raw tactile teleoperation recordings -> LeRobot v3.0 datasets.

The stages, each one call:

>>> from tdex_data import IngestConfig, SynthConfig, ingest, synthesize, validate  # doctest: +SKIP
>>> synthesize(SynthConfig(out="raw/play", kind="play", recordings=2, seconds=30))  # doctest: +SKIP
>>> report = ingest(IngestConfig(raw_root="raw/play", output_root="ds/play", repo_id="lab/play"))  # doctest: +SKIP
>>> validate("ds/play").ok  # doctest: +SKIP
True

Names are imported on first use, so worker processes that need only the raw readers do not
pay for importing LeRobot and torch.
"""

from __future__ import annotations

from tdex_data.lazy_exports import lazy_exports

_EXPORTS = {
    # configs
    "IngestConfig": "tdex_data.config",
    "VideoConfig": "tdex_data.config",
    "SynthConfig": "tdex_data.synth",
    # stages
    "synthesize": "tdex_data.synth",
    "ingest": "tdex_data.ingest",
    "IngestReport": "tdex_data.ingest",
    "validate": "tdex_data.validate",
    "ValidationReport": "tdex_data.validate",
    "describe": "tdex_data.info",
    "PublishConfig": "tdex_data.hub_config",
    "publish_dataset": "tdex_data.publish",
    # data access
    "RawRecording": "tdex_data.raw_format",
    "RecordingWriter": "tdex_data.raw_format",
    "find_recordings": "tdex_data.raw_format",
    "read_columns": "tdex_data.dataset_columns",
    "tactile_image": "tdex_data.tactile_image",
    "fingertips": "tdex_data.kinematics",
    # errors
    "TdexError": "tdex_data.errors",
    "RawFormatError": "tdex_data.errors",
    "AlignmentError": "tdex_data.errors",
    "DatasetError": "tdex_data.errors",
    "ConfigError": "tdex_data.errors",
    "HubError": "tdex_data.errors",
}

__all__, __getattr__, __dir__ = lazy_exports("tdex_data", _EXPORTS)
