"""Registry and loaders of the external (third-party) IMU recordings. Never downloads.

Two collections, shipped in ``data/external/`` with their licenses (see its README):

* **BROAD** (Laidig, Caruso, Cereatti, Seel 2021; CC BY 4.0): ten trials of a myon aktos-t
  IMU with OptiTrack ground truth, 285.714 Hz, converted to ``.npz``.
* **sunsided/sensor-fusion** data set 2 (Markus Mayer; EUPL-1.2): real MPU6050 + HMC5883L
  (the GY-87's chip pair) int16 counts, one 10-minute stationary file and three rotations.

Files are looked up, in order, in ``$THESIS_DATA_DIR`` (either directly or in a
``broad/`` / ``sunsided-sensor-fusion/`` subfolder, an override), in the repository's
``data/external/`` (:data:`REPO_DATA`) and in ``thesis_lib.paths.SHARED / "external-data"``. The SHA-256 of a found file is checked against the registry; a missing file
raises :class:`DatasetMissingError` and a wrong one :class:`DatasetChecksumError`, both telling
where to get the file (source repository, commit, path, license, expected checksum). Nothing
is ever downloaded.
"""
from __future__ import annotations

import hashlib
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from thesis_lib.core.angles import wrap_angle
from thesis_lib.data.conditioning import SUNSIDED, Conditioning, fit_hard_iron
from thesis_lib.paths import DATA, SHARED
from thesis_lib.data.recordings import FORMAT, Recording

__all__ = ["DatasetFile", "REGISTRY", "DatasetError", "DatasetMissingError",
           "DatasetChecksumError", "search_dirs", "find", "dataset_path", "verify", "sha256",
           "BroadTrial", "SunsidedRecording", "load_broad", "load_sunsided", "quat_to_rpy",
           "names", "available", "sunsided_conditioning", "YAW_NWU_TO_ENU", "attitude_errors"]

BROAD_CITATION = ("D. Laidig, M. Caruso, A. Cereatti, T. Seel, \"BROAD - A Benchmark for Robust "
                  "Inertial Orientation Estimation\", Data 6(7):72, 2021, "
                  "doi:10.3390/data6070072")
SUNSIDED_CITATION = "Markus Mayer (sunsided), \"sensor-fusion\" data set #2"
YAW_NWU_TO_ENU = np.pi / 2
"""Add to a NWU yaw (the thesis's world frame, Eq 3.11) to get the ENU yaw of BROAD's truth."""


@dataclass(frozen=True)
class DatasetFile:
    """One registered external file."""

    name: str
    collection: str
    filename: str
    sha256: str
    license: str
    citation: str
    source_url: str
    commit: str
    source_path: str
    description: str
    aliases: tuple[str, ...] = field(default=())

    def where_to_get(self) -> str:
        """Human-readable provenance: source, commit, path, license, checksum."""
        return (f"  {self.collection}/{self.filename}\n"
                f"    source : {self.source_url} (commit {self.commit}), {self.source_path}\n"
                f"    license: {self.license}; cite: {self.citation}\n"
                f"    sha256 : {self.sha256}\n"
                f"    note   : the files here are lossless .npz conversions of the source "
                f"(see data/external/README.md)")


def _broad(stem: str, alias: str, desc: str, sha: str) -> DatasetFile:
    return DatasetFile(
        name=stem, collection="broad", filename=f"{stem}.npz", sha256=sha,
        license="CC BY 4.0", citation=BROAD_CITATION,
        source_url="https://github.com/dlaidig/broad",
        commit="7e2f8189bb4a3ac91eae32c69b6bc87f08a6e2ad",
        source_path=f"data_hdf5/{stem}.hdf5", description=desc, aliases=(alias,))


def _sun(stem: str, alias: str, desc: str, sha: str) -> DatasetFile:
    trial = stem.removeprefix("set2_")
    return DatasetFile(
        name=stem, collection="sunsided-sensor-fusion", filename=f"{stem}.npz", sha256=sha,
        license="EUPL-1.2", citation=SUNSIDED_CITATION,
        source_url="https://github.com/sunsided/sensor-fusion",
        commit="f16045a9d1d4f9037a183f436fe3c098a38ad99d",
        source_path=f"data/set-2/{trial}/{{mpu6050_accelerometer,mpu6050_gyroscope,"
                    f"mpu6050_temperature,hmc5883l_compass}}.mat",
        description=desc, aliases=(alias,))


