"""The Python module against the C++ library (through the isomatch tool built from the same
sources): equal eigenvalues, descriptor bytes, dissimilarities and retrieval measures; the
library's errors for bad arrays and files; the GIL released in long calls; the stubs."""

import ast
import inspect
import json
import os
import threading
import time

import numpy as np
import pytest

import isomatch
from conftest import SMALL, SMALL_OPTIONS, torus


def test_mesh_from_arrays_has_the_validation_report():
    vertices, faces = torus(1.0, 0.3, 24, 10)
    # A duplicated vertex (a copy of vertex 0 used by one face) is merged, as for a file.
    vertices = np.vstack([vertices, vertices[:1]])
    faces = faces.copy()
    faces[0, 0] = len(vertices) - 1
    mesh = isomatch.Mesh(vertices, faces)
    assert mesh.vertices.shape == (240, 3) and mesh.vertices.dtype == np.float64
    assert mesh.faces.shape == (480, 3) and mesh.faces.dtype == np.int64
    assert mesh.report.input_vertices == 241 and mesh.report.merged_duplicate_points == 1
    assert mesh.report.source == "Mesh(vertices, faces)" and mesh.name == ""
    assert not mesh.vertices.flags.writeable
    # .vertices is a view of the mesh's own points (no copy), valid as long as the view lives.
    view = mesh.vertices
    del mesh
    assert np.isfinite(view).all()


def test_repairs_strict_and_point_clouds(tmp_path):
    vertices, faces = torus(1.0, 0.3, 24, 10)
    # Two tori touching at one point (the second is the first mirrored through vertex 0, its faces
    # reversed to stay outward): a vertex with two fans, split by the repair, refused when strict.
    both_vertices = np.vstack([vertices, 2 * vertices[0] - vertices])
    both_faces = np.vstack([faces, faces[:, ::-1] + len(vertices)])
    mesh = isomatch.Mesh(both_vertices, both_faces)
    assert mesh.report.split_non_manifold_vertices == 1 and mesh.report.components == 2
    assert not mesh.report.strict and any("non-manifold" in change for change in mesh.report.changes)
    assert mesh.vertices.shape == (240, 3)  # the larger component (both are the same size)
    with pytest.raises(isomatch.InvalidMeshError, match="non-manifold vertex"):
        isomatch.Mesh(both_vertices, both_faces, strict=True)
    path = tmp_path / "bowtie.off"
    with open(path, "w") as f:
        f.write(f"OFF\n{len(both_vertices)} {len(both_faces)} 0\n")
        f.writelines("%.17g %.17g %.17g\n" % tuple(p) for p in both_vertices)
        f.writelines("3 %d %d %d\n" % tuple(t) for t in both_faces)
    assert isomatch.read_mesh(path).report.split_non_manifold_vertices == 1
    with pytest.raises(isomatch.InvalidMeshError, match="bowtie.off: non-manifold vertex"):
        isomatch.read_mesh(path, strict=True)
    # A point cloud: its points as they are in the file, and the surface reconstructed on them.
    n = 800
    z = 1 - 2 * (np.arange(n) + 0.5) / n
    angle = np.pi * (3 - np.sqrt(5)) * np.arange(n)
    cloud = np.stack([np.sqrt(1 - z * z) * np.cos(angle), np.sqrt(1 - z * z) * np.sin(angle), z], axis=1)
    cloud_path = tmp_path / "sphere.xyz"
    with open(cloud_path, "w") as f:
        f.writelines("%.17g %.17g %.17g\n" % tuple(p) for p in cloud)
    points = isomatch.read_point_cloud(cloud_path)
    assert points.shape == (n, 3) and points.dtype == np.float64
    np.testing.assert_array_equal(points, cloud)
    surface = isomatch.read_mesh(cloud_path)
    assert surface.report.reconstructed_from_points == n and len(surface.vertices) > 0.9 * n
    with pytest.raises(isomatch.InputError, match="missing.xyz"):
        isomatch.read_point_cloud(tmp_path / "missing.xyz")


