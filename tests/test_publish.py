"""`tdex publish`: the plan, the dataset card, the layout figure, and publishing through a local Hub.

The end-to-end tests run the real CLI and the real, unpatched huggingface_hub client and
LeRobot in subprocesses (their environment must be set before they are imported) against
`tests.fixtures.hub_server.LocalHub` on 127.0.0.1; see `tests.fixtures.hub_cli` for the one
call that is redirected (card validation posts to a hard-coded huggingface.co URL).
"""

from __future__ import annotations

import hashlib
import json
import shutil
import subprocess
import sys
import time
from pathlib import Path

import cv2
import numpy as np
import pytest
import yaml

from tdex_data.contract import FEATURE_DESCRIPTIONS, NUM_PADS, TDEX_META_FILE
from tdex_data.dataset_card import DEFAULT_TAGS, LAYOUT_PNG_PATH, card_context, render_description
from tdex_data.errors import ConfigError, DatasetError, HubError
from tdex_data.hub import PlannedFile, format_plan
from tdex_data.hub_config import PublishConfig
from tdex_data.layout_figure import pad_label, tactile_layout_png
from tdex_data.publish import dataset_files, publish_dataset
from tests.fixtures.hub_cli import REPO, run
from tests.fixtures.hub_server import LocalHub, hub_env

TAGS = [*DEFAULT_TAGS, "lab-test"]  # what --tags=lab-test gives


@pytest.fixture(scope="module")
def datasets(raw_factory, tmp_path_factory) -> dict[str, Path]:
    """Two different small play datasets (seeds 0 and 1) that will share one repo id."""
    base = tmp_path_factory.mktemp("publish")
    return {
        "a": raw_factory.dataset(base / "a", "play", recordings=2, seconds=6.0, cameras=1, seed=0),
        "b": raw_factory.dataset(base / "b", "play", recordings=2, seconds=6.0, cameras=1, seed=1),
    }


# --- without a Hub ----------------------------------------------------------------------------


def test_pad_labels_follow_the_finger_table():
    assert pad_label(0) == ("thumb", "tip")
    assert pad_label(3) == ("index", "tip")
    assert pad_label(6) == ("index", "pad 4")
    assert pad_label(14) == ("ring", "pad 4")
    with pytest.raises(ValueError):
        pad_label(NUM_PADS)


def test_layout_figure_is_a_png_and_the_same_bytes_every_time():
    png = tactile_layout_png()
    assert png == tactile_layout_png()  # a re-publish must not see a changed figure
    image = cv2.imdecode(np.frombuffer(png, np.uint8), cv2.IMREAD_COLOR)
    assert image is not None and image.shape[0] > 300 and image.shape[1] > 300
    assert image.std() > 20  # a drawing, not a blank canvas


def test_planned_file_ids_are_the_ones_git_and_lfs_use(tmp_path):
    data = b"tactile\x00bytes" * 100
    (tmp_path / "f.bin").write_bytes(data)
    planned = PlannedFile.from_path("f.bin", tmp_path / "f.bin")
    git = subprocess.run(["git", "hash-object", str(tmp_path / "f.bin")], capture_output=True, text=True, check=True)
    assert planned.git_sha1 == git.stdout.strip()
    assert planned.sha256 == hashlib.sha256(data).hexdigest()
    made = PlannedFile.from_bytes("f.bin", data)
    assert (made.size, made.sha256, made.git_sha1) == (planned.size, planned.sha256, planned.git_sha1)


def test_plan_lists_the_dataset_files_card_and_figure_but_not_staging_images(datasets, tmp_path):
    root = tmp_path / "ds"
    shutil.copytree(datasets["a"], root)
    (root / "images" / "observation.images.cam_0").mkdir(parents=True)
    (root / "images" / "observation.images.cam_0" / "frame_0.png").write_bytes(b"staging")
    files = {f.path_in_repo: f for f in dataset_files(root, "lab/play", TAGS, "apache-2.0")}
    on_disk = {p.relative_to(root).as_posix() for p in root.rglob("*") if p.is_file()}
    assert set(files) == (on_disk - {"images/observation.images.cam_0/frame_0.png"}) | {"README.md", LAYOUT_PNG_PATH}
    assert files["meta/info.json"].size == (root / "meta/info.json").stat().st_size
    card = files["README.md"].source
    assert isinstance(card, bytes)
    header = yaml.safe_load(card.decode().split("---")[1])
    assert header["license"] == "apache-2.0"
    assert header["tags"] == ["LeRobot", *TAGS]
    assert header["configs"][0]["data_files"] == "data/*/*.parquet"
    assert dataset_files(root, "lab/play", TAGS, "apache-2.0") == list(files.values())  # deterministic


