"""Checks that were ``assert`` lines in teaching cells of notebooks 04 and 06, here with
independent references: sympy's own symbol search (Eq 3.5 has no yaw), scipy's rotations
(the tilt/heading round trip of Eq 3.6–3.11), filterpy (the textbook Kalman forms)."""
from __future__ import annotations

import math

import numpy as np
import sympy as sp
from scipy.spatial.transform import Rotation

from thesis_lib.core import symbolic
from thesis_lib.sensors import attitude as sensors
from thesis_lib.studies import kalman_forms


def test_eq3_5_has_no_yaw() -> None:
    expr, _ = symbolic.eq3_5()
    assert not any(e.has(sp.Symbol("alpha", real=True)) for e in expr)


def test_tilt_heading_round_trip_scipy() -> None:
    rng = np.random.default_rng(2016)
    n = 2000
    truth = np.column_stack([rng.uniform(-np.pi, np.pi, n), rng.uniform(-1.4, 1.4, n),
                             rng.uniform(-np.pi, np.pi, n)])
    rot = Rotation.from_euler("ZYX", truth[:, ::-1])
    acc = rot.inv().apply([0, 0, 9.81])
    for delta in np.radians([-60, -38, 0, 38, 60]):
        mag = rot.inv().apply([math.cos(delta), 0, math.sin(delta)])
        err = np.angle(np.exp(1j * (sensors.attitude_from_acc_mag(acc, mag) - truth)))
        assert np.abs(err).max() < 1e-9


def test_textbook_kalman_forms_are_filterpy() -> None:
    agree = kalman_forms.filterpy_agreement()
    assert max(agree[f] for f in kalman_forms.TEXTBOOK_FORMS) < 1e-10