def test_read_mesh_equals_the_arrays(meshes):
    mesh = isomatch.read_mesh(meshes["torus_thin"])
    vertices, faces = torus(1.0, 0.25, 32, 12)
    assert mesh.name == "torus_thin" and mesh.report.source == meshes["torus_thin"]
    np.testing.assert_array_equal(mesh.vertices, vertices)
    again = isomatch.Mesh(mesh.vertices, mesh.faces)

    def rotated(faces):  # each triangle from its smallest vertex, orientation kept
        return np.array([np.roll(f, -int(np.argmin(f))) for f in faces])
    np.testing.assert_array_equal(rotated(again.faces), rotated(mesh.faces))
    np.testing.assert_array_equal(rotated(mesh.faces), rotated(faces))


@pytest.mark.parametrize("vertices, faces, message", [
    (np.zeros((4, 2)), np.array([[0, 1, 2]]), "vertices must be an (n, 3) array, got shape (4, 2)"),
    (np.zeros((4, 3), dtype=np.float32), np.array([[0, 1, 2]]), "vertices must be float64, got float32"),
    (np.eye(3), np.array([[0.0, 1.0, 2.0]]), "faces must be an integer array, got float64"),
    (np.eye(3), np.array([0, 1, 2]), "faces must be an (m, 3) array of vertex indices, got shape (3,)"),
    (np.eye(3), np.array([[0, 1, -2]]), "face 0 has the negative vertex index -2"),
])
def test_bad_arrays_raise_input_error(vertices, faces, message):
    with pytest.raises(isomatch.InputError) as error:
        isomatch.Mesh(vertices, faces)
    assert str(error.value) == "Mesh(vertices, faces): " + message
    assert isinstance(error.value, ValueError)


def test_nan_and_out_of_range_get_the_library_messages(tmp_path, tool):
    vertices, faces = torus(1.0, 0.3, 12, 6)
    v = vertices.copy()
    v[3, 1] = np.nan
    with pytest.raises(isomatch.InputError) as from_arrays:
        isomatch.Mesh(v, faces)
    # The same soup as a file: the tool's message is the library's, with the file for the source.
    from conftest import write_off
    write_off(tmp_path / "nan.off", v, faces)
    result = tool("info", tmp_path / "nan.off", check=False)
    assert result.returncode == 1
    assert result.stderr.strip() == "isomatch info: " + str(from_arrays.value).replace("Mesh(vertices, faces)",
                                                                                   str(tmp_path / "nan.off"))
    f = faces.copy()
    f[2, 1] = len(vertices) + 5
    with pytest.raises(isomatch.InputError, match="face 2 refers to vertex 77 of 72"):
        isomatch.Mesh(vertices, f)


def test_file_errors_have_the_tool_messages(tmp_path, tool):
    missing = tmp_path / "missing.off"
    with pytest.raises(isomatch.InputError) as error:
        isomatch.read_mesh(missing)  # os.PathLike accepted
    assert tool("info", missing, check=False).stderr.strip() == f"isomatch info: {error.value}"
    broken = tmp_path / "broken.isod"
    broken.write_bytes(b"ISOD" + bytes(40))
    with pytest.raises(isomatch.InputError) as error:
        isomatch.load_descriptor(broken)
    assert str(broken) in str(error.value)


def test_exception_hierarchy():
    assert issubclass(isomatch.InvalidMeshError, isomatch.InputError)
    assert issubclass(isomatch.InputError, ValueError) and issubclass(isomatch.InputError, isomatch.Error)
    assert issubclass(isomatch.ParameterError, ValueError) and issubclass(isomatch.ParameterError, isomatch.Error)
    assert issubclass(isomatch.SolverError, RuntimeError) and issubclass(isomatch.SolverError, isomatch.Error)


def test_spectrum_equals_the_library(meshes, tool):
    mesh = isomatch.read_mesh(meshes["torus_bumpy"])
    for lumped in (False, True):
        eigenvalues, eigenfunctions = isomatch.spectrum(mesh, k=11, lumped=lumped)
        expected = json.loads(tool("spectrum", meshes["torus_bumpy"], "--k", 11, "--json",
                                   *(["--lumped"] if lumped else [])).stdout)["eigenvalues"]
        assert eigenvalues.tolist() == expected  # to the bit: the tool prints shortest round-trip numbers
        assert eigenfunctions.shape == (len(mesh.vertices), 11)
    with pytest.raises(isomatch.ParameterError):
        isomatch.spectrum(mesh, k=0)


