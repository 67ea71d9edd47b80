"""artimate.Mesh, read_mesh / write_mesh and mri_import."""
import numpy as np
import pytest

import artimate


def tetrahedron():
    v = np.array([[0, 0, 0], [0.01, 0, 0], [0, 0.01, 0], [0, 0, 0.01]], dtype=float)
    f = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]], dtype=np.int32)
    return artimate.Mesh(v, f, "tet")


@pytest.mark.parametrize("ext", ["obj", "ply", "off", "stl"])
def test_write_then_read_round_trips(tmp_path, ext):
    m = tetrahedron()
    path = tmp_path / f"t.{ext}"
    artimate.write_mesh(m, path)
    back = artimate.read_mesh(path, unit="m")
    assert back.num_faces == 4 and back.num_vertices == 4
    # STL stores triangles, not vertices: the weld may number them differently.
    key = lambda v: v[np.lexsort(v.T[::-1])]
    np.testing.assert_allclose(key(back.vertices), key(m.vertices), atol=1e-9)


def test_vertices_are_a_view_into_the_mesh():
    m = tetrahedron()
    v = m.vertices
    v[0, 0] = 0.5
    assert m.vertices[0, 0] == 0.5
    assert v.shape == (4, 3) and m.faces.dtype == np.int32


def test_unit_is_applied(tmp_path):
    m = tetrahedron()
    artimate.write_mesh(m, tmp_path / "mm.obj", unit="mm")
    back = artimate.read_mesh(tmp_path / "mm.obj", unit="mm")
    np.testing.assert_allclose(back.vertices, m.vertices, atol=1e-12)


def test_real_tongue(shared_data):
    m = artimate.read_mesh(shared_data / "models" / "artisynth" / "badintongue.obj")
    assert (m.num_vertices, m.num_faces) == (370, 736)


def test_errors(tmp_path):
    bad = tmp_path / "bad.obj"
    bad.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n")
    with pytest.raises(artimate.FormatError) as e:
        artimate.read_mesh(bad)
    assert e.value.line == 4
    with pytest.raises(artimate.InputError):
        artimate.write_mesh(tetrahedron(), tmp_path / "x.unknown")
    with pytest.raises(artimate.InputError):
        artimate.read_mesh(bad, unit="furlong")


def test_mri_import_of_real_volume(shared_data, tmp_path):
    stages = []
    meshes, report = artimate.mri_import(
        shared_data / "mri" / "vtk-headmr" / "HeadMRVolume.mhd", tmp_path / "head.ply",
        threshold=50.0, hausdorff=False, progress=lambda s, f: stages.append((s, f)))
    assert len(meshes) == 1 and meshes[0].num_faces > 100
    assert report["kind"] == "volume"
    assert (tmp_path / "head.ply").exists()
    assert stages and all(0.0 <= f <= 1.0 for _, f in stages)
    with pytest.raises(artimate.InputError):
        artimate.mri_import(shared_data / "mri" / "vtk-headmr" / "HeadMRVolume.mhd")