REGISTRY: dict[str, DatasetFile] = {f.name: f for f in (
    _broad("02_undisturbed_slow_rotation_B", "broad02",
           "slow rotation only, 53 240 samples, 186 s, rest for the first 40.1 s",
           "c35021165858c5f9a77e7ac5ba32736af6d524e892686499f1ac0c37139dc8e6"),
    _broad("05_undisturbed_slow_rotation_with_breaks_B", "broad05",
           "slow rotation without translation, three breaks of 10 s, 59 212 samples, 207 s",
           "d85ab88ffdd9eb35be687c43b0636495887a56503942fe4874576001f0706d0b"),
    _broad("07_undisturbed_fast_rotation_B", "broad07",
           "fast rotation only (up to 1446 deg/s), 52 518 samples, 184 s",
           "d91c1f42a0fd1647d3c38740d6912589afeafb678f08d4e0596b955e65fbae31"),
    _broad("11_undisturbed_slow_translation_B", "broad11",
           "slow translation, almost no rotation, 54 214 samples, 190 s",
           "1641341b86db33de864ac7084178399c9595626d5bf18ba35985489ad3f1fff9"),
    _broad("14_undisturbed_slow_translation_with_breaks_B", "broad14",
           "slow translation without rotation, three breaks of 10 s, 55 402 samples, 194 s",
           "3c36ce3692a8b99c58eaeed48b2deae7c5ab555c04200cea6b9d9fa624a00bdf"),
    _broad("15_undisturbed_fast_translation_A", "broad15",
           "fast translation without rotation (specific force up to 5.5 g), 52 556 samples, 184 s",
           "558cc77eaf2f2482cb484e90568c1e43a3ebc36f0657c16ea23cccda0376d98b"),
    _broad("24_disturbed_tapping_A", "broad24",
           "medium-speed rotation, no translation, tapping with a finger, 57 746 samples, 202 s",
           "b0983421fb9dc1ab0a0727d52c108ceaf900ec95487e7b4f238e2a82db470f69"),
    _broad("27_disturbed_phone_vibration_B", "broad27",
           "medium-speed translation without rotation, a vibrating smartphone, 54 952 samples, 192 s",
           "48a8fcebf6ca6652fc36e8094f9babb39b45f2d814596cedd5361a9c8b6b7421"),
    _broad("31_disturbed_stationary_magnet_D", "broad31",
           "combined rotation/translation, four breaks of 5 s, a magnet at a fixed place in the room, 49 824 samples, 174 s",
           "5fbefbcfb043117b07a93af4f1188ce0ff0b58d1bc47015c73890293ec85bd55"),
    _broad("32_disturbed_attached_magnet_1cm", "broad32",
           "combined motion with a magnet 1 cm from the IMU, 47 639 samples, 167 s",
           "4be46f8c796f072d28af261afdc263ca251fdca2f4a17f1a5f4d62cb3419e226"),
    _broad("36_disturbed_attached_magnet_5cm", "broad36",
           "combined motion with a magnet attached 5 cm from the IMU, 46 647 samples, 163 s",
           "ea62b71dc12cd09be100a58b11e9a703fa0fd2d6026a3a8f3234d733e8a459c5"),
    _sun("set2_unmoved-with-x-pointing-forward-10min", "unmoved",
         "stationary, x forward, z up, 655 s",
         "13c7b81f38b0b5e758f485fc818d72473f73c04356d508497a47c6973611f4f1"),
    _sun("set2_rotate-ccw-around-z-pointing-up", "rotate_z",
         "two CCW 360 deg turns about vertical z (yaw), 24 s",
         "5963097cc7b65cc3c91ab94e55622249a7029ce0d5aaee1bad976c2742384d49"),
    _sun("set2_rotate-ccw-around-x-pointing-forward", "rotate_x",
         "two CCW 360 deg turns about x (roll), 24 s",
         "a1c81f945af4709f7219fc538fc7f0049c19066c0066a781222b955826dc289f"),
    _sun("set2_rotate-ccw-around-y-pointing-left", "rotate_y",
         "two CCW 360 deg turns about y (pitch), 29 s",
         "d4e25d4f0add91ceed73ff38640770afb3416b0f7ef86b1e53dec57eab10652a"),
)}
"""Every registered file, by name; the checksums were computed from the shared files."""

