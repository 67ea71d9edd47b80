"""MVIEW .mat sessions (written here with scipy.io.savemat in USC-TIMIT's layout) and .trans
segmentations through the Python API, `artimate ema info/convert`, and compile (audio.wav)."""
import json

import numpy as np
import pytest

import artimate

scipy_io = pytest.importorskip("scipy.io", reason="needs scipy (Debian: python3-scipy)")
from scipy.io import wavfile  # noqa: E402

COILS = ["TT", "TB", "TD", "UL", "LL", "JAW"]


def write_mview(path, coils, rate_hz, audio=None, audio_rate_hz=22050.0, variable="usctimit_ema"):
    """A 1×K struct array with NAME, SRATE and SIGNAL per sensor, AUDIO first."""
    sensors = []
    if audio is not None:
        sensors.append(("AUDIO", float(audio_rate_hz), np.asarray(audio, float).reshape(-1, 1)))
    for name, signal in coils.items():
        sensors.append((name, float(rate_hz), np.asarray(signal, float)))
    arr = np.empty((1, len(sensors)), dtype=[("NAME", "O"), ("SRATE", "O"), ("SIGNAL", "O")])
    for i, s in enumerate(sensors):
        arr[0, i] = s
    scipy_io.savemat(str(path), {variable: arr})


def usc_coils(frames=40):
    t = np.arange(frames)[:, None]
    coils = {name: np.hstack([10.0 * k + 0.1 * t, -2.0 + 0.0 * t, 0.05 * k * t])
             for k, name in enumerate(COILS)}
    coils["TB"][5] = np.nan
    return coils


def test_read_ema_of_a_v5_session(tmp_path):
    path = tmp_path / "usctimit_ema_f1_001_005.mat"
    audio = 8000.0 * np.sin(np.arange(8820) * 0.05)
    coils = usc_coils()
    write_mview(path, coils, 100.0, audio)
    rec = artimate.read_ema(path)
    assert rec.names == COILS
    assert rec.rate_hz == 100.0 and rec.num_frames == 40
    assert rec.metadata["format"] == "mview"
    assert rec.metadata["mview.audio_samples"] == "8820"
    pos = rec.positions
    expected = np.stack([coils[n] for n in COILS], axis=1)
    np.testing.assert_allclose(pos, expected, equal_nan=True)
    assert not rec.valid[5, 1]


def test_ema_info_and_convert(tmp_path, cli):
    path = tmp_path / "s.mat"
    write_mview(path, usc_coils(), 100.0, np.zeros(100))
    info = json.loads(cli("ema", "info", "--json", path).stdout)
    assert info["format"] == "mview" and info["num_channels"] == 6
    cli("ema", "convert", path, tmp_path / "s.pos")
    back = artimate.read_ema(tmp_path / "s.pos")
    np.testing.assert_allclose(back.positions, artimate.read_ema(path).positions,
                               atol=1e-4, equal_nan=True)


def test_not_an_mview_struct(tmp_path, cli):
    path = tmp_path / "x.mat"
    scipy_io.savemat(str(path), {"data": np.zeros((3, 3))})
    with pytest.raises(artimate.FormatError, match="no MVIEW struct array"):
        artimate.read_ema(path)
    r = cli("ema", "info", path, check=False)
    assert r.returncode == 1 and "no MVIEW struct array" in r.stderr


def test_trans_segmentation(tmp_path):
    path = tmp_path / "s.trans"
    path.write_text("0.000,0.100,sil,,,\n0.100,0.180,dh,the,the birch canoe,1\n"
                    "0.180,0.250,ah,the,the birch canoe,1\n0.250,0.400,b,birch,the birch canoe,2\n")
    phones = artimate.read_segmentation(path)
    assert [p[2] for p in phones] == ["sil", "dh", "ah", "b"]
    tiers = artimate.read_segmentation(path, all_tiers=True)
    assert [w[2] for w in tiers["words"]] == ["the", "birch"]
    assert tiers["words"][0][:2] == (0.1, 0.25)
    assert tiers["sentences"] == [(0.1, 0.4, "the birch canoe")]


@pytest.mark.filterwarnings("ignore::scipy.io.wavfile.WavFileWarning")  # libsndfile's PEAK chunk
def test_compile_from_an_mview_session_writes_its_audio(tmp_path):
    """The example session as an MVIEW file: the bundle's audio.wav is its AUDIO channel."""
    config = artimate.write_example(tmp_path / "ex", sentence="A tip.", tongue_vertices=800)
    rec = artimate.read_ema(config.parent / "session.pos")
    rate, audio = wavfile.read(config.parent / "session.wav")
    coils = {n: rec.positions[:, c, :] for c, n in enumerate(rec.names)}
    mat = tmp_path / "session.mat"
    write_mview(mat, coils, rec.rate_hz, audio.astype(float), audio_rate_hz=rate)
    import tomllib
    with open(config, "rb") as f:
        cfg = tomllib.load(f)
    cfg["ema"]["file"] = str(mat)
    cfg["ema"].pop("format", None)  # the example names its .pos format; detect instead
    cfg.setdefault("media", {}).pop("audio", None)
    cfg["output"] = {"frame_rate_hz": 50.0}
    b = artimate.compile(cfg, tmp_path / "out", base=config.parent)
    wav = b.dir / "audio.wav"
    assert wav.exists()
    got_rate, got = wavfile.read(wav)
    assert got_rate == rate and len(got) == len(audio)
    scale = 32768.0 if np.abs(audio).max() > 1 else 1.0
    np.testing.assert_allclose(got, audio / scale, atol=1e-4)
