"""artimate.read_ema / write_ema / read_segmentation against the CLI and known values."""
import json

import numpy as np
import pytest

import artimate


def info(cli, path):
    return json.loads(cli("ema", "info", "--json", path).stdout)


def check_against_info(rec, j):
    assert rec.num_frames == j["num_frames"]
    assert rec.num_channels == j["num_channels"]
    assert rec.rate_hz == j["sample_rate_hz"]
    assert rec.start_time_s == j["time_origin_s"]
    assert rec.metadata == j["metadata"]
    assert (rec.orientations is not None) == j["has_orientation"]
    assert rec.names == [c["name"] for c in j["channels"]]
    pos = rec.positions
    assert pos.shape == (rec.num_frames, rec.num_channels, 3) and pos.dtype == np.float64
    for c, ch in enumerate(j["channels"]):
        ok = ~np.isnan(pos[:, c, :]).any(axis=1)
        assert ok.sum() == ch["valid_samples"]
        assert (~ok).sum() == ch["bad_samples"]
        for a, axis in enumerate("xyz"):
            lo, hi = ch["range_mm"][axis]
            if lo is None:
                assert not ok.any()
            else:
                assert np.nanmin(pos[:, c, a]) == pytest.approx(lo, abs=1e-9)
                assert np.nanmax(pos[:, c, a]) == pytest.approx(hi, abs=1e-9)
    assert np.array_equal(rec.valid, ~np.isnan(pos).any(axis=2))


def test_real_ag500_recording_matches_ema_info(shared_data, cli):
    path = shared_data / "ema" / "rticulate" / "0025.pos"
    rec = artimate.read_ema(path)
    check_against_info(rec, info(cli, path))
    assert rec.metadata["format"] == "ag500"
    assert rec.times[1] - rec.times[0] == pytest.approx(1.0 / rec.rate_hz)


def test_real_ndi_recording_matches_ema_info(shared_data, cli):
    path = shared_data / "ema" / "ematoblender" / "Example3.tsv"
    rec = artimate.read_ema(path)
    check_against_info(rec, info(cli, path))
    assert rec.quality_kind == "ndi_status"
    # Status 119 (missing) samples read as NaN positions.
    missing = rec.quality == 119
    assert np.isnan(rec.positions[missing]).all()


@pytest.mark.parametrize("name", ["ag500.pos", "ag501.pos"])
def test_artk_fixtures_match_ema_info(shared_data, cli, name):
    path = shared_data / "ema" / "artk-format" / name
    check_against_info(artimate.read_ema(path), info(cli, path))


def made_recording():
    rng = np.random.default_rng(3)
    pos = rng.normal(0.0, 20.0, size=(50, 3, 3))
    pos[7, 1, :] = np.nan
    return artimate.Recording(["TT", "TB", "TD"], pos, 200.0, start_time_s=0.5), pos


@pytest.mark.parametrize("ext", ["pos", "est", "csv"])
def test_write_then_read_round_trips(tmp_path, ext):
    rec, pos = made_recording()
    path = tmp_path / f"out.{ext}"
    artimate.write_ema(rec, path)
    back = artimate.read_ema(path)
    assert back.names == ["TT", "TB", "TD"]
    assert back.rate_hz == pytest.approx(200.0)
    assert back.num_frames == 50
    got = back.positions
    assert np.array_equal(np.isnan(got), np.isnan(pos))
    np.testing.assert_allclose(got[~np.isnan(pos)], pos[~np.isnan(pos)], rtol=1e-6, atol=1e-4)


def test_recording_from_arrays_keeps_values():
    rec, pos = made_recording()
    np.testing.assert_allclose(rec.positions, pos, rtol=1e-14, atol=1e-12)  # mm → m → mm
    assert not rec.valid[7, 1] and rec.valid[7, 0]
    assert rec.times[0] == 0.5
    assert rec.orientations is None and rec.quality is None


def test_bad_shapes_and_types_name_the_argument():
    with pytest.raises(ValueError, match="positions"):
        artimate.Recording(["a", "b"], np.zeros((4, 3, 3)), 100.0)
    with pytest.raises(ValueError, match="positions"):
        artimate.Recording(["a"], np.zeros((4, 1, 2)), 100.0)
    with pytest.raises(ValueError, match="orientations"):
        artimate.Recording(["a"], np.zeros((4, 1, 3)), 100.0, orientations=np.zeros((5, 1, 3)))
    with pytest.raises(artimate.InputError):
        artimate.Recording(["a"], np.zeros((4, 1, 3)), -1.0)
    with pytest.raises(TypeError):
        artimate.read_ema(42)
    with pytest.raises(TypeError):
        artimate.Recording("ab", "not an array", 100.0)


def test_malformed_file_raises_format_error_with_the_cli_message(tmp_path, cli):
    path = tmp_path / "broken.ema"
    path.write_text("EST_File Track\nDataType ascii\nNumFrames 2\nNumChannels 1\n"
                    "Channel_0 tt_x\nEST_Header_End\n0.0 1 1.0\nbad 1 2.0\n")
    with pytest.raises(artimate.FormatError) as e:
        artimate.read_ema(path)
    assert e.value.file == str(path)
    assert e.value.line is not None
    assert isinstance(e.value, ValueError)
    r = cli("ema", "info", path, check=False)
    assert r.returncode == 1
    assert r.stderr.strip() == "artimate: error: " + str(e.value)


def test_missing_file_raises_io_error(tmp_path):
    with pytest.raises(artimate.IoError) as e:
        artimate.read_ema(tmp_path / "absent.pos")
    assert isinstance(e.value, OSError)
    assert "absent.pos" in str(e.value)


def test_segmentation_of_real_label_file(shared_data):
    segs = artimate.read_segmentation(shared_data / "labels" / "artimate-test.lab")
    assert len(segs) > 0
    start, end, label = segs[0]
    assert isinstance(label, str) and end >= start
    assert all(a[1] <= b[0] + 1e-12 for a, b in zip(segs, segs[1:]))
    tiers = artimate.read_segmentation(shared_data / "labels" / "artimate-test.lab", all_tiers=True)
    assert list(tiers.values())[0] == segs


def test_read_speed_close_to_the_cpp_reader(tmp_path):
    """A 60 s AG501 file: read_ema + positions (NumPy, mm, NaN) within 1.5× of the C++ read
    alone (read_ema without touching an array). Best of several runs, to ride out load."""
    import time
    frames, coils = 60 * 250, 16
    rng = np.random.default_rng(1)
    rec = artimate.Recording([f"S{i}" for i in range(coils)],
                             rng.normal(0, 30, size=(frames, coils, 3)), 250.0)
    path = tmp_path / "long.pos"
    artimate.write_ema(rec, path)
    artimate.read_ema(path)  # warm the page cache

    def best(f, n=7):
        times = []
        for _ in range(n):
            t0 = time.perf_counter()
            f()
            times.append(time.perf_counter() - t0)
        return min(times)

    cpp = best(lambda: artimate.read_ema(path))
    py = best(lambda: artimate.read_ema(path).positions)
    assert py <= 1.5 * cpp + 2e-3, f"read_ema + positions {py * 1e3:.1f} ms vs C++ read {cpp * 1e3:.1f} ms"
