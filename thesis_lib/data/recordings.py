"""The one recording format of the package for GY-87 (MPU6050 + HMC5883L) raw counts.

The firmware streams it over serial, the prototype driver records it, the synthetic
generator and the converters of third-party data write it, and the notebooks read it.

Format ``gy87-csv 1``
---------------------
A plain ASCII text file (or serial stream), ``\\n`` line ends (a trailing ``\\r`` is accepted
and stripped, so Arduino ``Serial.println`` output parses as is)::

    # format: gy87-csv 1
    # source: thesis_lib.data.synthetic seed=2016 motion=steps
    # device: GY-87 (MPU6050 + HMC5883L)
    # synthetic: yes
    # sample_rate_hz: 100
    # conditioning: sketch
    # acc_range: +-2 g
    t_us,ax,ay,az,gx,gy,gz,mx,my,mz,mag_new
    0,200,200,15800,0,0,0,-36,302,46,1
    10000,203,195,15795,-3,2,1,-36,302,46,0

1. **Header**: lines ``# key: value`` (a ``#``, one space, a key of ``[a-z0-9_]+``, a colon, one
   space, a value that is any printable ASCII up to the end of the line; the value may be
   empty). Keys are unique. Order is kept. Required keys:

   - ``format`` -- exactly ``gy87-csv 1``
   - ``source`` -- who/what produced the data (firmware name + version, script + seed, ...)
   - ``device`` -- the hardware, e.g. ``GY-87 (MPU6050 + HMC5883L)``
   - ``synthetic`` -- ``yes`` or ``no``
   - ``sample_rate_hz`` -- nominal IMU sample rate (a number; the real times are in ``t_us``)
   - ``conditioning`` -- the constants of Eq 5.1 to apply to the counts: a name of
     :data:`thesis_lib.data.conditioning.CONDITIONINGS` (``sketch``, ``table5``, ``sunsided``,
     ``mpu6050_datasheet``) or the one-line JSON of a :class:`thesis_lib.data.conditioning.Conditioning`.

   Recommended keys (free text): ``acc_range``, ``gyr_range``, ``mag_range``, ``mag_rate_hz``,
   ``units`` and, for third-party data, ``license``, ``citation``, ``source_url``. Any other
   key is kept verbatim.
2. **Column line**, exactly ``t_us,ax,ay,az,gx,gy,gz,mx,my,mz,mag_new``.
3. **Data rows**, one per IMU sample, exactly 11 comma-separated decimal integers, no spaces,
   no quotes, no trailing comma; regular expression per field ``-?[0-9]+``:

   - ``t_us``: time in microseconds since an arbitrary start, ``0 <= t_us < 2**63``,
     non-decreasing from row to row (equal stamps allowed, going backwards is an error).
     Firmware using ``micros()`` must unwrap its 32-bit overflow (every 71.6 min) itself.
   - ``ax ay az gx gy gz mx my mz``: the raw int16 register values, ``-32768..32767``,
     magnetometer in the order X, Y, Z (not the HMC5883L's register order X, Z, Y).
   - ``mag_new``: ``1`` if ``mx my mz`` is a fresh magnetometer sample taken since the previous
     row, ``0`` if it repeats the last one (the HMC5883L runs at 15/75 Hz, slower than the IMU).
     Until the first fresh sample ``mx my mz`` are ``0`` with ``mag_new = 0``; use
     :attr:`Recording.mag_valid` (true from the first fresh sample on).

   An Arduino prints a row with ``Serial.print(t); Serial.print(','); Serial.print(ax); ...
   Serial.println(mag_new);`` -- nothing else on the line. Blank lines after the last row are
   ignored; a blank line or a comment between rows is an error.

Writers: :func:`write_recording` (a whole :class:`Recording`) and :class:`RecordingWriter` (row
by row, flushed, for live recording). Readers: :func:`load_recording` (a file),
:func:`parse_lines` (any iterable of lines, e.g. a serial port) and :func:`parse_row` (one row).

Loading rejects a malformed file with :class:`RecordingError` (a ``ValueError``) whose message
starts with ``<file>, line <n>, column <k>:`` -- missing or extra columns, a non-integer or NaN
field, a value out of int16 (or ``mag_new`` not 0/1, ``t_us`` negative), time going backwards,
a missing/unknown/duplicate header key or a bad column line. A good file loses nothing:
``write_recording(load_recording(p))`` reproduces ``p`` byte for byte when ``p`` was written by
:func:`write_recording`, and the metadata dict keeps every key and its order.

Firmware: `format.cpp` (stream rows)
"""
from __future__ import annotations

