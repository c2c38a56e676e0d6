"""The numbers notebook 01's prose quotes, recomputed by the library (``nbclaims``).

Independent sides: the prose (read from the notebook's markdown) and the library's computation
(``thesis_lib.core.rotations`` through ``classroom.nb01``), with SciPy's ``Rotation`` as the round
trip's reference. Editing either the text or the code so they disagree fails here.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from nbclaims import claim
from thesis_lib import nbsetup
from thesis_lib.core import rotations
from thesis_lib.classroom import nb01

NB = "01_rotations_euler"


@pytest.fixture(scope="module")
def many() -> np.ndarray:
    return nb01.random_rotations(2000, seed=nbsetup.SEED)


def test_round_trip_bound(many: np.ndarray) -> None:
    err_matrix, err_angles = nb01.round_trip_error(many)
    bound = claim(NB, "roundtrip_max_err")
    assert err_matrix < bound and err_angles < 1e-9


def test_printed_pitch_error_statistics(many: np.ndarray) -> None:
    err = np.degrees(nb01.eq27_pitch_errors(many, "eq2.7"))
    assert round(float(np.median(err)), 1) == claim(NB, "eq27_median_err")
    assert round(float(err.max()), 1) == claim(NB, "eq27_max_err")
    assert round(100 * float(np.mean(err > 1))) == claim(NB, "eq27_over1_pct")
    assert np.degrees(nb01.eq27_pitch_errors(many, "appendix_b")).max() < 1e-9


def test_printed_pitch_error_example() -> None:
    # at roll 90°: R31 = −sin β, R33 = 0 → printed β = atan2(−sin β, |sin β|) = ∓45°
    got = math.degrees(nb01.printed_pitch_error(math.radians(60), math.radians(90)))
    assert got == pytest.approx(claim(NB, "err_60_90"), abs=1e-9)
    assert got == pytest.approx(60 - 45, abs=1e-9)


def test_float_gimbal_lock_reads_45_degrees() -> None:
    for beta in (math.pi / 2, -math.pi / 2):
        R = rotations.euler_zyx_to_matrix(roll=-1.1, pitch=beta, yaw=0.4)
        assert R[0, 0] != 0.0                             # rounding: the exact test misses
        thesis_beta = math.degrees(rotations.matrix_to_euler_zyx_thesis(R).pitch)
        assert abs(thesis_beta) == pytest.approx(claim(NB, "lock_float_beta"), abs=1e-9)
        assert rotations.matrix_to_euler_zyx(R).pitch == pytest.approx(beta, abs=1e-12)


def test_singular_cases_as_the_text_says() -> None:
    rows = {(r["R31"], r["method"]): r["matrix_error"] for r in nb01.singular_cases(0.7)}
    assert rows[(-1, "thesis Eq 2.7")] < 1e-12 and rows[(1, "thesis Eq 2.7")] > 0.5
    assert all(v < 1e-12 for (s, m), v in rows.items() if m != "thesis Eq 2.7")
