"""`tdex synth`: write synthetic raw recordings in the Open-Teach layout."""

from __future__ import annotations

from tdex_data.synth import SynthConfig, synthesize


def run(config: SynthConfig) -> int:
    paths = synthesize(config)
    seconds = config.seconds * len(paths)
    what = f"{len(paths)} {config.kind} recordings ({seconds / 60:.1f} min, {config.cameras} cameras)"
    print(f"wrote {what} to {config.out}")
    return 0
