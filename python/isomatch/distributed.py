"""Indexing a collection of meshes on a Dask cluster: `isomatch index` beyond one machine.

    import isomatch.distributed
    result = isomatch.distributed.index(paths, "db")                       # LocalCluster
    result = isomatch.distributed.index(paths, "db", client=Client("tcp://scheduler:8786"))

One task per mesh. Each task reads its mesh, describes it with the database's parameters and
writes ``<database_dir>/<name>.isod`` itself, atomically (a temporary file renamed when complete,
as Database.add does), so the workers must see the mesh files and the database folder under the
same paths: a shared file system, as on a cluster (doc/distributed.md). The database then equals,
byte for byte, the one ``isomatch index`` makes of the same meshes with the same parameters.

A mesh that fails is reported with its file and message and does not stop the run; a worker that
dies loses only the descriptors it had not finished (Dask runs its tasks again elsewhere, and a
rerun of index() completes whatever is still missing): a rerun keeps every descriptor that is up
to date (written after its mesh was last modified, and readable) and describes the others.
"""

import os
import sys
import time
from dataclasses import dataclass, field

from . import _isomatch

_MESH_SUFFIXES = (".off", ".ply", ".obj", ".stl")


@dataclass
class IndexResult:
    """What index() did; the fields of ``isomatch index --json``."""

    indexed: int = 0           #: descriptors computed and written by this run
    kept: int = 0              #: up-to-date descriptors of an earlier run, not recomputed
    failed: list = field(default_factory=list)  #: (file, error message) of each mesh that failed
    seconds: float = 0.0       #: wall-clock time of the run


def _is_mesh_file(path):
    name = path.lower()
    for compressed in (".xz", ".gz"):
        if name.endswith(compressed):
            name = name[: -len(compressed)]
    return name.endswith(_MESH_SUFFIXES)


def _mesh_paths(paths):
    """Files as given, folders as the mesh files directly inside them, sorted (as `isomatch index`)."""
    if isinstance(paths, (str, os.PathLike)):
        paths = [paths]
    result = []
    for path in map(os.fspath, paths):
        if os.path.isdir(path):
            found = sorted(os.path.join(path, f) for f in os.listdir(path)
                           if _is_mesh_file(f) and os.path.isfile(os.path.join(path, f)))
            if not found:
                raise _isomatch.InputError(f"{path}: the folder holds no mesh file (.off, .ply, .obj, .stl[.xz|.gz])")
            result.extend(found)
        else:
            result.append(path)
    return result


def _limit_threads_to_worker():
    """Caps isomatch's threads in this worker process at the worker's own threads: every worker
    process of a machine would otherwise take all its cores (2 single-threaded workers on 2 cores
    indexed TOSCA in 223 s against 148 s for `isomatch index --jobs 2`, doc/results.md)."""
    try:
        from dask.distributed import get_worker
        threads = get_worker().nthreads
    except (ImportError, ValueError, AttributeError):
        return  # not in a Dask worker (a direct call): no cap
    if _isomatch.thread_limit() != threads:
        _isomatch.set_thread_limit(threads)


def _describe_into_database(path, name, database_dir):
    """The task: describe one mesh into the database. Returns None, or the error message naming the file."""
    _limit_threads_to_worker()
    try:
        database = _isomatch.Database(database_dir)
        database.add(_isomatch.read_mesh(path), name)
        return None
    except MemoryError:
        return f"{path}: out of memory"
    except _isomatch.Error as error:
        message = str(error)
        return message if message.startswith(path) else f"{path}: {message}"


class _Progress:
    """done / failed / remaining and an ETA on stderr: one line redrawn on a terminal, else a line per mesh."""

    def __init__(self, total, stream):
        self.total, self.done, self.failed, self.stream = total, 0, 0, stream
        self.start = time.monotonic()
        self.terminal = stream is not None and stream.isatty()

    def update(self, path, error):
        self.done += 1
        self.failed += error is not None
        if self.stream is None:
            return
        elapsed = time.monotonic() - self.start
        remaining = self.total - self.done
        eta = elapsed / self.done * remaining
        counts = (f"{self.done}/{self.total} done, {self.failed} failed, {remaining} remaining, "
                  f"ETA {int(eta) // 60}:{int(eta) % 60:02d}")
        if self.terminal:
            width = 30
            filled = width * self.done // max(1, self.total)
            self.stream.write(f"\r[{'#' * filled}{'.' * (width - filled)}] {counts}   ")
            if remaining == 0:
                self.stream.write("\n")
        else:
            self.stream.write(f"[{counts}] {os.path.basename(path)}" + (f" FAILED: {error}" if error else "") + "\n")
        self.stream.flush()


def index(paths, database_dir, client=None, *, progress=sys.stderr, compact=False, **parameters):
    """Describes meshes into a descriptor database on a Dask cluster, one task per mesh.

    paths: mesh files and folders (every mesh file directly inside, sorted by name), as for
    `isomatch index`; database_dir: the database folder, created (with `parameters`, the
    descriptor keywords of isomatch.describe) or opened (ParameterError if it holds descriptors
    made with other parameters); client: a dask.distributed Client (default: a LocalCluster of one
    single-threaded worker process per core, closed at the end); progress: where the progress goes
    (None for silence); compact: a database of compact .isod files, as `isomatch index --compact`
    (the workers write the layout the database's manifest names).

    Returns an IndexResult. Meshes that fail are listed in result.failed as (file, message) and
    do not stop the run; rerunning skips the descriptors that are up to date.
    Raises ValueError if two inputs have the same shape name (the file stem), ParameterError and
    InputError as Database.
    """
    start = time.monotonic()
    mesh_paths = _mesh_paths(paths)
    names = {}
    for path in mesh_paths:
        name = _isomatch.mesh_name_from_path(path)
        if name in names:
            raise ValueError(f"two inputs have the shape name '{name}': {names[name]} and {path} "
                             "(a shape is named by its file stem; rename one)")
        names[name] = path
    database_dir = os.fspath(database_dir)
    database = _isomatch.Database(database_dir, compact=compact, **parameters)  # the manifest, before any task
    todo = [(path, name) for name, path in names.items() if not database.contains_up_to_date(name, path)]
    result = IndexResult(kept=len(names) - len(todo))

    own_cluster = None
    if client is None and todo:
        from dask.distributed import Client, LocalCluster
        own_cluster = LocalCluster(n_workers=os.cpu_count() or 1, threads_per_worker=1, processes=True,
                                   dashboard_address=None)
        client = Client(own_cluster)
    try:
        if todo:
            from dask.distributed import as_completed
            bar = _Progress(len(todo), progress)
            # pure=False: a rerun after a lost worker must run the task again, not reuse a result.
            futures = {client.submit(_describe_into_database, path, name, database_dir, pure=False): path
                       for path, name in todo}
            for future in as_completed(futures):
                path = futures[future]
                try:
                    error = future.result()
                except Exception as exception:  # the task itself failed, e.g. its workers kept dying
                    error = f"{path}: {type(exception).__name__}: {exception}"
                if error is None:
                    result.indexed += 1
                else:
                    result.failed.append((path, error))
                bar.update(path, error)
    finally:
        if own_cluster is not None:
            client.close()
            own_cluster.close()
    result.failed.sort()
    result.seconds = time.monotonic() - start
    return result
