"""gy87-csv 1: exact round trips and one test per kind of malformed input (file/line/column)."""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from thesis_lib.data.recordings import COLUMNS, FORMAT, Recording, RecordingError, RecordingWriter, format_row, load_recording, parse_lines, parse_row, write_recording

HEADER = """# format: gy87-csv 1
# source: test
# device: GY-87 (MPU6050 + HMC5883L)
# synthetic: yes
# sample_rate_hz: 100
# conditioning: sketch
t_us,ax,ay,az,gx,gy,gz,mx,my,mz,mag_new
"""
N_HEADER = HEADER.count("\n")  # data rows start on line N_HEADER + 1
GOOD = "0,200,200,15800,0,0,0,-36,302,46,1\n10000,203,195,15795,-3,2,1,-36,302,46,0\n"


def _write(tmp_path, text, name="rec.csv"):
    p = tmp_path / name
    p.write_text(text, encoding="ascii")
    return p


def _error(tmp_path, text):
    p = _write(tmp_path, text)
    with pytest.raises(RecordingError) as exc:
        load_recording(p)
    return p, exc.value


def _assert_where(err, path, line, column):
    msg = str(err)
    assert str(path) in msg and f"line {line}" in msg and f"column {column}" in msg, msg
    assert (err.path, err.line, err.column) == (str(path), line, column)
    assert isinstance(err, ValueError)


def test_good_file_loads(tmp_path):
    rec = load_recording(_write(tmp_path, HEADER + GOOD))
    assert rec.n == 2 and rec.synthetic
    assert rec.t_us.tolist() == [0, 10000] and rec.t.tolist() == [0.0, 0.01]
    assert rec.acc.dtype == np.int16 and rec.acc[1].tolist() == [203, 195, 15795]
    assert rec.mag[0].tolist() == [-36, 302, 46] and rec.mag_new.tolist() == [True, False]
    assert list(rec.metadata) == ["format", "source", "device", "synthetic", "sample_rate_hz",
                                  "conditioning"]
    acc, gyr, mag = rec.conditioned()
    assert acc[0] == pytest.approx([0.0, 0.0, 1.0]) and mag[0] == pytest.approx([1, 0, 1])


def test_round_trip_bytes_and_arrays(tmp_path):
    text = HEADER.replace("# conditioning: sketch\n",
                          "# conditioning: sketch\n# license: CC BY 4.0\n# empty: \n") + GOOD
    p = _write(tmp_path, text)
    rec = load_recording(p)
    q = write_recording(tmp_path / "again.csv", rec)
    assert q.read_bytes() == p.read_bytes()
    back = load_recording(q)
    assert back.metadata == rec.metadata and back.metadata["empty"] == ""
    for name in ("t_us", "acc", "gyr", "mag", "mag_new"):
        assert np.array_equal(getattr(back, name), getattr(rec, name))


@settings(max_examples=25, deadline=None)
@given(st.lists(st.tuples(st.integers(0, 10**6), *[st.integers(-32768, 32767)] * 9,
                          st.booleans()), min_size=0, max_size=30))
def test_round_trip_property(tmp_path_factory, rows):
    t = np.cumsum([r[0] for r in rows]).astype(np.int64) if rows else np.zeros(0, np.int64)
    arr = np.array([r[1:10] for r in rows], dtype=np.int16).reshape(-1, 9)
    rec = Recording(metadata={"format": FORMAT, "source": "hypothesis", "device": "x",
                              "synthetic": "yes", "sample_rate_hz": "50",
                              "conditioning": "sketch"},
                    t_us=t, acc=arr[:, :3], gyr=arr[:, 3:6], mag=arr[:, 6:9],
                    mag_new=np.array([r[10] for r in rows], bool))
    p = write_recording(tmp_path_factory.mktemp("rt") / "r.csv", rec)
    back = load_recording(p)
    assert back == rec