def test_critical_points_and_esig(meshes):
    mesh = isomatch.read_mesh(meshes["torus_thick"])
    _, f = isomatch.spectrum(mesh, 5)
    critical = isomatch.critical_points(mesh, f[:, 1])
    # Euler relation on a torus (chi = 0): minima - saddles + maxima = 0.
    assert len(critical.minima) - critical.number_of_saddles + len(critical.maxima) == 0
    assert critical.types.shape == (len(mesh.vertices),)
    none = isomatch.critical_points(mesh, f[:, 1], epsilon_ratio=0)
    assert len(none.minima) >= len(critical.minima)
    with pytest.raises(isomatch.InputError):
        isomatch.critical_points(mesh, np.full(len(mesh.vertices), np.nan))
    with pytest.raises(isomatch.InputError):
        isomatch.critical_points(mesh, f[:10, 1])
    with pytest.raises(isomatch.ParameterError):
        isomatch.critical_points(mesh, f[:, 1], epsilon_ratio=-1)
    esig = isomatch.build_esig(mesh, esig_surface_points=800)
    d = esig.geodesic_distances([0, 5])
    assert d.shape == (2, len(mesh.vertices)) and d[0, 0] == 0 and d[1, 5] == 0
    # Across the torus from vertex 0 (u = 0, outer equator) to u = pi: about half the outer circle.
    # Vertex 0 is on the outer equator (R + r = 1.5): its antipode is 3 away in space, and every
    # point is reached by half the outer equator and half the tube: pi (R + r) + pi r.
    assert 3.0 < d[0].max() < 2 * np.pi
    assert d[0, 5] == pytest.approx(d[1, 0], rel=0.05)
    with pytest.raises(isomatch.ParameterError):
        esig.geodesic_distances([len(mesh.vertices)])


def test_descriptor_bytes_and_dissimilarities_equal_the_library(meshes, tool, tmp_path):
    descriptors = {}
    for name in ("torus_thin", "torus_bumpy"):
        d = isomatch.describe(isomatch.read_mesh(meshes[name]), **SMALL)
        d.save(tmp_path / f"{name}_python.isod")
        tool("describe", meshes[name], "-o", tmp_path / f"{name}_tool.isod", *SMALL_OPTIONS)
        assert (tmp_path / f"{name}_python.isod").read_bytes() == (tmp_path / f"{name}_tool.isod").read_bytes()
        descriptors[name] = d
    a, b = descriptors["torus_thin"], descriptors["torus_bumpy"]
    assert a.name == "torus_thin" and a.pssd.shape == (12, 14) and a.reference_geodesics.shape == (12, 12)
    assert a.parameters["number_of_reference_points"] == 12 and a.parameters["sampling_strategy"] == "anchored_fps"
    for method in ("bgm", "fv", "sorted", "shapedna", "combined"):
        expected = json.loads(tool("match", tmp_path / "torus_thin_tool.isod", tmp_path / "torus_bumpy_tool.isod",
                                   "--method", method, "--json").stdout)["dissimilarity"]
        assert isomatch.dissimilarity(a, b, method=method) == expected
    assert isomatch.dissimilarity(a, a) == 0
    # combined: the geometric mean of BGM per reference point and the distance of the Weyl spectra,
    # lambda_{j+1} area / (4 pi j) for the 20 non-zero eigenvalues the default descriptor stores.
    assert len(a.eigenvalues) == 21
    j = np.arange(1, 21)
    weyl = [np.asarray(d.eigenvalues)[1:] * d.area / (4 * np.pi * j) for d in (a, b)]
    expected = np.sqrt(isomatch.dissimilarity(a, b, method="bgm") / 12 * np.linalg.norm(weyl[0] - weyl[1]))
    assert isomatch.dissimilarity(a, b, method="combined") == pytest.approx(expected, rel=1e-12)
    # sorted: the L1 distance of the components' distributions over all of Q (12 levels each),
    # whose columns never decrease and whose rows are not the 12 reference points' values sorted
    # (Q holds more samples than that).
    assert a.sorted_feature.shape == (14, 12)
    assert (np.diff(a.sorted_feature, axis=1) >= 0).all()
    assert not np.array_equal(a.sorted_feature, np.sort(a.pssd.T, axis=1))
    expected = np.abs(a.sorted_feature - b.sorted_feature).sum()
    assert isomatch.dissimilarity(a, b, method="sorted") == pytest.approx(expected, rel=1e-12)
    pairs = isomatch.correspondence(a, b)
    assert sorted(pairs.tolist()) == list(range(12))
    # A descriptor written by the tool reads back into the same arrays.
    c = isomatch.load_descriptor(tmp_path / "torus_thin_tool.isod")
    np.testing.assert_array_equal(c.pssd, a.pssd)
    np.testing.assert_array_equal(c.samples, a.samples)