import math
import os
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Iterable, Iterator, Sequence

import numpy as np

from thesis_lib.data.conditioning import Conditioning, condition, get_conditioning

__all__ = ["FORMAT", "COLUMNS", "REQUIRED_KEYS", "Recording", "RecordingError",
           "write_recording", "load_recording", "parse_lines", "parse_row", "format_row",
           "format_header", "RecordingWriter"]

FORMAT = "gy87-csv 1"
"""Value of the ``format`` header key."""
COLUMNS = ("t_us", "ax", "ay", "az", "gx", "gy", "gz", "mx", "my", "mz", "mag_new")
"""The column line, in order."""
REQUIRED_KEYS = ("format", "source", "device", "synthetic", "sample_rate_hz", "conditioning")
"""Header keys every recording must have."""

_HEADER_RE = re.compile(r"^# ([a-z0-9_]+): ?(.*)$")
_INT_RE = re.compile(r"^-?[0-9]+$")
_I16 = (-32768, 32767)


class RecordingError(ValueError):
    """A malformed recording; ``path``, ``line`` (1-based) and ``column`` (1-based field index,
    or character position for header lines) say where."""

    def __init__(self, path: str, line: int, column: int, message: str):
        self.path = str(path)
        self.line = int(line)
        self.column = int(column)
        self.reason = message
        super().__init__(f"{self.path}, line {self.line}, column {self.column}: {message}")


