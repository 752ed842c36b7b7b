"""The local Hub server (tests/fixtures/hub_server.py), exercised through the real huggingface_hub client.

The client runs in subprocesses: huggingface_hub reads HF_ENDPOINT when it is imported, and this test
session runs with HF_HUB_OFFLINE=1 (see conftest.py). A few checks use raw HTTP where the client would
never send the request (a corrupt LFS upload, a commit naming an object that was never uploaded).
"""

from __future__ import annotations

import hashlib
import json
import os
import time
import urllib.error
import urllib.request
from collections.abc import Callable
from pathlib import Path
from typing import Any

from tests.fixtures.hub_server import (
    LocalHub,
    git_blob_sha1,
    lfs_pointer,
    run_hub_client,
    start_hub_client,
    tree_bytes,
)

AUTH = {"Authorization": "Bearer dummy-token"}


def client(hub: LocalHub, tmp_path: Path, code: str) -> Any:
    """Run client code in a subprocess against ``hub`` and return what it ``emit``-ted last."""
    return run_hub_client(hub, tmp_path / "client-home", code).result


def http(
    method: str, url: str, body: bytes | dict | None = None, headers: dict[str, str] | None = None
) -> tuple[int, dict[str, str], bytes]:
    """A raw HTTP request: (status, headers, body), errors included."""
    data = json.dumps(body).encode() if isinstance(body, dict) else body
    request = urllib.request.Request(url, data=data, method=method, headers=headers or {})
    try:
        with urllib.request.urlopen(request, timeout=30) as response:
            return response.status, dict(response.headers), response.read()
    except urllib.error.HTTPError as exc:
        return exc.code, dict(exc.headers), exc.read()


def wait_for(condition: Callable[[], bool], timeout: float = 30.0) -> None:
    deadline = time.monotonic() + timeout
    while not condition():
        if time.monotonic() > deadline:
            raise AssertionError("timed out waiting for the hub")
        time.sleep(0.02)


def raw_create_repo(hub: LocalHub, repo_id: str, repo_type: str = "dataset") -> None:
    ns, name = repo_id.split("/")
    status, _, body = http(
        "POST", f"{hub.url}/api/repos/create", {"name": name, "organization": ns, "type": repo_type}, AUTH
    )
    assert status == 200, body


def raw_lfs_batch(hub: LocalHub, repo_id: str, objects: list[tuple[str, int]]) -> list[dict]:
    status, _, body = http(
        "POST",
        f"{hub.url}/datasets/{repo_id}.git/info/lfs/objects/batch",
        {"operation": "upload", "transfers": ["basic"], "objects": [{"oid": o, "size": s} for o, s in objects]},
        {**AUTH, "Content-Type": "application/vnd.git-lfs+json"},
    )
    assert status == 200, body
    return json.loads(body)["objects"]


def raw_commit(hub: LocalHub, repo_id: str, ops: list[dict], summary: str = "raw commit") -> tuple[int, dict]:
    lines = [{"key": "header", "value": {"summary": summary, "description": ""}}, *ops]
    payload = b"".join(json.dumps(line).encode() + b"\n" for line in lines)
    status, _, body = http(
        "POST",
        f"{hub.url}/api/datasets/{repo_id}/commit/main",
        payload,
        {**AUTH, "Content-Type": "application/x-ndjson"},
    )
    return status, json.loads(body)