def test_spectral_distance_descriptors_equal_the_tool(meshes, tool, tmp_path):
    # distance is one keyword of the list like the others (default diffusion): the same bytes as
    # the tool's --distance, for the default and for the paper's geodesic distance.
    mesh = isomatch.read_mesh(meshes["torus_bumpy"])
    d = isomatch.describe(mesh, **SMALL)
    assert d.parameters["distance"] == "diffusion" and d.parameters["diffusion_time"] == 0.1
    assert np.all((d.pssd >= 0) & (d.pssd <= 1)) and np.all(d.reference_geodesics <= 1)
    geodesic = isomatch.describe(mesh, **SMALL, distance="geodesic")
    for name, descriptor, options in (("diffusion", d, []), ("geodesic", geodesic, ["--distance", "geodesic"])):
        descriptor.save(tmp_path / f"{name}_python.isod")
        tool("describe", meshes["torus_bumpy"], "-o", tmp_path / f"{name}_tool.isod", *SMALL_OPTIONS, *options)
        assert (tmp_path / f"{name}_python.isod").read_bytes() == (tmp_path / f"{name}_tool.isod").read_bytes()
    assert not np.array_equal(geodesic.pssd, d.pssd)
    with pytest.raises(isomatch.ParameterError, match="distance.*geodesic, diffusion or biharmonic"):
        isomatch.describe(mesh, distance="euclidean")


def test_compact_descriptors_equal_the_tool_and_match_the_same(meshes, tool, tmp_path):
    # save(compact=True) writes what `describe --compact` writes; a compact Database takes the
    # compact layout and its BGM and ShapeDNA dissimilarities are those of a full one.
    mesh = isomatch.read_mesh(meshes["torus_bumpy"])
    d = isomatch.describe(mesh, **SMALL)
    d.save(tmp_path / "python.isod", compact=True)
    tool("describe", meshes["torus_bumpy"], "-o", tmp_path / "tool.isod", *SMALL_OPTIONS, "--compact")
    assert (tmp_path / "python.isod").read_bytes() == (tmp_path / "tool.isod").read_bytes()
    d.save(tmp_path / "full.isod")
    assert (tmp_path / "python.isod").stat().st_size < (tmp_path / "full.isod").stat().st_size
    back = isomatch.load_descriptor(tmp_path / "python.isod")
    np.testing.assert_array_equal(back.pssd[:, :-2], d.pssd[:, :-2])
    assert back.samples.shape == (12, 3)
    with pytest.raises(isomatch.ParameterError, match="compact"):
        back.save(tmp_path / "again_full.isod")
    assert not (tmp_path / "again_full.isod").exists()
    full, compact = isomatch.Database(tmp_path / "full_db", **SMALL), isomatch.Database(tmp_path / "compact_db",
                                                                                      compact=True, **SMALL)
    assert compact.compact and not full.compact
    for name in ("torus_thin", "torus_bumpy", "torus_wide"):
        shape = isomatch.read_mesh(meshes[name])
        full.add(shape)
        compact.add(shape)
    assert isomatch.Database(tmp_path / "compact_db").compact
    for method in ("bgm", "shapedna", "combined"):
        np.testing.assert_array_equal(compact.distances(method), full.distances(method))
    with pytest.raises(isomatch.ParameterError, match="compact"):
        isomatch.Database(tmp_path / "full_db", compact=True)


