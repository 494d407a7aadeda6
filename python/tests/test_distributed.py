"""isomatch.distributed.index on a LocalCluster of 2 workers: the database equals `isomatch index`'s
byte for byte, a corrupt mesh is reported without stopping the run, a rerun resumes, and killing a
worker in the middle of a run loses no descriptor."""

import os
import signal
import threading
import time

import pytest

pytest.importorskip("dask.distributed")
from dask.distributed import Client, LocalCluster  # noqa: E402

import isomatch  # noqa: E402
import isomatch.distributed  # noqa: E402
from conftest import SMALL, SMALL_OPTIONS, torus, write_off  # noqa: E402


@pytest.fixture(scope="module")
def client():
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster, \
            Client(cluster) as c:
        yield c


@pytest.fixture(scope="module")
def collection(tmp_path_factory, meshes):
    """The generated meshes plus more tori (enough for a worker to be killed mid-run) and a corrupt file."""
    folder = tmp_path_factory.mktemp("collection")
    for name, path in meshes.items():
        os.symlink(path, folder / f"{name}.off")
    for k in range(8):
        write_off(folder / f"extra_{k}.off", *torus(1.0 + 0.1 * k, 0.3, 30 + 2 * k, 10, 0.05 * k))
    (folder / "corrupt.off").write_text("OFF\n4 2 0\n0 0 0\n1 0 0\n")  # truncated
    return folder


@pytest.fixture(scope="module")
def tool_database(collection, tool, tmp_path_factory):
    folder = tmp_path_factory.mktemp("tool") / "db"
    assert tool("index", collection, "-o", folder, "--jobs", 2, *SMALL_OPTIONS, check=False).returncode == 1  # corrupt.off
    return folder


def same_files(a, b, temporaries_allowed=False):
    """The same descriptors and manifest, to the byte. A writer killed while writing leaves its
    temporary (<name>.isod.tmp.<pid>.<n>), which readers ignore."""
    names = sorted(os.listdir(a))
    if temporaries_allowed:
        assert all(".isod.tmp." in n for n in names if not (n.endswith(".isod") or n == "isomatch_database.txt"))
        names = [n for n in names if ".isod.tmp." not in n]
    assert names == sorted(os.listdir(b))
    for name in names:
        assert (a / name).read_bytes() == (b / name).read_bytes(), name


def test_index_equals_the_tool_reports_the_corrupt_mesh_and_resumes(collection, tool_database, client, tmp_path, capsys):
    import sys
    result = isomatch.distributed.index(collection, tmp_path / "db", client=client, progress=sys.stderr, **SMALL)
    assert result.indexed == 14 and result.kept == 0
    assert [os.path.basename(f) for f, _ in result.failed] == ["corrupt.off"]
    assert result.failed[0][1].startswith(str(collection / "corrupt.off") + ": ")
    same_files(tmp_path / "db", tool_database)
    progress = capsys.readouterr().err
    assert "14/15 done" in progress and "FAILED" in progress and "ETA" in progress and "0 remaining" in progress

    again = isomatch.distributed.index(collection, tmp_path / "db", client=client, progress=None, **SMALL)
    assert again.indexed == 0 and again.kept == 14 and len(again.failed) == 1
    with pytest.raises(isomatch.ParameterError):
        isomatch.distributed.index(collection, tmp_path / "db", client=client, **dict(SMALL, number_of_reference_points=13))


def test_killing_a_worker_loses_nothing(collection, tool_database, client, tmp_path):
    database = tmp_path / "db"
    outcome = {}
    run = threading.Thread(target=lambda: outcome.setdefault(
        "result", isomatch.distributed.index(collection, database, client=client, progress=None, **SMALL)))
    run.start()
    while not (database.exists() and any(n.endswith(".isod") for n in os.listdir(database))):
        assert run.is_alive(), "the run ended before any descriptor appeared"
        time.sleep(0.005)
    written_before_kill = sum(n.endswith(".isod") for n in os.listdir(database))
    victim = sorted(client.run(os.getpid).values())[0]
    os.kill(victim, signal.SIGKILL)  # the nanny starts a new worker; Dask reruns the lost task
    run.join()
    assert written_before_kill < 14, "the worker was killed after the run had finished"
    # Whatever the first run did, what is in the folder is complete, and a rerun completes the rest.
    db = isomatch.Database(database)
    for name in db.names:
        db.load(name)
    rerun = isomatch.distributed.index(collection, database, client=client, progress=None, **SMALL)
    assert rerun.indexed + rerun.kept == 14 and len(rerun.failed) == 1
    same_files(database, tool_database, temporaries_allowed=True)


def test_local_cluster_by_default_and_duplicate_names(meshes, tmp_path):
    subset = [meshes["torus_thin"], meshes["torus_small"]]
    result = isomatch.distributed.index(subset, tmp_path / "db", progress=None, **SMALL)
    assert result.indexed == 2 and not result.failed
    copy = tmp_path / "copy"
    copy.mkdir()
    os.symlink(meshes["torus_thin"], copy / "torus_thin.off")
    with pytest.raises(ValueError, match="torus_thin"):
        isomatch.distributed.index([meshes["torus_thin"], str(copy / "torus_thin.off")], tmp_path / "db2")
