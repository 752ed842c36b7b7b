"""The `tdex` command line: flags, help, config files, exit codes."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from pipelines.cli import main
from pipelines.options import dataclass_from_args
from tdex_data.config import IngestConfig

TDEX = [sys.executable, "-m", "pipelines.cli"]


def _run(*args: str, cwd: Path | None = None) -> subprocess.CompletedProcess:
    return subprocess.run([*TDEX, *args], capture_output=True, text=True, cwd=cwd, env=os.environ.copy(), check=False)


def test_help_lists_every_ingest_option_with_its_default():
    result = _run("ingest", "--help")
    assert result.returncode == 0
    for flag in (
        "--raw-root",
        "--output-root",
        "--repo-id",
        "--kind",
        "--rule",
        "--threshold-cm",
        "--cameras",
        "--fps",
        "--task",
        "--workers",
        "--overwrite",
        "--align",
        "--max-lag-ms",
        "--video.crf",
        "--config",
    ):
        assert flag in result.stdout, flag
    assert "(default: 100.0)" in result.stdout  # max lag


def test_equals_and_space_forms_parse_the_same(tmp_path):
    from pipelines.cli import _parser

    a = _parser().parse_args(
        [
            "ingest",
            f"--raw-root={tmp_path}",
            "--output-root",
            "o",
            "--repo-id=u/n",
            "--threshold-cm=2.5",
            "--cameras=0,1",
            "--overwrite",
            "--video.crf=24",
        ]
    )
    config = dataclass_from_args(IngestConfig, a)
    assert config.raw_root == tmp_path and config.threshold_cm == 2.5 and config.cameras == "0,1"
    assert config.overwrite is True and config.video.crf == 24 and config.video.gop == 2


def test_config_file_sets_options_and_flags_win(tmp_path):
    from pipelines.cli import _parser

    path = tmp_path / "ingest.yaml"
    path.write_text("raw_root: r\noutput_root: o\nrepo_id: u/n\nkind: demo\nvideo:\n  crf: 20\n")
    config = dataclass_from_args(IngestConfig, _parser().parse_args(["ingest", f"--config={path}", "--kind=play"]))
    assert config.kind == "play" and config.video.crf == 20 and config.repo_id == "u/n"


def test_config_file_values_are_converted_like_flags(tmp_path, capsys):
    from pipelines.cli import _parser

    path = tmp_path / "ingest.json"
    path.write_text(
        json.dumps({"raw_root": "r", "output_root": "o", "repo_id": "u/n", "workers": "2", "overwrite": "false"})
    )
    config = dataclass_from_args(IngestConfig, _parser().parse_args(["ingest", f"--config={path}"]))
    assert config.workers == 2 and config.overwrite is False and isinstance(config.raw_root, Path)
    path.write_text(json.dumps({"raw_root": "r", "output_root": "o", "repo_id": "u/n", "workers": "many"}))
    assert main(["ingest", f"--config={path}"]) == 1
    assert "--workers" in capsys.readouterr().err


def test_unknown_config_keys_are_an_error(tmp_path, capsys):
    path = tmp_path / "bad.json"
    path.write_text(json.dumps({"raw_root": "r", "output_root": "o", "repo_id": "u/n", "threshold": 1}))
    assert main(["ingest", f"--config={path}"]) == 1
    assert "unknown options threshold" in capsys.readouterr().err


def test_errors_are_one_line_with_exit_status_1(tmp_path):
    result = _run("ingest", f"--raw-root={tmp_path / 'nowhere'}", f"--output-root={tmp_path / 'o'}", "--repo-id=u/n")
    assert result.returncode == 1
    lines = [line for line in result.stderr.splitlines() if line.strip()]
    assert len(lines) == 1 and "nowhere" in lines[0] and "not a directory" in lines[0]


def test_bad_values_are_refused(tmp_path, capsys):
    args = ["ingest", f"--raw-root={tmp_path}", f"--output-root={tmp_path / 'o'}", "--repo-id=u/n"]
    assert main([*args, "--rule=sometimes"]) == 1
    assert "--rule must be one of" in capsys.readouterr().err
    assert main([*args, "--cameras=a,b"]) == 1
    assert "--cameras" in capsys.readouterr().err


@pytest.mark.slow
def test_synth_ingest_validate_info_from_the_command_line(tmp_path):
    raw, out = tmp_path / "raw" / "book_opening", tmp_path / "ds"
    assert (
        _run(
            "synth",
            f"--out={raw}",
            "--kind=demo",
            "--recordings=2",
            "--seconds=4",
            "--seed=7",
            "--cameras=1",
            "--height=96",
            "--width=128",
        ).returncode
        == 0
    )
    result = _run("ingest", f"--raw-root={raw}", f"--output-root={out}", "--repo-id=lab/book", "--kind=demo")
    assert result.returncode == 0, result.stderr
    assert "tactile samples ->" in result.stdout
    result = _run("validate", str(out))
    assert result.returncode == 0 and "ok" in result.stdout
    info = _run("info", str(out)).stdout
    assert "lab/book" in info and "'book_opening'" in info and "demonstration_2" in info
    # a damaged dataset makes validate fail
    shutil.rmtree(out / "videos")
    result = _run("validate", str(out))
    assert result.returncode == 1 and "missing" in result.stdout


@pytest.mark.slow
def test_demo_runs_end_to_end_and_info_describes_it(tmp_path, capsys):
    args = [
        "demo",
        f"--out={tmp_path}",
        "--play-recordings=1",
        "--play-seconds=6",
        "--demo-recordings=2",
        "--demo-seconds=5",
        "--height=96",
        "--width=128",
        "--tactile-epochs=1",
        "--image-epochs=1",
        "--image-size=32",
        "--bc-epochs=1",
    ]
    assert main(args) == 0
    printed = capsys.readouterr().out
    assert printed.count(": ok (") == 2 and "tactile samples ->" in printed
    assert "| T-Dex |" in printed and "| NN-Tactile [pca] |" in printed  # the model stages ran
    assert (tmp_path / "eval" / "results.png").is_file() and (tmp_path / "models" / "index" / "index.json").is_file()
    assert (tmp_path / "demo.rrd").stat().st_size > 10_000 and "rerun " in printed
    assert main(["info", str(tmp_path / "datasets" / "demo")]) == 0
    info = capsys.readouterr().out
    assert "'bowl_unstacking'" in info and "combined 2 cm" in info and "observation.tactile" in info
    assert main(["validate", str(tmp_path / "datasets" / "play")]) == 0
