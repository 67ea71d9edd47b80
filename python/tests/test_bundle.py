"""compile / load_bundle / audit on a small simulated session (artimate.write_example)."""
import numpy as np
import pytest

import artimate


@pytest.fixture(scope="module")
def example(tmp_path_factory):
    folder = tmp_path_factory.mktemp("example") / "session"
    config = artimate.write_example(folder, sentence="A tip.", tongue_vertices=800)
    return config


@pytest.fixture(scope="module")
def bundle(example):
    stages = []
    b = artimate.compile(example, progress=lambda s, f: stages.append(s))
    assert stages, "the progress callback was never called"
    return b


def test_compile_in_memory(bundle):
    assert bundle.dir is None
    assert bundle.num_frames > 10
    assert bundle.times.shape == (bundle.num_frames,)
    report = bundle.report
    assert isinstance(report, dict) and report
    assert bundle.tongue.num_vertices > 100
    assert {p.name for p in bundle.parts} >= {"tongue"}
    roles = {c["role"] for c in bundle.coil_roles}
    assert "tongue" in roles


def test_tongue_vertices_are_a_view_the_bundle_owns(bundle):
    v = bundle.tongue_vertices
    assert v.shape == (bundle.num_frames, bundle.tongue.num_vertices, 3)
    assert v.base is bundle
    assert not v.flags.owndata and not v.flags.writeable
    again = bundle.tongue_vertices
    assert again.ctypes.data == v.ctypes.data  # the same memory, not a new copy
    f3 = bundle.frame(3)
    assert np.shares_memory(f3, v) and f3.shape == (bundle.tongue.num_vertices, 3)
    assert bundle.frame(-1).ctypes.data == v[-1].ctypes.data
    assert np.isfinite(v).all()
    # The animation moves the tongue.
    assert np.abs(v[-1] - v[0]).max() > 1e-4
    with pytest.raises(IndexError):
        bundle.frame(bundle.num_frames)
    faces = bundle.faces
    assert faces.shape == (bundle.tongue.num_faces, 3) and faces.max() < v.shape[1]


def test_trajectories(bundle):
    vc = bundle.virtual_coils
    assert vc.num_frames == bundle.num_frames
    p = vc.positions
    assert p.shape == (bundle.num_frames, len(vc.names), 3) and p.base is not None
    first = vc.names[0]
    np.testing.assert_array_equal(vc[first], p[:, 0, :])
    assert bundle.targets.names and bundle.coils.names


def test_compile_to_folder_then_load(example, tmp_path, bundle):
    written = artimate.compile(example, tmp_path)
    assert written.dir == tmp_path / written.name
    assert (written.dir / "manifest.json").exists()
    with pytest.raises(artimate.OutputExistsError) as e:
        artimate.compile(example, tmp_path)
    assert isinstance(e.value, FileExistsError) and "replace=True" in str(e.value)
    loaded = artimate.load_bundle(written.dir)
    assert loaded.num_frames == bundle.num_frames
    assert loaded.rate_hz == pytest.approx(bundle.rate_hz)
    assert loaded.report is not None
    np.testing.assert_allclose(loaded.virtual_coils.positions, bundle.virtual_coils.positions,
                               atol=1e-6)  # .pos stores float32 mm
    np.testing.assert_allclose(loaded.tongue_vertices, bundle.tongue_vertices, atol=1e-6)
    assert loaded.segmentation is not None


def test_compile_from_dict(example):
    import tomllib
    with open(example, "rb") as f:
        config = tomllib.load(f)
    config["output"] = {"frame_rate_hz": 50.0}
    b = artimate.compile(config, base=example.parent)
    assert b.rate_hz == pytest.approx(50.0)
    with pytest.raises(artimate.FormatError) as e:
        artimate.compile({"no_such_table": {"x": 1}}, base=example.parent)
    assert "no_such_table" in str(e.value)
    with pytest.raises(TypeError, match="config"):
        artimate.compile(42)


def test_audit_in_memory(bundle):
    frames = [0, 2, 4]
    t = artimate.audit(bundle, modes=["lbs-vp", "dqs-vp"], frames=frames)
    assert isinstance(t, artimate.AuditTable)
    assert t.num_rows == 6
    assert list(t["frame"]) == [0, 0, 2, 2, 4, 4]
    assert set(t["mode"]) == {"lbs-vp", "dqs-vp"}
    assert np.all(t["volume_ratio"] > 0.5) and np.all(t["volume_ratio"] < 1.5)
    np.testing.assert_allclose(t["volume_ratio"], t["surface_volume_ratio"], rtol=1e-9)
    assert any(k.startswith("region_") for k in t)
    df = t.to_pandas()
    assert len(df) == 6 and "j_min" in df.columns
    assert t.mode("lbs-vp").num_rows == 3
    assert t.summary


def test_audit_errors(bundle):
    with pytest.raises(artimate.InputError, match="frames"):
        artimate.audit(bundle, modes="lbs-vp", frames=[bundle.num_frames])
    with pytest.raises(artimate.InputError):
        artimate.audit(bundle, modes="no-such-mode", frames=[0])
    with pytest.raises(TypeError):
        artimate.audit(bundle, modes="lbs-vp", frames=["a"])


def test_audit_writes_a_folder(bundle, tmp_path):
    t = artimate.audit(bundle, modes="lbs-vp", frames=range(0, 6, 2), out=tmp_path / "audit")
    assert (tmp_path / "audit" / "frames.csv").exists()
    assert t.report is not None and t.num_rows == 3


def test_progress_callback_error_propagates(example):
    class Stop(Exception):
        pass

    def stop(stage, fraction):
        raise Stop(stage)

    with pytest.raises(Stop):
        artimate.compile(example, progress=stop)