def test_thread_limit_changes_no_result(meshes):
    mesh = isomatch.read_mesh(meshes["torus_bumpy"])
    assert isomatch.thread_limit() == 0
    free = isomatch.describe(mesh, **SMALL)
    isomatch.set_thread_limit(1)
    try:
        assert isomatch.thread_limit() == 1
        capped = isomatch.describe(mesh, **SMALL)
    finally:
        isomatch.set_thread_limit(0)
    assert isomatch.thread_limit() == 0
    np.testing.assert_array_equal(capped.pssd, free.pssd)
    np.testing.assert_array_equal(capped.samples, free.samples)


def test_parameters_keywords_and_errors(meshes):
    mesh = isomatch.read_mesh(meshes["torus_small"])
    defaults = isomatch.descriptor_parameters()
    assert defaults["number_of_reference_points"] == 100 and defaults["histogram_bins"] == 20
    assert defaults["sampling_strategy"] == "anchored_fps" and defaults["lumped_mass"] is False
    assert defaults["random_seed"] == 20091 and defaults["esig_surface_points"] == 8000
    assert defaults["distance"] == "diffusion" and defaults["distance_eigenfunctions"] == 21
    a = isomatch.describe(mesh, **SMALL)
    assert a.parameters == dict(defaults, **SMALL)
    # Values out of their range or not among the choices: the library's ParameterError.
    with pytest.raises(isomatch.ParameterError, match="sampling_strategy.*ours, fps, uniform or anchored_fps"):
        isomatch.describe(mesh, sampling_strategy="best")
    with pytest.raises(isomatch.ParameterError, match="number_of_reference_points"):
        isomatch.describe(mesh, number_of_reference_points=-1)
    with pytest.raises(isomatch.ParameterError, match="histogram_bins must be in"):
        isomatch.describe(mesh, histogram_bins=0)
    with pytest.raises(isomatch.ParameterError, match="epsilon_ratio"):
        isomatch.describe(mesh, epsilon_ratio=float("nan"))
    # Values of another type: TypeError naming the keyword (True is not a number of points).
    with pytest.raises(TypeError, match="number_of_reference_points must be int, got bool"):
        isomatch.describe(mesh, number_of_reference_points=True)
    with pytest.raises(TypeError, match="lumped_mass must be bool, got int"):
        isomatch.describe(mesh, lumped_mass=1)
    with pytest.raises(TypeError, match="sampling_strategy must be str"):
        isomatch.describe(mesh, sampling_strategy=0)
    # The command line's shorter names (--refs, --bins, --sampling, --epsilon) are taken as well,
    # as in describe(mesh, refs=100, bins=20, sampling="ours"); giving both names is an error.
    short = isomatch.describe(mesh, **dict({k: v for k, v in SMALL.items()
                                            if k not in ("number_of_reference_points", "histogram_bins")},
                                           refs=SMALL["number_of_reference_points"], bins=SMALL["histogram_bins"],
                                           sampling="anchored_fps", epsilon=0.2))
    assert short.parameters == a.parameters
    assert np.array_equal(short.pssd, a.pssd)
    with pytest.raises(TypeError, match="got both number_of_reference_points and refs"):
        isomatch.describe(mesh, refs=12, number_of_reference_points=12)
    # The manifest's former keys are not names.
    for old in ("seed", "esig_points", "max_samples", "eigenfunctions", "lumped"):
        with pytest.raises(TypeError, match=f"unexpected keyword argument '{old}'"):
            isomatch.describe(mesh, **{old: 1})
    with pytest.raises(TypeError, match="unexpected keyword argument 'colour'"):
        isomatch.describe(mesh, colour="red")
    # numpy integers and Python ints for a float are numbers too.
    c = isomatch.describe(mesh, **dict(SMALL, number_of_reference_points=np.int64(12), epsilon_ratio=0))
    assert c.parameters["number_of_reference_points"] == 12 and c.parameters["epsilon_ratio"] == 0.0
    b = isomatch.describe(mesh, **dict(SMALL, number_of_reference_points=13))
    with pytest.raises(isomatch.InputError, match="different parameters"):
        isomatch.dissimilarity(a, b)
    with pytest.raises(isomatch.ParameterError):
        isomatch.dissimilarity(a, a, method="best")