def test_parse_lines_serial_style():
    lines = (HEADER + GOOD).replace("\n", "\r\n").splitlines(keepends=True)
    rec = parse_lines([ln.encode("ascii") for ln in lines], source="COM3")
    assert rec.n == 2 and rec.mag_new.tolist() == [True, False]
    assert format_row(rec.t_us[1], rec.acc[1], rec.gyr[1], rec.mag[1], rec.mag_new[1]) == \
        GOOD.splitlines()[1]
    assert parse_row("5,1,2,3,4,5,6,7,8,9,0\r\n", 1) == (5, 1, 2, 3, 4, 5, 6, 7, 8, 9, 0)


def test_trailing_blank_lines_ok(tmp_path):
    assert load_recording(_write(tmp_path, HEADER + GOOD + "\n\n")).n == 2


def test_missing_column(tmp_path):
    p, e = _error(tmp_path, HEADER + GOOD + "20000,1,2,3,4,5,6,7,8,9\n")
    _assert_where(e, p, N_HEADER + 3, 11)
    assert "missing" in str(e) and "mag_new" in str(e)


def test_extra_column(tmp_path):
    p, e = _error(tmp_path, HEADER + "0,1,2,3,4,5,6,7,8,9,1,7\n")
    _assert_where(e, p, N_HEADER + 1, 12)
    assert "extra" in str(e)


def test_non_numeric(tmp_path):
    p, e = _error(tmp_path, HEADER + GOOD + "20000,1,2,3,4,5,6,7,8.5,9,1\n")
    _assert_where(e, p, N_HEADER + 3, 9)
    assert "'my'" in str(e) and "not a decimal integer" in str(e)


def test_nan(tmp_path):
    p, e = _error(tmp_path, HEADER + "0,1,2,NaN,4,5,6,7,8,9,1\n")
    _assert_where(e, p, N_HEADER + 1, 4)
    assert "NaN" in str(e)


def test_out_of_int16(tmp_path):
    p, e = _error(tmp_path, HEADER + "0,1,2,3,4,5,-32769,7,8,9,1\n")
    _assert_where(e, p, N_HEADER + 1, 7)
    assert "int16" in str(e)


@pytest.mark.parametrize("col", [1, 5])
def test_absurdly_long_number_names_file_line_column(tmp_path, col):
    """Issue 18: a 5000-digit count gave Python's bare int-limit error, without a place."""
    fields = "20000,1,2,3,4,5,6,7,8,9,1".split(",")
    fields[col - 1] = "9" * 5000
    p, e = _error(tmp_path, HEADER + GOOD + ",".join(fields) + "\n")
    _assert_where(e, p, N_HEADER + 3, col)
    assert "5000 digits" in str(e) and len(str(e)) < 400


def test_mag_new_not_flag(tmp_path):
    p, e = _error(tmp_path, HEADER + "0,1,2,3,4,5,6,7,8,9,2\n")
    _assert_where(e, p, N_HEADER + 1, 11)


def test_negative_time(tmp_path):
    p, e = _error(tmp_path, HEADER + "-1,1,2,3,4,5,6,7,8,9,1\n")
    _assert_where(e, p, N_HEADER + 1, 1)


def test_time_backwards(tmp_path):
    p, e = _error(tmp_path, HEADER + GOOD + "9999,1,2,3,4,5,6,7,8,9,0\n")
    _assert_where(e, p, N_HEADER + 3, 1)
    assert "backwards" in str(e)


def test_equal_times_allowed(tmp_path):
    assert load_recording(_write(tmp_path, HEADER + GOOD + "10000,1,2,3,4,5,6,7,8,9,0\n")).n == 3


def test_missing_header_key(tmp_path):
    p, e = _error(tmp_path, HEADER.replace("# sample_rate_hz: 100\n", "") + GOOD)
    _assert_where(e, p, N_HEADER - 1, 1)
    assert "sample_rate_hz" in str(e)


def test_duplicate_header_key(tmp_path):
    p, e = _error(tmp_path, "# source: again\n" + HEADER + GOOD)
    _assert_where(e, p, 3, 3)
    assert "duplicate" in str(e)


def test_bad_header_line(tmp_path):
    p, e = _error(tmp_path, HEADER.replace("# device:", "#device:") + GOOD)
    _assert_where(e, p, 3, 1)