def test_card_holds_what_the_ingest_meta_knows(datasets):
    root = datasets["a"]
    meta = json.loads((root / TDEX_META_FILE).read_text())
    context = card_context(root, "lab/play")
    rates = {s["name"]: s["hz"] for s in context["streams"]}
    seconds = sum(r["span"]["seconds"] for r in meta["recordings"])
    assert rates["tactile"] == pytest.approx(sum(r["source_rows"]["tactile"] for r in meta["recordings"]) / seconds)
    assert 90 < rates["tactile"] < 110 and 280 < rates["hand"] < 320 and 25 < rates["cam_0"] < 35
    text = render_description(root, "lab/play")
    for rec in meta["recordings"]:
        assert f"`{rec['path']}`" in text
    assert f"{meta['totals']['tactile_samples']} tactile samples" in text
    assert f"-> {meta['totals']['steps']} frames" in text
    assert "threshold 1 cm" in text and f"]({LAYOUT_PNG_PATH})" in text
    for key in FEATURE_DESCRIPTIONS:
        assert f"`{key}`" in text
    assert 'LeRobotDataset("lab/play")' in text
    assert "None" not in text and "[More Information Needed]" not in text


def test_format_plan_totals_per_status():
    files = [PlannedFile.from_bytes(name, b"x" * size) for name, size in (("a", 10), ("b", 2000), ("c", 5))]
    text = format_plan(files, {"a": "new", "b": "changed", "c": "unchanged"})
    assert "1 new (10 B), 1 changed (2.0 kB), 1 unchanged (5 B)" in text
    assert text.splitlines()[1].split()[:2] == ["changed", "b"]


def test_bad_options_and_bad_datasets_fail_before_anything_is_sent(datasets, tmp_path):
    with pytest.raises(ConfigError, match="USER/NAME"):
        publish_dataset(PublishConfig(repo_id="no-slash", root=datasets["a"]))
    with pytest.raises(ConfigError, match="DATASET_ROOT"):
        publish_dataset(PublishConfig(repo_id="lab/play"))
    broken = tmp_path / "broken"
    shutil.copytree(datasets["a"], broken)
    (broken / "meta" / "stats.json").unlink()
    with pytest.raises(DatasetError, match=r"stats\.json"):
        publish_dataset(PublishConfig(repo_id="lab/play", root=broken))


def test_offline_dry_run_lists_every_file_and_a_real_publish_refuses(datasets):
    result = publish_dataset(PublishConfig(repo_id="lab/play", root=datasets["a"], dry_run=True))
    assert result.dry_run and not result.compared
    assert result.counts()["new"] == len(result.files)
    assert "HF_HUB_OFFLINE" in result.summary()
    with pytest.raises(HubError, match="offline"):
        publish_dataset(PublishConfig(repo_id="lab/play", root=datasets["a"]))


# --- through a local Hub ----------------------------------------------------------------------


def _published(hub: LocalHub, repo_id: str, root: Path, revision: str = "main") -> None:
    """Every planned file is on the Hub at ``revision`` with exactly the planned bytes."""
    paths = set(hub.paths("dataset", repo_id, revision))
    for path in root.rglob("*"):
        if path.is_file():
            rel = path.relative_to(root).as_posix()
            assert rel in paths, rel
            assert hub.file_bytes("dataset", repo_id, rel, revision) == path.read_bytes(), rel
    assert {"README.md", LAYOUT_PNG_PATH} <= paths
    assert hub.file_bytes("dataset", repo_id, LAYOUT_PNG_PATH, revision) == tactile_layout_png()