def test_keywords_are_the_manifest_keys(meshes, tool, tmp_path):
    """The Python keywords, in order, are the keys of the parameters line `isomatch index` writes."""
    tool("index", meshes["torus_small"], "-o", tmp_path / "db", *SMALL_OPTIONS)
    line = next(l for l in (tmp_path / "db" / "isomatch_database.txt").read_text().splitlines()
                if l.startswith("parameters "))
    manifest = dict(field.split("=") for field in line.split()[1:])
    assert list(manifest) == list(isomatch.descriptor_parameters())
    parameters = isomatch.Database(tmp_path / "db").parameters
    assert parameters == dict(isomatch.descriptor_parameters(), **SMALL)
    for name, value in parameters.items():  # the manifest's text form: booleans 0/1, reals to 17 digits
        if isinstance(value, float):
            assert float(manifest[name]) == value, name
        else:
            assert manifest[name] == (str(int(value)) if isinstance(value, bool) else str(value)), name


def test_database_equals_the_tool(meshes, tool, tmp_path):
    tool("index", *meshes.values(), "-o", tmp_path / "tool_db", *SMALL_OPTIONS)
    db = isomatch.Database(tmp_path / "python_db", **SMALL)
    for path in meshes.values():
        db.add(isomatch.read_mesh(path))
    assert db.names == sorted(meshes) and len(db) == len(meshes) and "torus_thin" in db
    for name in db.names:
        assert (tmp_path / "python_db" / f"{name}.isod").read_bytes() == (tmp_path / "tool_db" / f"{name}.isod").read_bytes()
    for method in ("bgm", "fv", "sorted", "shapedna", "combined"):
        tool("distances", tmp_path / "tool_db", "--method", method, "-o", tmp_path / f"{method}.csv")
        rows = [line.split(",") for line in (tmp_path / f"{method}.csv").read_text().splitlines()]
        expected = np.array([[float(x) for x in row[1:]] for row in rows[1:]])
        np.testing.assert_array_equal(db.distances(method=method), expected)
    query = db.query(isomatch.read_mesh(meshes["torus_bumpy"]), top=3)
    assert len(query) == 3 and query[0] == ("torus_bumpy", 0.0)
    expected = json.loads(tool("query", tmp_path / "tool_db", meshes["torus_bumpy"], "--top", 3, "--json").stdout)
    assert query == [(r["name"], r["dissimilarity"]) for r in expected["results"]]
    # Opening with other parameters is refused, with the library's message.
    with pytest.raises(isomatch.ParameterError, match="number_of_reference_points=13"):
        isomatch.Database(tmp_path / "python_db", **dict(SMALL, number_of_reference_points=13))
    assert isomatch.Database(tmp_path / "python_db").parameters == db.parameters


def test_index_equals_the_tool_and_resumes(meshes, tool, tmp_path):
    tool("index", *meshes.values(), "-o", tmp_path / "tool_db", *SMALL_OPTIONS)
    db = isomatch.Database(tmp_path / "python_db", **SMALL)
    broken = tmp_path / "broken.off"
    broken.write_text("OFF\n3 1 0\n0 0 0\n")
    first = db.index([*meshes.values(), broken], threads=2)
    assert [e["outcome"] for e in first] == ["indexed"] * len(meshes) + ["failed"]
    assert first[-1]["name"] == "broken" and first[-1]["error"].startswith(str(broken))
    for name in meshes:
        assert (tmp_path / "python_db" / f"{name}.isod").read_bytes() == (tmp_path / "tool_db" / f"{name}.isod").read_bytes()
    again = db.index(list(meshes.values()))
    assert [e["outcome"] for e in again] == ["kept"] * len(meshes)