@dataclass(eq=False)
class Recording:
    """A GY-87 recording: metadata and raw counts.

    Attributes
    ----------
    metadata : dict[str, str]
        Header keys and values in file order (``format`` included).
    t_us : ndarray (N,) int64
        Timestamps in microseconds.
    acc, gyr, mag : ndarray (N, 3) int16
        Raw counts (magnetometer X, Y, Z).
    mag_new : ndarray (N,) bool
        True where ``mag`` is a fresh magnetometer sample.
    """

    metadata: dict[str, str]
    t_us: np.ndarray
    acc: np.ndarray
    gyr: np.ndarray
    mag: np.ndarray
    mag_new: np.ndarray
    source_path: str | None = field(default=None, compare=False)

    def __post_init__(self) -> None:
        self.t_us = np.asarray(self.t_us, dtype=np.int64).reshape(-1)
        n = self.t_us.shape[0]
        for name in ("acc", "gyr", "mag"):
            arr = np.asarray(getattr(self, name))
            if arr.shape != (n, 3):
                raise ValueError(f"Recording.{name} must have shape ({n}, 3), got {arr.shape}")
            if arr.dtype != np.int16:
                if not np.all(np.isfinite(arr)) or np.any(arr != np.rint(arr)) \
                        or arr.min(initial=0) < _I16[0] or arr.max(initial=0) > _I16[1]:
                    raise ValueError(f"Recording.{name} must hold int16 counts")
                arr = arr.astype(np.int16)
            setattr(self, name, arr)
        mn = np.asarray(self.mag_new).reshape(-1)
        if mn.shape != (n,):
            raise ValueError(f"Recording.mag_new must have shape ({n},), got {mn.shape}")
        self.mag_new = mn.astype(bool)
        self.metadata = dict(self.metadata)

    def __eq__(self, other: object) -> bool:
        """Equal metadata (keys, order, values) and identical arrays."""
        if not isinstance(other, Recording):
            return NotImplemented
        return (list(self.metadata.items()) == list(other.metadata.items())
                and all(np.array_equal(getattr(self, k), getattr(other, k))
                        for k in ("t_us", "acc", "gyr", "mag", "mag_new")))

    # convenience views ---------------------------------------------------------------
    @property
    def t(self) -> np.ndarray:
        """Time in seconds from the first row (float)."""
        if self.t_us.size == 0:
            return np.zeros(0)
        return (self.t_us - self.t_us[0]) / 1e6

    @property
    def n(self) -> int:
        """Number of rows."""
        return int(self.t_us.shape[0])

    @property
    def synthetic(self) -> bool:
        """True when the header says ``synthetic: yes``."""
        return self.metadata.get("synthetic", "").strip().lower() == "yes"

    @property
    def mag_valid(self) -> np.ndarray:
        """True from the first fresh magnetometer sample on."""
        return np.cumsum(self.mag_new) > 0

    @property
    def conditioning(self) -> Conditioning:
        """The :class:`~thesis_lib.data.conditioning.Conditioning` named in the header."""
        return get_conditioning(self.metadata["conditioning"])

    def conditioned(self, c: Conditioning | str | None = None
                    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Eq 5.1 on all counts with ``c`` (default: the header's); ``(acc, gyr, mag)``."""
        return condition(self.acc, self.gyr, self.mag,
                         self.conditioning if c is None else get_conditioning(c))

    def mag_samples(self) -> tuple[np.ndarray, np.ndarray]:
        """Only the fresh magnetometer samples: ``(t_us, mag)``."""
        return self.t_us[self.mag_new], self.mag[self.mag_new]


# --------------------------------------------------------------------------- writing

def format_header(metadata: dict[str, str]) -> list[str]:
    """Header lines (without newline) for ``metadata``; checks keys and values."""
    md = dict(metadata)
    if "format" not in md:
        md = {"format": FORMAT, **md}
    missing = [k for k in REQUIRED_KEYS if k not in md]
    if missing:
        raise ValueError(f"recording metadata lacks required keys {missing}")
    if md["format"] != FORMAT:
        raise ValueError(f"metadata format must be {FORMAT!r}, got {md['format']!r}")
    lines = []
    for k, v in md.items():
        v = str(v)
        if not re.fullmatch(r"[a-z0-9_]+", k):
            raise ValueError(f"metadata key {k!r} must match [a-z0-9_]+")
        if not all(32 <= ord(ch) < 127 for ch in v):
            raise ValueError(f"metadata value of {k!r} must be one line of printable ASCII")
        lines.append(f"# {k}: {v}")
    return lines


def format_row(t_us: int, acc: Sequence[int], gyr: Sequence[int], mag: Sequence[int],
               mag_new: bool | int) -> str:
    """One data row, e.g. ``"10000,203,195,15795,-3,2,1,-36,302,46,0"``."""
    vals = [int(t_us), *(int(v) for v in acc), *(int(v) for v in gyr),
            *(int(v) for v in mag), int(bool(mag_new))]
    return ",".join(str(v) for v in vals)


def write_recording(path: str | os.PathLike, rec: Recording) -> Path:
    """Write ``rec`` to ``path`` in format ``gy87-csv 1``; returns the path.

    Raises ``ValueError`` (before touching the file) when the metadata lacks a required key
    or time goes backwards.
    """
    lines = format_header(rec.metadata)
    if rec.n and (np.any(np.diff(rec.t_us) < 0) or rec.t_us[0] < 0):
        bad = int(np.argmax(np.diff(rec.t_us) < 0)) + 1 if rec.t_us[0] >= 0 else 0
        raise ValueError(f"cannot write recording: t_us goes backwards or is negative at row {bad}")
    lines.append(",".join(COLUMNS))
    data = np.column_stack([rec.t_us.astype(np.int64), rec.acc.astype(np.int64),
                            rec.gyr.astype(np.int64), rec.mag.astype(np.int64),
                            rec.mag_new.astype(np.int64)]) if rec.n else np.zeros((0, 11), int)
    body = "\n".join(",".join(map(str, row)) for row in data.tolist())
    text = "\n".join(lines) + "\n" + (body + "\n" if rec.n else "")
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "w", encoding="ascii", newline="\n") as fh:
        fh.write(text)
    return path


class RecordingWriter:
    """Write a recording row by row (a live recorder: nothing is lost if the run stops).

    Usage::

        with RecordingWriter("run.csv", metadata) as w:
            w.write_row(t_us, acc, gyr, mag, mag_new)     # or w.write_line("0,1,...,1")

    The header is written on opening; every row is checked (11 integers, int16 ranges,
    time not going backwards) and flushed.
    """

    def __init__(self, path: str | os.PathLike, metadata: dict[str, str]):
        self.path = Path(path)
        lines = format_header(metadata)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._fh = open(self.path, "w", encoding="ascii", newline="\n")
        self._fh.write("\n".join(lines) + "\n" + ",".join(COLUMNS) + "\n")
        self._fh.flush()
        self._line = len(lines) + 1
        self._prev: int | None = None
        self.rows = 0

    def write_line(self, line: str) -> tuple[int, ...]:
        """Validate one data row in ``gy87-csv 1`` syntax and append it; returns its ints."""
        values = parse_row(line, self._line + 1, str(self.path), self._prev)
        self._fh.write(",".join(map(str, values)) + "\n")
        self._fh.flush()
        self._line += 1
        self._prev = values[0]
        self.rows += 1
        return values

    def write_row(self, t_us: int, acc: Sequence[int], gyr: Sequence[int], mag: Sequence[int],
                  mag_new: bool | int) -> tuple[int, ...]:
        """Append one sample given as numbers."""
        return self.write_line(format_row(t_us, acc, gyr, mag, mag_new))

    def close(self) -> None:
        """Close the file."""
        if not self._fh.closed:
            self._fh.close()

    def __enter__(self) -> "RecordingWriter":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


# --------------------------------------------------------------------------- parsing

def parse_row(line: str, lineno: int, source: str = "<stream>", prev_t_us: int | None = None
              ) -> tuple[int, ...]:
    """Parse one data row into 11 ints, raising :class:`RecordingError` with its location.

    ``prev_t_us`` (the previous row's time) enables the time-going-backwards check; the
    streaming consumers (prototype driver) can call this per serial line.
    """
    line = line.rstrip("\r\n")
    if line.endswith("\r"):
        line = line[:-1]
    fields = line.split(",")
    if len(fields) < len(COLUMNS):
        raise RecordingError(source, lineno, len(fields) + 1,
                             f"missing column(s): expected {len(COLUMNS)} fields "
                             f"({','.join(COLUMNS)}), found {len(fields)}; first missing is "
                             f"'{COLUMNS[len(fields)]}'")
    if len(fields) > len(COLUMNS):
        raise RecordingError(source, lineno, len(COLUMNS) + 1,
                             f"extra column(s): expected {len(COLUMNS)} fields, found "
                             f"{len(fields)}")
    out = []
    for k, (name, text) in enumerate(zip(COLUMNS, fields), start=1):
        if not _INT_RE.match(text):
            low = text.strip().lower()
            if low in ("nan", "+nan", "-nan"):
                raise RecordingError(source, lineno, k, f"'{name}' is NaN; counts must be "
                                     "integers")
            raise RecordingError(source, lineno, k, f"'{name}' is not a decimal integer: "
                                 f"{text!r}")
        digits = text.strip().lstrip("+-").lstrip("0")
        if len(digits) > 20:        # beyond int64 (t_us) and far beyond int16: never parsed
            raise RecordingError(source, lineno, k, f"'{name}' has {len(digits)} digits, too "
                                 f"long for any count (starts {text.strip()[:12]!r}...)")
        v = int(text)
        if name == "t_us":
            if v < 0 or v >= 2 ** 63:
                raise RecordingError(source, lineno, k, f"'t_us' out of range [0, 2**63): {v}")
            if prev_t_us is not None and v < prev_t_us:
                raise RecordingError(source, lineno, k, f"time goes backwards: t_us {v} < "
                                     f"previous {prev_t_us}")
        elif name == "mag_new":
            if v not in (0, 1):
                raise RecordingError(source, lineno, k, f"'mag_new' must be 0 or 1, got {v}")
        elif not _I16[0] <= v <= _I16[1]:
            raise RecordingError(source, lineno, k, f"'{name}' = {v} is out of int16 range "
                                 f"[{_I16[0]}, {_I16[1]}]")
        out.append(v)
    return tuple(out)


def _check_header(metadata: dict[str, str], source: str, lineno: int,
                  header_lines: dict[str, int]) -> None:
    for key in REQUIRED_KEYS:
        if key not in metadata:
            raise RecordingError(source, lineno, 1, f"missing required header key '{key}' "
                                 f"(required: {', '.join(REQUIRED_KEYS)}); the header ends here")
    if metadata["format"] != FORMAT:
        raise RecordingError(source, header_lines["format"], 11,
                             f"unsupported format {metadata['format']!r}, expected {FORMAT!r}")
    if metadata["synthetic"].strip().lower() not in ("yes", "no"):
        raise RecordingError(source, header_lines["synthetic"], 14,
                             f"'synthetic' must be yes or no, got {metadata['synthetic']!r}")
    try:
        rate = float(metadata["sample_rate_hz"])
        if not math.isfinite(rate) or rate <= 0:
            raise ValueError
    except ValueError:
        raise RecordingError(source, header_lines["sample_rate_hz"], 19,
                             f"'sample_rate_hz' must be a positive number, got "
                             f"{metadata['sample_rate_hz']!r}") from None
    try:
        get_conditioning(metadata["conditioning"])
    except (ValueError, TypeError) as exc:
        raise RecordingError(source, header_lines["conditioning"], 17,
                             f"bad 'conditioning': {exc}") from None


def parse_lines(lines: Iterable[str], source: str = "<stream>") -> Recording:
    """Parse a recording from an iterable of lines (a file, a list, serial lines).

    ``source`` names the stream in error messages (the file path for files).
    """
    metadata: dict[str, str] = {}
    header_lines: dict[str, int] = {}
    rows: list[tuple[int, ...]] = []
    state = "header"
    lineno = 0
    prev_t: int | None = None
    blank_at: int | None = None
    for lineno, raw in enumerate(_iter_lines(lines), start=1):
        line = raw.rstrip("\n")
        if line.endswith("\r"):
            line = line[:-1]
        if state == "header":
            if line.startswith("#"):
                m = _HEADER_RE.match(line)
                if not m:
                    raise RecordingError(source, lineno, 1, f"bad header line {line!r}; "
                                         "expected '# key: value' with key in [a-z0-9_]+")
                key, value = m.group(1), m.group(2)
                if key in metadata:
                    raise RecordingError(source, lineno, 3, f"duplicate header key '{key}' "
                                         f"(first on line {header_lines[key]})")
                if not all(32 <= ord(ch) < 127 for ch in value):
                    raise RecordingError(source, lineno, 3 + len(key) + 2,
                                         "header value must be printable ASCII")
                metadata[key] = value
                header_lines[key] = lineno
                continue
            _check_header(metadata, source, lineno, header_lines)
            if line != ",".join(COLUMNS):
                got = line.split(",")
                col = next((i for i, (a, b) in enumerate(zip(got, COLUMNS), 1) if a != b),
                           min(len(got), len(COLUMNS)) + 1)
                raise RecordingError(source, lineno, col, f"bad column line {line!r}; "
                                     f"expected {','.join(COLUMNS)!r}")
            state = "data"
            continue
        if line.strip() == "":
            if blank_at is None:
                blank_at = lineno
            continue
        if blank_at is not None:
            raise RecordingError(source, blank_at, 1, "blank line between data rows")
        if line.startswith("#"):
            raise RecordingError(source, lineno, 1, "comment line after the column line; "
                                 "header lines must all come first")
        row = parse_row(line, lineno, source, prev_t)
        prev_t = row[0]
        rows.append(row)
    if state == "header":
        if not metadata and lineno == 0:
            raise RecordingError(source, 1, 1, "empty recording (no header, no column line)")
        _check_header(metadata, source, lineno + 1, header_lines)
        raise RecordingError(source, lineno + 1, 1, "the column line "
                             f"{','.join(COLUMNS)!r} is missing")
    arr = np.asarray(rows, dtype=np.int64).reshape(-1, len(COLUMNS))
    return Recording(metadata=metadata, t_us=arr[:, 0], acc=arr[:, 1:4].astype(np.int16),
                     gyr=arr[:, 4:7].astype(np.int16), mag=arr[:, 7:10].astype(np.int16),
                     mag_new=arr[:, 10].astype(bool), source_path=None)


def _iter_lines(lines: Iterable[str]) -> Iterator[str]:
    if isinstance(lines, str):
        yield from lines.splitlines()
        return
    for ln in lines:
        if isinstance(ln, bytes):
            try:
                ln = ln.decode("ascii")
            except UnicodeDecodeError:
                ln = ln.decode("ascii", errors="replace")
        yield ln


def load_recording(path: str | os.PathLike) -> Recording:
    """Load a ``gy87-csv 1`` file.

    Parameters
    ----------
    path : str or path-like
        The file.

    Returns
    -------
    Recording
        Every header key (in order) and every row; ``source_path`` is set to ``path``.

    Raises
    ------
    RecordingError
        A ``ValueError`` whose message starts with ``<file>, line <n>, column <k>:`` for any
        malformed content (see the module docstring for the list).
    OSError
        If the file cannot be read.
    """
    path = Path(path)
    with open(path, "r", encoding="ascii", errors="replace", newline="") as fh:
        text = fh.read()
    lines = text.split("\n")
    if lines and lines[-1] == "":
        lines.pop()
    for i, ln in enumerate(lines, start=1):
        bad = next((j for j, ch in enumerate(ln, 1) if ch == "\ufffd"), None)
        if bad is not None:
            raise RecordingError(str(path), i, bad, "non-ASCII byte")
    rec = parse_lines(lines, source=str(path))
    rec.source_path = str(path)
    return rec