REPO_DATA: Path = DATA / "external"
"""The copies shipped in the repository (``data/external/``, with license texts)."""

_ALIASES = {a: f.name for f in REGISTRY.values() for a in f.aliases}


class DatasetError(Exception):
    """Base class of the registry's errors."""


class DatasetMissingError(DatasetError, FileNotFoundError):
    """A registered file is in none of the search folders."""


class DatasetChecksumError(DatasetError, ValueError):
    """A file was found but its SHA-256 differs from the registry's."""


def names(collection: str | None = None) -> list[str]:
    """Registered names (optionally of one collection: ``broad``, ``sunsided-sensor-fusion``)."""
    return [n for n, f in REGISTRY.items() if collection in (None, f.collection)]


def _entry(name: str) -> DatasetFile:
    key = name.removesuffix(".npz")
    key = _ALIASES.get(key, key)
    if key not in REGISTRY:
        raise KeyError(f"unknown dataset {name!r}; registered: {sorted(REGISTRY)} "
                       f"(aliases {sorted(_ALIASES)})")
    return REGISTRY[key]


def search_dirs() -> list[Path]:
    """Folders searched, in order: ``$THESIS_DATA_DIR`` (if set), :data:`REPO_DATA`, then
    ``SHARED/external-data``."""
    dirs = []
    env = os.environ.get("THESIS_DATA_DIR")
    if env:
        dirs.append(Path(env))
    dirs += [REPO_DATA, SHARED / "external-data"]
    return dirs