def test_query_exact_and_candidates_equal_the_tool(meshes, tool, tmp_path):
    tool("index", *meshes.values(), "-o", tmp_path / "db", *SMALL_OPTIONS)
    db = isomatch.Database(tmp_path / "db")
    shape = db.load("torus_bumpy")
    n = len(db)
    for method in ("bgm", "combined"):
        exact = db.query(shape, top=n, method=method, exact=True)
        # Candidates >= the database: the exhaustive ranking, to the bit.
        assert db.query(shape, top=n, method=method, candidates=n) == exact
        assert db.query(shape, top=n, method=method) == exact  # the default K exceeds 6 shapes
        # Fewer candidates: K shapes, each with its exact dissimilarity, ranked by it.
        two_stage = db.query(shape, top=n, method=method, candidates=3)
        assert len(two_stage) == 3 and two_stage[0] == ("torus_bumpy", 0.0)
        assert set(two_stage) <= set(exact)
        assert [d for _, d in two_stage] == sorted(d for _, d in two_stage)
        output = tool("query", tmp_path / "db", tmp_path / "db" / "torus_bumpy.isod", "--method", method,
                      "--candidates", 3, "--json").stdout
        expected = json.loads(output)
        assert expected["search"] == "two_stage" and expected["candidates"] == 3
        assert two_stage == [(r["name"], r["dissimilarity"]) for r in expected["results"]]
        expected = json.loads(tool("query", tmp_path / "db", tmp_path / "db" / "torus_bumpy.isod", "--method", method,
                                   "--exact", "--json").stdout)
        assert expected["search"] == "exact" and expected["candidates"] is None
        assert exact == [(r["name"], r["dissimilarity"]) for r in expected["results"]]
    with pytest.raises(isomatch.ParameterError, match="at least 1 candidate"):
        db.query(shape, candidates=0)


def test_evaluate_equals_the_tool(meshes, tool, tmp_path):
    tool("index", *meshes.values(), "-o", tmp_path / "db", *SMALL_OPTIONS)
    tool("distances", tmp_path / "db", "-o", tmp_path / "m.csv")
    names = sorted(meshes)
    labels = ["bumpy" if "bumpy" in n else "plain" for n in names]
    (tmp_path / "classes.csv").write_text("shape,kind\n" + "".join(f"{n},{l}\n" for n, l in zip(names, labels)))
    expected = json.loads(tool("evaluate", tmp_path / "m.csv", "--classes", tmp_path / "classes.csv", "--json").stdout)
    measures = isomatch.evaluate(isomatch.Database(tmp_path / "db").distances(), labels)
    assert measures == expected
    with pytest.raises(isomatch.InputError):
        isomatch.evaluate(np.zeros((3, 3)), ["a", "b"])


def test_gil_is_released_during_describe(meshes):
    """While one thread is inside describe(), another runs Python code (it could not if the GIL were held)."""
    mesh = isomatch.read_mesh(meshes["torus_wide"])
    window = {}

    def work():
        window["start"] = time.monotonic()
        isomatch.describe(mesh, esig_surface_points=4000)
        window["end"] = time.monotonic()

    thread = threading.Thread(target=work)
    ticks = []
    thread.start()
    while thread.is_alive():
        ticks.append(time.monotonic())
        time.sleep(0.001)
    thread.join()
    # Ticks well inside the call (its first and last 20% left out: argument conversion, result).
    length = window["end"] - window["start"]
    inside = [t for t in ticks if window["start"] + 0.2 * length < t < window["end"] - 0.2 * length]
    assert length > 0.05 and len(inside) >= 5, (length, len(inside))


def test_docstrings_and_stubs():
    for name in ("read_mesh", "spectrum", "critical_points", "build_esig", "describe", "load_descriptor",
                 "dissimilarity", "correspondence", "evaluate", "Database", "Mesh", "Descriptor"):
        assert getattr(isomatch, name).__doc__, name
    assert "number_of_reference_points: int = 100" in isomatch.describe.__doc__
    signature = inspect.signature(isomatch.describe)
    assert signature.parameters["histogram_bins"].default == 20
    assert signature.parameters["lumped_mass"].annotation is bool
    # The stub declares every descriptor keyword with the library's default.
    stub = ast.parse(open(os.path.join(os.path.dirname(isomatch.__file__), "__init__.pyi")).read())
    describe = next(n for n in stub.body if isinstance(n, ast.FunctionDef) and n.name == "describe")
    declared = {a.arg: ast.literal_eval(d) for a, d in zip(describe.args.kwonlyargs, describe.args.kw_defaults)}
    assert declared == isomatch.descriptor_parameters()
    assert list(declared) == list(isomatch.descriptor_parameters())
    annotations = {a.arg: a.annotation.id for a in describe.args.kwonlyargs}
    assert annotations == {k: type(v).__name__ for k, v in isomatch.descriptor_parameters().items()}