def sha256(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


# ------------------------------------------------------------------------------------------ repos


def test_create_repo_types_privacy_and_conflicts(hub: LocalHub, tmp_path: Path) -> None:
    out = client(
        hub,
        tmp_path,
        """
from huggingface_hub import HfApi
from huggingface_hub.errors import HfHubHTTPError, RepositoryNotFoundError
api = HfApi()
ds = api.create_repo("tester/private-ds", repo_type="dataset", private=True)
model = api.create_repo("plain-model")  # no namespace: the server puts it under the token's user
same_name_ds = api.create_repo("tester/plain-model", repo_type="dataset")
try:
    api.create_repo("tester/private-ds", repo_type="dataset")
    duplicate = None
except HfHubHTTPError as exc:
    duplicate = exc.response.status_code
api.create_repo("tester/private-ds", repo_type="dataset", exist_ok=True)
ds_info = api.dataset_info("tester/private-ds")
model_info = api.model_info("tester/plain-model")
try:
    HfApi(token=False).dataset_info("tester/private-ds")
    anonymous = "visible"
except RepositoryNotFoundError:
    anonymous = "RepositoryNotFoundError"
emit({
    "ds": [ds.repo_type, ds.repo_id], "model": [model.repo_type, model.repo_id],
    "same_name_ds": [same_name_ds.repo_type, same_name_ds.repo_id],
    "duplicate": duplicate, "anonymous": anonymous,
    "ds_info": [ds_info.private, ds_info.sha, [s.rfilename for s in ds_info.siblings]],
    "model_info": [model_info.private, model_info.sha],
    "whoami": api.whoami()["name"],
})
""",
    )
    assert out["ds"] == ["dataset", "tester/private-ds"]
    assert out["model"] == ["model", "tester/plain-model"]
    assert out["same_name_ds"] == ["dataset", "tester/plain-model"]
    assert out["duplicate"] == 409
    assert out["anonymous"] == "RepositoryNotFoundError"
    assert out["whoami"] == "tester"
    assert hub.is_private("dataset", "tester/private-ds")
    assert not hub.is_private("model", "tester/plain-model")
    assert out["ds_info"] == [True, hub.branch_sha("dataset", "tester/private-ds"), [".gitattributes"]]
    assert out["model_info"] == [False, hub.branch_sha("model", "tester/plain-model")]
    assert hub.commit_count("dataset", "tester/private-ds") == 1
    assert hub.branch_sha("dataset", "tester/plain-model") != hub.branch_sha("model", "tester/plain-model")


# ------------------------------------------------------------------------------------ upload_folder


def _write_dataset_folder(root: Path) -> None:
    files = {
        "README.md": b"---\nlicense: apache-2.0\ntags:\n- robotics\n---\n# A dataset\n",
        "meta/info.json": b'{"codebase_version": "v3.0", "fps": 30}\n',
        "meta/episodes/chunk-000/file-000.parquet": b"PAR1" + os.urandom(3000) + b"PAR1",
        "data/chunk-000/file-000.parquet": b"PAR1" + os.urandom(5000) + b"PAR1",
        "videos/observation.images.cam/chunk-000/file-000.mp4": os.urandom(7000),
        "notes.txt": b"plain text, stored as a regular git blob\n",
        "raw.dat": b"binary by content\0" + os.urandom(100),
        "empty.txt": b"",
    }
    for rel, data in files.items():
        path = root / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_bytes(data)


def test_upload_folder_download_skip_and_history(hub: LocalHub, tmp_path: Path) -> None:
    src = tmp_path / "src"
    _write_dataset_folder(src)
    upload = f"""
from huggingface_hub import HfApi
info = HfApi().upload_folder(folder_path={str(src)!r}, repo_id="tester/ds", repo_type="dataset")
emit({{"oid": info.oid}})
"""
    # 1. First upload, then a byte-identical snapshot into an empty folder.
    first = client(
        hub,
        tmp_path,
        f"""
from huggingface_hub import HfApi, snapshot_download
HfApi().create_repo("tester/ds", repo_type="dataset")
{upload}
snapshot_download("tester/ds", repo_type="dataset", local_dir={str(tmp_path / "dl")!r})
""",
    )
    assert first["oid"] == hub.branch_sha("dataset", "tester/ds")
    assert hub.commit_count("dataset", "tester/ds") == 2
    downloaded = tree_bytes(tmp_path / "dl")
    assert downloaded.pop(".gitattributes")
    assert downloaded == tree_bytes(src)
    assert hub.paths("dataset", "tester/ds") == sorted([".gitattributes", *tree_bytes(src)])
    lfs = {p for p in hub.paths("dataset", "tester/ds") if hub.is_lfs("dataset", "tester/ds", p)}
    assert lfs == {
        "meta/episodes/chunk-000/file-000.parquet",
        "data/chunk-000/file-000.parquet",
        "videos/observation.images.cam/chunk-000/file-000.mp4",
        "raw.dat",
    }
    assert hub.lfs_objects_stored == 4

    # 2. The same folder again: nothing uploaded, nothing committed.
    log_start = len(hub.request_log)
    again = client(hub, tmp_path, upload)
    assert again["oid"] == first["oid"]
    assert hub.commit_count("dataset", "tester/ds") == 2
    rerun = hub.request_log[log_start:]
    assert not [r for r in rerun if r.method == "PUT" or r.path.endswith("/commit/main")]

    # 3. One regular and one LFS file changed: one commit, one LFS upload; the old revision serves the old bytes.
    old_notes = (src / "notes.txt").read_bytes()
    old_data = (src / "data/chunk-000/file-000.parquet").read_bytes()
    (src / "notes.txt").write_bytes(b"edited\n")
    (src / "data/chunk-000/file-000.parquet").write_bytes(b"PAR1" + os.urandom(4000) + b"PAR1")
    third = client(
        hub,
        tmp_path,
        f"""
from pathlib import Path
from huggingface_hub import HfApi, hf_hub_download, snapshot_download
{upload}
old = {first["oid"]!r}
snapshot_download("tester/ds", repo_type="dataset", revision=old, local_dir={str(tmp_path / "old")!r})
notes = hf_hub_download("tester/ds", "notes.txt", repo_type="dataset", revision=old)
commits = HfApi().list_repo_commits("tester/ds", repo_type="dataset")
emit({{"old_notes": Path(notes).read_text(), "commits": [c.commit_id for c in commits]}})
""",
    )
    assert hub.commit_count("dataset", "tester/ds") == 3
    assert hub.lfs_objects_stored == 5
    assert third["commits"][0] == hub.branch_sha("dataset", "tester/ds")
    assert third["commits"][1] == first["oid"]
    assert len(third["commits"]) == 3
    assert third["old_notes"] == old_notes.decode()
    old_tree = tree_bytes(tmp_path / "old")
    assert old_tree["notes.txt"] == old_notes
    assert old_tree["data/chunk-000/file-000.parquet"] == old_data
    assert hub.file_bytes("dataset", "tester/ds", "notes.txt") == b"edited\n"
    assert hub.file_bytes("dataset", "tester/ds", "notes.txt", revision=first["oid"]) == old_notes


def test_model_upload_file_tags_refs_and_paths_info(hub: LocalHub, tmp_path: Path) -> None:
    v1, v2 = os.urandom(20_000), os.urandom(20_000)
    (tmp_path / "v1.safetensors").write_bytes(v1)
    (tmp_path / "v2.safetensors").write_bytes(v2)
    out = client(
        hub,
        tmp_path,
        f"""
import hashlib
from pathlib import Path
from huggingface_hub import HfApi, hf_hub_download
from huggingface_hub.errors import HfHubHTTPError, RevisionNotFoundError
api = HfApi()
api.create_repo("tester/policy")
c1 = api.upload_file(path_or_fileobj={str(tmp_path / "v1.safetensors")!r}, path_in_repo="model.safetensors",
                     repo_id="tester/policy")
api.upload_file(path_or_fileobj=b'{{"type": "act"}}', path_in_repo="config.json", repo_id="tester/policy")
api.create_tag("tester/policy", tag="v1.0")
api.upload_file(path_or_fileobj={str(tmp_path / "v2.safetensors")!r}, path_in_repo="model.safetensors",
                repo_id="tester/policy")
try:
    api.create_tag("tester/policy", tag="v1.0")
    conflict = None
except HfHubHTTPError as exc:
    conflict = exc.response.status_code
api.create_tag("tester/policy", tag="old", revision=c1.oid)
api.create_tag("tester/policy", tag="v2.0")
refs = api.list_repo_refs("tester/policy")
api.delete_tag("tester/policy", tag="v2.0")
try:
    api.delete_tag("tester/policy", tag="v2.0")
    missing = None
except RevisionNotFoundError:
    missing = "RevisionNotFoundError"
refs_after = api.list_repo_refs("tester/policy")
at_tag = Path(hf_hub_download("tester/policy", "model.safetensors", revision="v1.0")).read_bytes()
at_main = Path(hf_hub_download("tester/policy", "model.safetensors")).read_bytes()
infos = api.get_paths_info("tester/policy", ["model.safetensors", "config.json", "absent.bin"], revision="v1.0")
emit({{
    "c1": c1.oid, "conflict": conflict, "missing": missing,
    "tags": sorted((t.name, t.target_commit) for t in refs.tags),
    "tags_after": sorted(t.name for t in refs_after.tags),
    "branches": [(b.name, b.ref) for b in refs.branches],
    "at_tag": hashlib.sha256(at_tag).hexdigest(), "at_main": hashlib.sha256(at_main).hexdigest(),
    "infos": {{i.path: [i.size, i.blob_id, i.lfs and i.lfs.sha256, i.lfs and i.lfs.pointer_size] for i in infos}},
}})
""",
    )
    main = hub.branch_sha("model", "tester/policy")
    v1_tag = hub.tag_sha("model", "tester/policy", "v1.0")
    assert v1_tag is not None and v1_tag != main
    assert out["conflict"] == 409
    assert out["missing"] == "RevisionNotFoundError"
    assert out["tags"] == [["old", out["c1"]], ["v1.0", v1_tag], ["v2.0", main]]
    assert out["tags_after"] == ["old", "v1.0"]
    assert hub.tag_sha("model", "tester/policy", "v2.0") is None
    assert out["branches"] == [["main", "refs/heads/main"]]
    assert out["at_tag"] == sha256(v1)
    assert out["at_main"] == sha256(v2)
    config = b'{"type": "act"}'
    assert out["infos"] == {
        "model.safetensors": [
            len(v1),
            git_blob_sha1(lfs_pointer(sha256(v1), len(v1))),
            sha256(v1),
            len(lfs_pointer(sha256(v1), len(v1))),
        ],
        "config.json": [len(config), git_blob_sha1(config), None, None],
    }
    assert hub.commit_count("model", "tester/policy") == 4


def test_branch_with_slash_and_parent_commit_check(hub: LocalHub, tmp_path: Path) -> None:
    out = client(
        hub,
        tmp_path,
        """
from pathlib import Path
from huggingface_hub import CommitOperationAdd, HfApi, hf_hub_download
from huggingface_hub.errors import HfHubHTTPError
api = HfApi()
api.create_repo("tester/branchy", repo_type="dataset")
initial = api.dataset_info("tester/branchy").sha
api.create_branch("tester/branchy", branch="feature/x", repo_type="dataset")
api.create_branch("tester/branchy", branch="feature/x", repo_type="dataset", exist_ok=True)
api.upload_file(path_or_fileobj=b"on the branch", path_in_repo="a/b.txt", repo_id="tester/branchy",
                repo_type="dataset", revision="feature/x")
content = Path(hf_hub_download("tester/branchy", "a/b.txt", repo_type="dataset", revision="feature/x")).read_text()
branch_commits = len(api.list_repo_commits("tester/branchy", repo_type="dataset", revision="feature/x"))
try:
    api.create_commit("tester/branchy", repo_type="dataset", revision="feature/x", commit_message="stale",
                      operations=[CommitOperationAdd("c.txt", b"x")], parent_commit=initial)
    stale = None
except HfHubHTTPError as exc:
    stale = exc.response.status_code
files = sorted(api.list_repo_files("tester/branchy", repo_type="dataset", revision="feature/x"))
api.delete_branch("tester/branchy", branch="feature/x", repo_type="dataset")
emit({"initial": initial, "content": content, "branch_commits": branch_commits, "stale": stale, "files": files,
      "branches": [b.name for b in api.list_repo_refs("tester/branchy", repo_type="dataset").branches]})
""",
    )
    assert out["content"] == "on the branch"
    assert out["branch_commits"] == 2
    assert out["stale"] == 409
    assert out["files"] == [".gitattributes", "a/b.txt"]
    assert out["branches"] == ["main"]
    assert hub.branch_sha("dataset", "tester/branchy") == out["initial"]
    assert hub.paths("dataset", "tester/branchy") == [".gitattributes"]


def test_missing_repo_revision_and_file_raise_the_client_errors(hub: LocalHub, tmp_path: Path) -> None:
    out = client(
        hub,
        tmp_path,
        """
from huggingface_hub import HfApi, hf_hub_download, snapshot_download
api = HfApi()
api.create_repo("tester/here", repo_type="dataset")
api.upload_file(path_or_fileobj=b"x", path_in_repo="x.txt", repo_id="tester/here", repo_type="dataset")
calls = {
    "download_bad_revision": lambda: hf_hub_download("tester/here", "x.txt", repo_type="dataset", revision="nope"),
    "snapshot_bad_revision": lambda: snapshot_download("tester/here", repo_type="dataset", revision="v9.9"),
    "info_bad_revision": lambda: api.dataset_info("tester/here", revision="a" * 40),
    "tree_bad_revision": lambda: list(api.list_repo_tree("tester/here", repo_type="dataset", revision="nope")),
    "download_missing_repo": lambda: hf_hub_download("tester/absent", "x.txt", repo_type="dataset"),
    "info_missing_repo": lambda: api.dataset_info("tester/absent"),
    "refs_wrong_type": lambda: api.list_repo_refs("tester/here"),
    "download_missing_file": lambda: hf_hub_download("tester/here", "nope.txt", repo_type="dataset"),
}
errors = {}
for name, call in calls.items():
    try:
        call()
        errors[name] = None
    except Exception as exc:
        errors[name] = type(exc).__name__
emit(errors)
""",
    )
    assert out == {
        "download_bad_revision": "RevisionNotFoundError",
        "snapshot_bad_revision": "RevisionNotFoundError",
        "info_bad_revision": "RevisionNotFoundError",
        "tree_bad_revision": "RevisionNotFoundError",
        "download_missing_repo": "RepositoryNotFoundError",
        "info_missing_repo": "RepositoryNotFoundError",
        "refs_wrong_type": "RepositoryNotFoundError",
        "download_missing_file": "RemoteEntryNotFoundError",
    }


# ------------------------------------------------------------------------------------ raw protocol


def test_lfs_put_is_checked_and_commits_need_uploaded_objects(hub: LocalHub) -> None:
    raw_create_repo(hub, "tester/raw")
    data = os.urandom(4096)
    oid = sha256(data)
    (obj,) = raw_lfs_batch(hub, "tester/raw", [(oid, len(data))])
    href = obj["actions"]["upload"]["href"]
    assert obj["actions"]["verify"]["href"].startswith(hub.url)

    corrupt = bytes([data[0] ^ 0xFF]) + data[1:]
    assert http("PUT", href, corrupt)[0] == 400  # right size, wrong sha256
    assert http("PUT", href, data[:-1])[0] == 400  # truncated
    assert hub.lfs_objects_stored == 0
    assert "actions" in raw_lfs_batch(hub, "tester/raw", [(oid, len(data))])[0]

    lfs_op = {"key": "lfsFile", "value": {"path": "blob.bin", "algo": "sha256", "oid": oid, "size": len(data)}}
    status, body = raw_commit(hub, "tester/raw", [lfs_op])
    assert status == 422, body
    assert hub.commit_count("dataset", "tester/raw") == 1

    assert http("PUT", href, data)[0] == 200
    assert hub.lfs_objects_stored == 1
    assert hub.lfs_object_ids("dataset", "tester/raw") == {oid}
    (again,) = raw_lfs_batch(hub, "tester/raw", [(oid, len(data))])
    assert "actions" not in again and "error" not in again

    # A binary file sent as a regular (non-LFS) file is refused, like the Hub does.
    binary = {"key": "file", "value": {"path": "x.bin", "content": "AAEC", "encoding": "base64"}}
    assert raw_commit(hub, "tester/raw", [binary])[0] == 400

    status, body = raw_commit(hub, "tester/raw", [lfs_op])
    assert status == 200, body
    assert body["commitOid"] == hub.branch_sha("dataset", "tester/raw")
    assert hub.file_bytes("dataset", "tester/raw", "blob.bin") == data
    assert hub.is_lfs("dataset", "tester/raw", "blob.bin")


def test_resolve_headers_ranges_errors_and_persistence(hub: LocalHub, tmp_path: Path) -> None:
    raw_create_repo(hub, "tester/files")
    data = os.urandom(1000)
    (obj,) = raw_lfs_batch(hub, "tester/files", [(sha256(data), len(data))])
    assert http("PUT", obj["actions"]["upload"]["href"], data)[0] == 200
    ops = [
        {"key": "lfsFile", "value": {"path": "dir/big.bin", "algo": "sha256", "oid": sha256(data), "size": 1000}},
        {"key": "file", "value": {"path": "dir/small.txt", "content": "aGVsbG8=", "encoding": "base64"}},
    ]
    assert raw_commit(hub, "tester/files", ops)[0] == 200
    head = hub.branch_sha("dataset", "tester/files")
    base = f"{hub.url}/datasets/tester/files/resolve"

    status, headers, body = http("HEAD", f"{base}/main/dir/big.bin", headers=AUTH)
    assert (status, body) == (200, b"")
    assert headers["X-Repo-Commit"] == head
    assert headers["X-Linked-Etag"] == headers["ETag"] == f'"{sha256(data)}"'
    assert headers["X-Linked-Size"] == headers["Content-Length"] == "1000"
    status, headers, body = http("GET", f"{base}/{head}/dir/small.txt")
    assert (status, body, headers["ETag"]) == (200, b"hello", f'"{git_blob_sha1(b"hello")}"')

    status, headers, body = http("GET", f"{base}/main/dir/big.bin", headers={"Range": "bytes=10-19"})
    assert (status, body, headers["Content-Range"]) == (206, data[10:20], "bytes 10-19/1000")
    assert http("GET", f"{base}/main/dir/big.bin", headers={"Range": "bytes=990-"})[2] == data[990:]
    assert http("GET", f"{base}/main/dir/big.bin", headers={"Range": "bytes=-5"})[2] == data[-5:]
    assert http("GET", f"{base}/main/dir/big.bin", headers={"Range": "bytes=1000-"})[0] == 416

    status, headers, _ = http("GET", f"{base}/main/dir/nope.txt")
    assert (status, headers["X-Error-Code"], headers["X-Repo-Commit"]) == (404, "EntryNotFound", head)
    status, headers, _ = http("GET", f"{base}/refs%2Fconvert%2Fparquet/dir/small.txt")
    assert (status, headers["X-Error-Code"]) == (404, "RevisionNotFound")
    status, headers, _ = http("GET", f"{hub.url}/datasets/tester/absent/resolve/main/x")
    assert (status, headers["X-Error-Code"]) == (404, "RepoNotFound")

    # A new server on the same storage folder sees the same repo, history and bytes.
    hub.stop()
    with LocalHub(hub.storage) as reopened:
        assert reopened.branch_sha("dataset", "tester/files") == head
        assert reopened.file_bytes("dataset", "tester/files", "dir/big.bin") == data
        assert http("GET", f"{reopened.url}/datasets/tester/files/resolve/main/dir/small.txt")[2] == b"hello"


# ---------------------------------------------------------------------------------- interruption


def test_interrupted_upload_resumes_with_only_the_missing_objects(hub: LocalHub, tmp_path: Path) -> None:
    src = tmp_path / "src"
    blobs = {f"data/chunk-000/file-{i:03d}.parquet": os.urandom(50_000 + i) for i in range(8)}
    texts = {"meta/info.json": b'{"fps": 30}\n', "meta/tasks.jsonl": b'{"task": "grasp"}\n'}
    for rel, content in {**blobs, **texts}.items():
        (src / rel).parent.mkdir(parents=True, exist_ok=True)
        (src / rel).write_bytes(content)
    all_oids = {sha256(b) for b in blobs.values()}
    run_hub_client(
        hub, tmp_path / "client-home", 'import huggingface_hub as h\nh.create_repo("tester/big", repo_type="dataset")'
    )
    upload = f"""
from huggingface_hub import HfApi
HfApi().upload_folder(folder_path={str(src)!r}, repo_id="tester/big", repo_type="dataset")
emit("uploaded")
"""
    hub.block_lfs_uploads_after(3)
    proc = start_hub_client(hub, tmp_path / "client-home", upload)
    try:
        wait_for(lambda: (hub.lfs_objects_stored == 3 and hub.lfs_uploads_blocked >= 1) or proc.poll() is not None)
        assert proc.poll() is None, proc.communicate()
        time.sleep(0.2)  # let every client worker thread reach the gate
        assert hub.lfs_objects_stored == 3
    finally:
        proc.kill()
        proc.communicate()
    hub.release_lfs_uploads()
    wait_for(lambda: hub.lfs_uploads_blocked == 0)
    assert hub.lfs_objects_stored == 3
    assert hub.commit_count("dataset", "tester/big") == 1  # killed before committing
    first_three = set(hub.lfs_put_oids)
    assert len(first_three) == 3 and first_three <= all_oids

    log_start = len(hub.request_log)
    assert run_hub_client(hub, tmp_path / "client-home", upload).result == "uploaded"
    puts = [r for r in hub.request_log[log_start:] if r.method == "PUT"]
    assert [r.status for r in puts] == [200] * 5
    assert set(hub.lfs_put_oids[3:]) == all_oids - first_three
    assert hub.lfs_objects_stored == 8
    assert hub.commit_count("dataset", "tester/big") == 2
    assert hub.paths("dataset", "tester/big") == sorted([".gitattributes", *blobs, *texts])
    for rel, content in {**blobs, **texts}.items():
        assert hub.file_bytes("dataset", "tester/big", rel) == content


# -------------------------------------------------------------------------------------- metadata


def test_validate_yaml_over_http_and_through_the_client(hub: LocalHub, tmp_path: Path) -> None:
    url = f"{hub.url}/api/validate-yaml"
    good = "---\nlicense: mit\n---\n# Card\n"
    status, _, body = http("POST", url, {"content": good, "repoType": "dataset"}, {"Content-Type": "application/json"})
    assert (status, json.loads(body)["errors"]) == (200, [])
    status, _, body = http("POST", url, {"content": good}, {"Accept": "text/plain"})
    assert (status, body) == (200, b"")
    for bad in ("---\n- just\n- a list\n---\n", "---\nkey: [unclosed\n---\n", "---\nlicense: mit\n"):
        status, _, body = http("POST", url, {"content": bad}, {"Content-Type": "application/json"})
        assert status == 400 and json.loads(body)["errors"][0]["message"], bad
        status, _, body = http("POST", url, {"content": bad}, {"Accept": "text/plain"})
        assert status == 400 and body, bad

    out = client(
        hub,
        tmp_path,
        f"""
from huggingface_hub import DatasetCard, HfApi
api = HfApi()
api.create_repo("tester/carded", repo_type="dataset")
DatasetCard({good!r}).validate()  # RepoCard.validate, redirected to the local hub by the prelude

class RawCard(DatasetCard):
    def __str__(self):
        return "---\\n- not a mapping\\n---\\n"

results = {{}}
try:
    RawCard({good!r}).validate()
except ValueError as exc:
    results["card"] = str(exc)
try:
    api.upload_file(path_or_fileobj=b"---\\nkey: [unclosed\\n---\\n", path_in_repo="README.md",
                    repo_id="tester/carded", repo_type="dataset")
except ValueError as exc:
    results["upload"] = str(exc)
DatasetCard({good!r}).push_to_hub("tester/carded")
emit(results)
""",
    )
    assert "mapping" in out["card"]
    assert out["upload"].startswith("Invalid metadata in README.md")
    assert hub.commit_count("dataset", "tester/carded") == 2  # only the valid card was committed
    assert hub.file_bytes("dataset", "tester/carded", "README.md").startswith(b"---\nlicense: mit\n---")


# --------------------------------------------------------------------------------------- lerobot


def test_lerobot_push_to_hub_then_load_by_repo_id(hub: LocalHub, tmp_path: Path) -> None:
    local, downloaded = tmp_path / "local", tmp_path / "downloaded"
    out = client(
        hub,
        tmp_path,
        f"""
import numpy as np
from lerobot.datasets.lerobot_dataset import LeRobotDataset
features = {{
    "observation.state": {{"dtype": "float32", "shape": (3,), "names": ["a", "b", "c"]}},
    "action": {{"dtype": "float32", "shape": (2,), "names": ["x", "y"]}},
}}
ds = LeRobotDataset.create("tester/tiny", fps=10, features=features, root={str(local)!r}, use_videos=False)
for episode in range(2):
    for i in range(5):
        frame = {{"observation.state": np.full(3, i, np.float32), "action": np.full(2, episode, np.float32)}}
        ds.add_frame({{**frame, "task": "grasp"}})
    ds.save_episode()
ds.finalize()
ds.push_to_hub()
ds.push_to_hub()  # unchanged: re-tags v3.0, commits nothing
loaded = LeRobotDataset("tester/tiny", root={str(downloaded)!r})
emit({{"frames": len(loaded), "episodes": loaded.num_episodes, "revision": loaded.revision,
       "action_7": loaded[7]["action"].tolist(), "state_7": loaded[7]["observation.state"].tolist()}})
""",
    )
    assert out == {
        "frames": 10,
        "episodes": 2,
        "revision": "v3.0",
        "action_7": [1.0, 1.0],
        "state_7": [2.0, 2.0, 2.0],
    }
    assert hub.tag_sha("dataset", "tester/tiny", "v3.0") == hub.branch_sha("dataset", "tester/tiny")
    assert hub.commit_messages("dataset", "tester/tiny") == [
        "Upload README.md with huggingface_hub",
        "Upload folder using huggingface_hub",
        "initial commit",
    ]
    assert hub.is_lfs("dataset", "tester/tiny", "data/chunk-000/file-000.parquet")
    pushed = tree_bytes(local)
    fetched = tree_bytes(downloaded)
    assert hub.paths("dataset", "tester/tiny") == sorted([".gitattributes", "README.md", *pushed])
    assert "data/chunk-000/file-000.parquet" in fetched and "meta/info.json" in fetched
    for rel, content in fetched.items():
        assert content == hub.file_bytes("dataset", "tester/tiny", rel)
        assert content == pushed.get(rel, content), rel