def test_wrong_format_version(tmp_path):
    p, e = _error(tmp_path, HEADER.replace("gy87-csv 1", "gy87-csv 2") + GOOD)
    _assert_where(e, p, 1, 11)


def test_bad_values_of_required_keys(tmp_path):
    p, e = _error(tmp_path, HEADER.replace("synthetic: yes", "synthetic: maybe") + GOOD)
    _assert_where(e, p, 4, 14)
    p, e = _error(tmp_path, HEADER.replace("sample_rate_hz: 100", "sample_rate_hz: fast") + GOOD)
    _assert_where(e, p, 5, 19)
    p, e = _error(tmp_path, HEADER.replace("conditioning: sketch", "conditioning: nope") + GOOD)
    _assert_where(e, p, 6, 17)


def test_bad_column_line(tmp_path):
    p, e = _error(tmp_path, HEADER.replace("gx,gy,gz", "gx,gz,gy") + GOOD)
    _assert_where(e, p, N_HEADER, 6)


def test_missing_column_line(tmp_path):
    p, e = _error(tmp_path, HEADER.replace(",".join(COLUMNS) + "\n", ""))
    _assert_where(e, p, N_HEADER, 1)


def test_blank_line_between_rows(tmp_path):
    p, e = _error(tmp_path, HEADER + "0,1,2,3,4,5,6,7,8,9,1\n\n5,1,2,3,4,5,6,7,8,9,1\n")
    _assert_where(e, p, N_HEADER + 2, 1)


def test_comment_after_header(tmp_path):
    p, e = _error(tmp_path, HEADER + "# late: 1\n" + GOOD)
    _assert_where(e, p, N_HEADER + 1, 1)


def test_non_ascii(tmp_path):
    p = tmp_path / "u.csv"
    p.write_bytes((HEADER + GOOD).replace("test", "t\u00e9st").encode("utf-8"))
    with pytest.raises(RecordingError) as e:
        load_recording(p)
    _assert_where(e.value, p, 2, 12)


def test_empty_file(tmp_path):
    p, e = _error(tmp_path, "")
    _assert_where(e, p, 1, 1)


def test_writer_rejects_bad_recording(tmp_path):
    base = dict(metadata={"format": FORMAT, "source": "s", "device": "d", "synthetic": "no",
                          "sample_rate_hz": "1", "conditioning": "sketch"},
                acc=np.zeros((2, 3)), gyr=np.zeros((2, 3)), mag=np.zeros((2, 3)),
                mag_new=[0, 0])
    with pytest.raises(ValueError, match="backwards"):
        write_recording(tmp_path / "b.csv", Recording(t_us=[5, 4], **base))
    md = dict(base["metadata"])
    del md["device"]
    with pytest.raises(ValueError, match="device"):
        write_recording(tmp_path / "c.csv", Recording(t_us=[1, 2], **{**base, "metadata": md}))
    with pytest.raises(ValueError, match="int16"):
        Recording(t_us=[1, 2], **{**base, "acc": np.full((2, 3), 40000.0)})
    assert not (tmp_path / "b.csv").exists()


def test_streaming_writer(tmp_path):
    md = {"format": FORMAT, "source": "live", "device": "GY-87", "synthetic": "no",
          "sample_rate_hz": "20", "conditioning": "sketch"}
    p = tmp_path / "live.csv"
    with RecordingWriter(p, md) as w:
        w.write_row(0, [1, 2, 3], [4, 5, 6], [7, 8, 9], True)
        w.write_line("50000,1,2,3,4,5,6,7,8,9,0\r\n")
        partial = load_recording(p)  # readable while recording
        assert partial.n == 2
        with pytest.raises(RecordingError) as e:
            w.write_line("40000,1,2,3,4,5,6,7,8,9,0")
        _assert_where(e.value, p, N_HEADER + 3, 1)
        with pytest.raises(RecordingError):
            w.write_row(60000, [1, 2, 40000], [0, 0, 0], [0, 0, 0], 0)
    rec = load_recording(p)
    assert rec.n == 2 == w.rows and rec.metadata == md
    assert rec.t_us.tolist() == [0, 50000] and rec.mag_new.tolist() == [True, False]
