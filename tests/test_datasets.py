"""Registry: checksums, missing-file and mismatch messages, loaders on the real files."""
from __future__ import annotations

import hashlib
import os

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from thesis_lib.data import datasets as ds
from thesis_lib.sensors import attitude as S
from thesis_lib.data.recordings import load_recording, write_recording


@pytest.fixture
def no_data(tmp_path, monkeypatch):
    """Point both search folders at empty temp folders."""
    empty = tmp_path / "data_dir"
    empty.mkdir()
    monkeypatch.setenv("THESIS_DATA_DIR", str(empty))
    monkeypatch.setattr(ds, "SHARED", tmp_path / "no_shared")
    monkeypatch.setattr(ds, "REPO_DATA", tmp_path / "no_repo_data")
    return empty


def test_registry_has_the_fifteen_files():
    assert len(ds.names("broad")) == 11 and len(ds.names("sunsided-sensor-fusion")) == 4
    for e in ds.REGISTRY.values():
        assert len(e.sha256) == 64 and e.license in ("CC BY 4.0", "EUPL-1.2")
        assert e.source_url.startswith("https://github.com/") and len(e.commit) == 40


@pytest.mark.parametrize("name", sorted(ds.REGISTRY))
def test_shipped_files_match_registry_checksums(name):
    path = ds.dataset_path(name)
    assert path.parent.parent == ds.REPO_DATA or "THESIS_DATA_DIR" in os.environ
    assert hashlib.sha256(path.read_bytes()).hexdigest() == ds.REGISTRY[name].sha256


def test_every_shipped_file_is_registered_with_its_license():
    shipped = {p.name for p in ds.REPO_DATA.rglob("*.npz")}
    assert shipped == {e.filename for e in ds.REGISTRY.values()}
    for e in ds.REGISTRY.values():
        folder = ds.REPO_DATA / e.collection
        assert (folder / e.filename).is_file()
        lic = {"CC BY 4.0": "LICENSE-CC-BY-4.0.txt", "EUPL-1.2": "LICENSE-EUPL-1.2.md"}[e.license]
        assert (folder / lic).is_file(), f"{folder / lic} missing for {e.filename}"
    readme = (ds.REPO_DATA / "README.md").read_text(encoding="utf-8")
    for e in ds.REGISTRY.values():
        assert e.filename in readme, f"data/external/README.md does not describe {e.filename}"


def test_missing_file_message(no_data):
    with pytest.raises(ds.DatasetMissingError) as exc:
        ds.dataset_path("rotate_z")
    msg = str(exc.value)
    e = ds.REGISTRY["set2_rotate-ccw-around-z-pointing-up"]
    for needle in (e.filename, str(no_data), e.source_url, e.commit, e.license, e.sha256,
                   "never downloads"):
        assert needle in msg, needle
    assert isinstance(exc.value, FileNotFoundError)
    assert not ds.available("rotate_z")


def test_checksum_mismatch(no_data):
    e = ds.REGISTRY["02_undisturbed_slow_rotation_B"]
    bad = no_data / e.filename
    bad.write_bytes(b"not the BROAD file")
    with pytest.raises(ds.DatasetChecksumError) as exc:
        ds.load_broad("broad02")
    msg = str(exc.value)
    assert e.sha256 in msg and hashlib.sha256(b"not the BROAD file").hexdigest() in msg
    assert str(bad) in msg and e.source_url in msg


def test_found_in_data_dir_subfolder(tmp_path, monkeypatch):
    real = ds.REGISTRY["set2_rotate-ccw-around-x-pointing-forward"]
    real_path = ds.dataset_path(real.name)
    data_dir = tmp_path / "mine"
    (data_dir / real.collection).mkdir(parents=True)
    (data_dir / real.collection / real.filename).symlink_to(real_path)
    monkeypatch.setenv("THESIS_DATA_DIR", str(data_dir))
    monkeypatch.setattr(ds, "SHARED", tmp_path / "no_shared")
    monkeypatch.setattr(ds, "REPO_DATA", tmp_path / "no_repo_data")
    assert ds.dataset_path("rotate_x") == data_dir / real.collection / real.filename
    assert ds.search_dirs()[0] == data_dir


def test_unknown_name():
    with pytest.raises(KeyError, match="unknown dataset"):
        ds.dataset_path("nope")
    with pytest.raises(KeyError, match="not a BROAD"):
        ds.load_broad("unmoved")


def test_quat_to_rpy_matches_scipy():
    rng = np.random.default_rng(0)
    q = rng.standard_normal((100, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    roll, pitch, yaw = ds.quat_to_rpy(q)
    ref = Rotation.from_quat(q[:, [1, 2, 3, 0]]).as_euler("ZYX")  # scipy: x,y,z,w
    assert np.allclose(np.column_stack([yaw, pitch, roll]), ref, atol=1e-9)


def test_load_broad_rest_phase_agrees_with_accelerometer():
    tr = ds.load_broad("02_undisturbed_slow_rotation_B")
    assert tr.acc.shape == (53240, 3) and tr.sampling_rate == pytest.approx(285.714, abs=1e-3)
    assert 0.9 < tr.valid.mean() < 0.99 and np.isnan(tr.roll[~tr.valid]).all()
    rest = tr.valid & (tr.t < 35.0)
    r, p = S.tilt_from_accel(tr.acc[rest])
    assert np.degrees(np.abs(np.median(r - tr.roll[rest]))) < 2.0
    assert np.degrees(np.abs(np.median(p - tr.pitch[rest]))) < 2.0
    # the acc's gravity magnitude at rest
    assert np.median(np.linalg.norm(tr.acc[rest], axis=1)) == pytest.approx(9.81, abs=0.1)


def test_load_sunsided_and_convert(tmp_path):
    s = ds.load_sunsided("rotate_z")
    assert s.acc_counts.dtype == np.int16 and s.acc_lsb_per_g == 16384
    assert s.gyr_lsb_per_dps == 131 and s.mag_lsb_per_gauss == 1090
    rec = s.to_recording()
    assert not rec.synthetic and rec.metadata["license"] == "EUPL-1.2"
    assert rec.n == s.t_imu.size
    dropped = int(rec.metadata["mag_samples_dropped"])
    assert rec.mag_new.sum() + dropped == s.t_mag.size
    # every fresh row carries exactly a recorded magnetometer sample
    fresh = rec.mag[rec.mag_new]
    assert all((s.mag_counts == row).all(1).any() for row in fresh[:50])
    back = load_recording(write_recording(tmp_path / "z.csv", rec))
    assert back == rec
    acc, gyr, mag = back.conditioned()
    assert np.median(acc[:50, 2]) == pytest.approx(1.0, abs=0.05)  # z up after the sign fix


def test_data_dir_searched_before_shared(tmp_path, monkeypatch):
    """$THESIS_DATA_DIR comes first: a wrong file there is reported even though the shared
    folder has the right one (nothing falls back silently to another copy)."""
    e = ds.REGISTRY["set2_rotate-ccw-around-y-pointing-left"]
    assert ds.find(e.name) is not None                       # the shared copy exists
    monkeypatch.setenv("THESIS_DATA_DIR", str(tmp_path))
    (tmp_path / e.filename).write_bytes(b"stale copy")
    assert ds.find("rotate_y") == tmp_path / e.filename
    with pytest.raises(ds.DatasetChecksumError, match=e.sha256):
        ds.load_sunsided("rotate_y")