@pytest.mark.slow
def test_publish_load_back_republish_and_change(hub, datasets, tmp_path):
    root_a, root_b = datasets["a"], datasets["b"]
    first = run(hub, tmp_path / "h1", "publish", str(root_a), "--repo-id=lab/play", "--tags=lab-test")
    assert "(new)" in first.stdout and "tag v3.0" in first.stdout
    _published(hub, "lab/play", root_a)
    head = hub.branch_sha("dataset", "lab/play")
    assert hub.tag_sha("dataset", "lab/play", "v3.0") == head
    assert not hub.is_private("dataset", "lab/play")
    card = hub.file_bytes("dataset", "lab/play", "README.md").decode()
    planned = {f.path_in_repo: f for f in dataset_files(root_a, "lab/play", TAGS, "apache-2.0")}
    assert card.encode() == planned["README.md"].source  # what --dry-run announced is what arrived

    # LeRobot loads it back from the Hub into an empty cache, frame for frame
    loaded = run(hub, tmp_path / "h2", "--compare-dataset", "lab/play", str(root_a))
    report = json.loads(loaded.stdout.strip().splitlines()[-1])
    assert report["frames"] == json.loads((root_a / "meta/info.json").read_text())["total_frames"]
    assert "observation.tactile" in report["keys"] and "observation.images.cam_0" in report["keys"]
    assert report["source_time_equal"] and str(tmp_path / "h2") in report["root"]

    # the same content again: no commit, the tag where it was
    commits = hub.commit_count("dataset", "lab/play")
    again = run(hub, tmp_path / "h3", "publish", str(root_a), "--repo-id=lab/play", "--tags=lab-test")
    assert "unchanged: this content is already published" in again.stdout
    assert hub.commit_count("dataset", "lab/play") == commits
    assert hub.branch_sha("dataset", "lab/play") == head == hub.tag_sha("dataset", "lab/play", "v3.0")

    # a different dataset under the same id: the dry run names what changed, then one new revision
    dry = run(hub, tmp_path / "h4", "publish", str(root_b), "--repo-id=lab/play", "--tags=lab-test", "--dry-run")
    status = {
        line.split()[1]: line.split()[0]
        for line in dry.stdout.splitlines()
        if line.startswith("  ") and line.split()[0] in ("new", "changed", "unchanged")
    }
    for rel, state in status.items():
        local = (root_b / rel).read_bytes() if (root_b / rel).is_file() else None
        if local is not None:
            assert state == ("unchanged" if hub.file_bytes("dataset", "lab/play", rel) == local else "changed"), rel
    assert status["data/chunk-000/file-000.parquet"] == "changed"
    assert status[LAYOUT_PNG_PATH] == "unchanged"
    assert hub.commit_count("dataset", "lab/play") == commits  # a dry run sends nothing
    run(hub, tmp_path / "h5", "publish", str(root_b), "--repo-id=lab/play", "--tags=lab-test")
    assert hub.commit_count("dataset", "lab/play") > commits
    new_head = hub.branch_sha("dataset", "lab/play")
    assert new_head != head and hub.tag_sha("dataset", "lab/play", "v3.0") == new_head
    _published(hub, "lab/play", root_b)
    _published(hub, "lab/play", root_a, revision=head)  # the old revision still holds the old bytes


@pytest.mark.slow
def test_interrupted_upload_resumes_without_sending_objects_twice(hub, datasets, tmp_path):
    hub.block_lfs_uploads_after(2)
    command = [sys.executable, "-m", "tests.fixtures.hub_cli", "publish", str(datasets["a"]), "--repo-id=lab/resume"]
    process = subprocess.Popen(
        command,
        cwd=REPO,
        env=hub_env(hub, tmp_path / "h1"),
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
    )
    deadline = time.monotonic() + 180
    while not (hub.lfs_objects_stored >= 2 and hub.lfs_uploads_blocked >= 1):
        assert process.poll() is None, process.stdout.read() if process.stdout else ""
        assert time.monotonic() < deadline, "the upload never reached the blocked object"
        time.sleep(0.1)
    process.kill()  # the interruption: the client dies in the middle of the upload
    process.wait(30)
    hub.release_lfs_uploads()
    assert hub.lfs_objects_stored == 2
    assert not hub.paths("dataset", "lab/resume") or "data/chunk-000/file-000.parquet" not in hub.paths(
        "dataset", "lab/resume"
    )  # nothing half-committed
    run(hub, tmp_path / "h2", "publish", str(datasets["a"]), "--repo-id=lab/resume")
    _published(hub, "lab/resume", datasets["a"])
    paths = hub.paths("dataset", "lab/resume")
    lfs = {
        hashlib.sha256(hub.file_bytes("dataset", "lab/resume", p)).hexdigest()
        for p in paths
        if hub.is_lfs("dataset", "lab/resume", p)
    }
    assert len(lfs) >= 3
    sent = hub.lfs_put_oids
    assert len(sent) == len(set(sent)) == len(lfs) and set(sent) == lfs  # the two that arrived were not sent again


@pytest.mark.slow
def test_private_repo_and_a_branch(hub, datasets, tmp_path):
    run(hub, tmp_path / "h1", "publish", str(datasets["a"]), "--repo-id=lab/private", "--private")
    assert hub.is_private("dataset", "lab/private")
    main = hub.branch_sha("dataset", "lab/private")
    run(hub, tmp_path / "h2", "publish", str(datasets["b"]), "--repo-id=lab/private", "--revision=seed1")
    assert hub.branch_sha("dataset", "lab/private") == main  # main untouched
    _published(hub, "lab/private", datasets["b"], revision="seed1")
    run(hub, tmp_path / "h3", "publish", str(datasets["a"]), "--repo-id=lab/public")
    commits = hub.commit_count("dataset", "lab/public")
    refused = run(hub, tmp_path / "h4", "publish", str(datasets["b"]), "--repo-id=lab/public", "--private", check=False)
    assert refused.returncode == 1 and "exists and is public" in refused.stderr
    assert hub.commit_count("dataset", "lab/public") == commits and not hub.is_private("dataset", "lab/public")
    failed = run(hub, tmp_path / "h3", "publish", str(datasets["a"]), "--repo-id=bad id", check=False)
    assert failed.returncode == 1 and failed.stderr.count("\n") == 1 and "USER/NAME" in failed.stderr
