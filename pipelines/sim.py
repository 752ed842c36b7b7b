"""`tdex sim play|demos` and `tdex bench sim`: simulated recordings, and the closed-loop bench."""

from __future__ import annotations

from tdex_sim.config import SimBenchConfig, SimDemosConfig, SimPlayConfig


def run_play(config: SimPlayConfig) -> int:
    from tdex_sim.play import simulate_play

    paths = simulate_play(config)
    what = f"{len(paths)} simulated play recordings ({config.minutes:g} min, {config.cameras} cameras)"
    print(f"wrote {what} to {config.out}")
    print(f"next: tdex ingest --raw-root={config.out} --output-root=DATASET --repo-id=USER/NAME --kind=play")
    return 0


def run_demos(config: SimDemosConfig) -> int:
    from tdex_sim.demos import simulate_demos

    paths = simulate_demos(config)
    print(f"wrote {len(paths)} successful {config.task} demonstrations to {config.out}")
    print(f"next: tdex ingest --raw-root={config.out} --output-root=DATASET --repo-id=USER/NAME --kind=demo")
    return 0


def run_bench(config: SimBenchConfig) -> int:
    from tdex_sim.bench import run_bench

    run_bench(config)
    print((config.out / "results.md").read_text())
    print(f"wrote {config.out}/results.md, results.json, commands.sh, videos/ and rollouts/ (.rrd)")
    return 0