def sha256(path: str | os.PathLike) -> str:
    """SHA-256 hex digest of a file."""
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for chunk in iter(lambda: fh.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


_VERIFIED: dict[tuple[str, int, int], str] = {}


def verify(path: str | os.PathLike, entry: DatasetFile) -> None:
    """Raise :class:`DatasetChecksumError` unless ``path`` has ``entry.sha256``."""
    p = Path(path)
    st = p.stat()
    key = (str(p.resolve()), st.st_size, st.st_mtime_ns)
    digest = _VERIFIED.get(key) or sha256(p)
    if digest != entry.sha256:
        raise DatasetChecksumError(
            f"checksum mismatch for {p}:\n    expected sha256 {entry.sha256}\n"
            f"    found    sha256 {digest}\nThe file is corrupt or a different version. "
            f"Get the right one:\n{entry.where_to_get()}")
    _VERIFIED[key] = digest


def find(name: str) -> Path | None:
    """Path of the first candidate file for ``name`` in :func:`search_dirs`, or ``None``."""
    e = _entry(name)
    for d in search_dirs():
        for cand in (d / e.filename, d / e.collection / e.filename):
            if cand.is_file():
                return cand
    return None


def dataset_path(name: str) -> Path:
    """Verified path of a registered file.

    Parameters
    ----------
    name : str
        A :data:`REGISTRY` name or alias (``"broad02"``, ``"unmoved"``, ...).

    Returns
    -------
    Path
        The first match in :func:`search_dirs`, its SHA-256 checked.

    Raises
    ------
    KeyError
        Unknown name.
    DatasetMissingError
        In no search folder; the message lists the folders tried and where to get the file
        (source repository, commit, path, license, checksum).
    DatasetChecksumError
        Found but with another SHA-256; the message gives both digests and the source.
    """
    e = _entry(name)
    p = find(name)
    if p is None:
        tried = "\n".join(f"    {d / e.filename}\n    {d / e.collection / e.filename}"
                          for d in search_dirs())
        raise DatasetMissingError(
            f"external data file {e.filename!r} ({e.description}) not found. Looked in:\n"
            f"{tried}\nThis package never downloads data. Get the file and put it in one of "
            f"those folders (or point $THESIS_DATA_DIR at its folder):\n{e.where_to_get()}")
    verify(p, e)
    return p


def available(name: str) -> bool:
    """True if ``name`` is found with the right checksum."""
    try:
        dataset_path(name)
    except DatasetError:
        return False
    return True


# --------------------------------------------------------------------------- BROAD

def quat_to_rpy(q: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """ZYX roll, pitch, yaw (rad) of unit quaternions ``[w, x, y, z]`` (body -> world).

    roll = atan2(2(wx+yz), 1-2(x^2+y^2)), pitch = asin(2(wy-zx)), yaw = atan2(2(wz+xy),
    1-2(y^2+z^2)); NaN rows stay NaN.
    """
    q = np.asarray(q, dtype=float)
    w, x, y, z = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    roll = np.arctan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    pitch = np.arcsin(np.clip(2 * (w * y - z * x), -1.0, 1.0))
    yaw = np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    return roll, pitch, yaw


@dataclass
class BroadTrial:
    """One BROAD trial. Units: s, m/s^2, rad/s, uT, rad; frames: sensor and ENU.

    ``quat`` is the sensor frame relative to ENU (magnetic north), NaN at optical dropouts;
    ``roll``/``pitch``/``yaw`` (ZYX, ENU) come from it and are NaN there too; ``valid`` marks
    the rows with ground truth; ``movement`` the motion phase BROAD evaluates.
    """

    name: str
    t: np.ndarray
    acc: np.ndarray
    gyr: np.ndarray
    mag: np.ndarray
    quat: np.ndarray
    roll: np.ndarray
    pitch: np.ndarray
    yaw: np.ndarray
    valid: np.ndarray
    movement: np.ndarray
    pos: np.ndarray
    sampling_rate: float
    info: str
    entry: DatasetFile

    @property
    def rpy(self) -> np.ndarray:
        """``(N, 3)`` ground-truth roll, pitch, yaw in rad (ENU yaw)."""
        return np.column_stack([self.roll, self.pitch, self.yaw])


def load_broad(name: str) -> BroadTrial:
    """Load a BROAD trial by name (``"02_undisturbed_slow_rotation_B"`` or alias ``"broad02"``).

    Rows where the IMU itself has NaN (none in the registered files) are dropped; rows with
    NaN ground truth are kept and flagged ``valid = False``.
    """
    e = _entry(name)
    if e.collection != "broad":
        raise KeyError(f"{name!r} is not a BROAD trial; BROAD: {names('broad')}")
    with np.load(dataset_path(name)) as d:
        t, acc, gyr, mag = (np.asarray(d[k], float) for k in ("t", "acc", "gyr", "mag"))
        quat = np.asarray(d["opt_quat"], float)
        pos = np.asarray(d["opt_pos"], float)
        movement = np.asarray(d["movement"], bool)
        rate = float(d["sampling_rate"])
        info = str(d["info"])
    imu_ok = np.isfinite(acc).all(1) & np.isfinite(gyr).all(1) & np.isfinite(mag).all(1)
    if not imu_ok.all():
        t, acc, gyr, mag, quat, pos, movement = (a[imu_ok] for a in
                                                 (t, acc, gyr, mag, quat, pos, movement))
    valid = np.isfinite(quat).all(1)
    roll, pitch, yaw = quat_to_rpy(quat)
    return BroadTrial(name=e.name, t=t, acc=acc, gyr=gyr, mag=mag, quat=quat, roll=roll,
                      pitch=pitch, yaw=yaw, valid=valid, movement=movement, pos=pos,
                      sampling_rate=rate, info=info, entry=e)


# --------------------------------------------------------------------------- sunsided

@dataclass
class SunsidedRecording:
    """A sunsided MPU6050/HMC5883L recording as int16 counts (host receive times in s).

    ``conditioning`` (:data:`thesis_lib.sensors.attitude.SUNSIDED`) maps the counts to g, rad/s and gauss
    in an x-forward, y-left, z-up frame with specific force.
    """

    name: str
    t_imu: np.ndarray
    acc_counts: np.ndarray
    gyr_counts: np.ndarray
    temp_C: np.ndarray
    t_mag: np.ndarray
    mag_counts: np.ndarray
    acc_lsb_per_g: int
    gyr_lsb_per_dps: int
    mag_lsb_per_gauss: int
    entry: DatasetFile
    conditioning: Conditioning = SUNSIDED

    def to_recording(self) -> Recording:
        """Convert to the package's :class:`~thesis_lib.data.recordings.Recording` (``gy87-csv 1``).

        One row per IMU sample at ``t_us = round(t_imu * 1e6)``; each row carries the latest
        magnetometer sample with ``t_mag <= t_imu`` and ``mag_new = 1`` when it is newer than
        the previous row's. When several magnetometer samples fall between two IMU samples only
        the latest is kept; the header key ``mag_samples_dropped`` counts them.
        """
        t_us = np.rint(self.t_imu * 1e6).astype(np.int64)
        t_mag_us = np.rint(self.t_mag * 1e6).astype(np.int64)
        idx = np.searchsorted(t_mag_us, t_us, side="right") - 1
        has = idx >= 0
        mag = np.zeros((t_us.size, 3), np.int16)
        mag[has] = self.mag_counts[idx[has]]
        prev = np.concatenate([[-1], idx[:-1]])
        mag_new = has & (idx != prev)
        used = np.unique(idx[has]).size
        md = {
            "format": FORMAT,
            "source": f"sunsided/sensor-fusion {self.entry.commit[:12]} "
                      f"{self.entry.source_path} via thesis_lib.data.datasets.to_recording",
            "device": "MPU6050 + HMC5883L (same chips as the GY-87)",
            "synthetic": "no",
            "sample_rate_hz": "100",
            "conditioning": self.conditioning.to_json(),
            "acc_range": "+-2 g, 16384 LSB/g",
            "gyr_range": "+-250 deg/s, 131 LSB/(deg/s)",
            "mag_range": "HMC5883L gain 1090 LSB/gauss",
            "mag_rate_hz": "about 75-77",
            "units": "counts; t_us = host receive time (bursty)",
            "license": self.entry.license,
            "citation": self.entry.citation,
            "source_url": self.entry.source_url,
            "mag_samples_dropped": str(int(self.t_mag.size - used)),
        }
        return Recording(metadata=md, t_us=t_us, acc=self.acc_counts, gyr=self.gyr_counts,
                         mag=mag, mag_new=mag_new)


def load_sunsided(name: str) -> SunsidedRecording:
    """Load a sunsided recording (``"set2_unmoved-with-x-pointing-forward-10min"`` or aliases
    ``"unmoved"``, ``"rotate_x"``, ``"rotate_y"``, ``"rotate_z"``)."""
    e = _entry(name)
    if e.collection != "sunsided-sensor-fusion":
        raise KeyError(f"{name!r} is not a sunsided file; sunsided: "
                       f"{names('sunsided-sensor-fusion')}")
    with np.load(dataset_path(name)) as d:
        return SunsidedRecording(
            name=e.name, t_imu=np.asarray(d["t_imu"], float),
            acc_counts=np.asarray(d["acc_counts"], np.int16),
            gyr_counts=np.asarray(d["gyr_counts"], np.int16),
            temp_C=np.asarray(d["temp_C"], float), t_mag=np.asarray(d["t_mag"], float),
            mag_counts=np.asarray(d["mag_counts"], np.int16),
            acc_lsb_per_g=int(d["acc_lsb_per_g"]), gyr_lsb_per_dps=int(d["gyr_lsb_per_dps"]),
            mag_lsb_per_gauss=int(d["mag_lsb_per_gauss"]), entry=e)


def sunsided_conditioning(hard_iron: bool = True) -> Conditioning:
    """:data:`~thesis_lib.data.conditioning.SUNSIDED`, optionally with the magnetometer's hard-iron offset
    fitted (sphere fit, :func:`~thesis_lib.data.conditioning.fit_hard_iron`) to the three rotation files
    (about 0.8, -136.7, 25.3 counts)."""
    if not hard_iron:
        return SUNSIDED
    from dataclasses import replace
    mag = np.vstack([load_sunsided(n).mag_counts for n in ("rotate_x", "rotate_y", "rotate_z")])
    centre, _ = fit_hard_iron(mag)
    return replace(SUNSIDED, name="sunsided_hard_iron", mag_offset=tuple(float(v) for v in centre),
                   note=SUNSIDED.note + " Hard-iron offset fitted to the three rotation files.")


def attitude_errors(estimate: np.ndarray, truth: np.ndarray, mask: np.ndarray | None = None
                    ) -> dict[str, float]:
    """RMS and median absolute errors (deg) of roll/pitch/yaw, angles wrapped, NaN rows skipped."""
    est, tru = np.asarray(estimate, float), np.asarray(truth, float)
    ok = np.isfinite(est).all(1) & np.isfinite(tru).all(1)
    if mask is not None:
        ok &= np.asarray(mask, bool)
    err = np.degrees(wrap_angle(est[ok] - tru[ok]))
    out: dict[str, float] = {"n": int(ok.sum())}
    for k, name in enumerate(("roll", "pitch", "yaw")):
        out[f"{name}_rms_deg"] = float(np.sqrt(np.mean(err[:, k] ** 2)))
        out[f"{name}_median_abs_deg"] = float(np.median(np.abs(err[:, k])))
    return out
