"""BROAD's error metric (Laidig et al. 2021, Sec. 4), written from the paper's definitions.

The error of an estimate ``q_imu`` against the optical truth ``q_opt`` (both sensor → earth) is
the earth-frame error quaternion ``q_e = q_imu ⊗ q_opt*`` and three angles of it:

* total error: its rotation angle, ``2 acos(|w|)``;
* heading error: the rotation about the earth's vertical, ``2 atan(|z / w|)``;
* inclination error: the rest, ``2 acos(sqrt(w² + z²))``.

Each is reduced to an RMSE (degrees) over the trial's ``movement`` phase; rows where the truth
is NaN (optical dropouts) are skipped.
"""
from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from thesis_lib.estimators.orientation import quat

if TYPE_CHECKING:
    from thesis_lib.data.datasets import BroadTrial

__all__ = ["error_angles", "broad_errors", "rmse_deg"]


def error_angles(q_est: ArrayLike, q_true: ArrayLike) -> dict[str, np.ndarray]:
    """Total, heading and inclination error (rad) per row of ``q_est`` against ``q_true``.

    Parameters
    ----------
    q_est, q_true : array_like (N, 4)
        Unit quaternions ``[w, x, y, z]``, sensor → earth. NaN rows give NaN.

    Returns
    -------
    dict
        ``{"total", "heading", "inclination"}``, each (N,) in rad, in [0, π].
    """
    qe = quat.multiply(quat.normalize(q_est), quat.conjugate(quat.normalize(q_true)))
    w, z = np.abs(qe[..., 0]), np.abs(qe[..., 3])
    total = quat.angle(qe)
    heading = 2.0 * np.arctan2(z, w)
    inclination = 2.0 * np.arccos(np.clip(np.sqrt(w * w + z * z), 0.0, 1.0))
    return {"total": total, "heading": heading, "inclination": inclination}


def rmse_deg(err: np.ndarray, mask: np.ndarray) -> float:
    """RMSE in degrees of ``err`` (rad) over ``mask`` and finite rows."""
    ok = np.asarray(mask, bool) & np.isfinite(err)
    if not ok.any():
        raise ValueError("no finite error rows in the evaluated phase")
    return float(np.degrees(np.sqrt(np.mean(err[ok] ** 2))))


def broad_errors(q: ArrayLike, trial: "BroadTrial | str", *, decimate: int | None = None
                 ) -> dict[str, float]:
    """BROAD's total / heading / inclination RMSE (deg) of an estimate over the movement phase.

    Parameters
    ----------
    q : array_like (M, 4)
        Estimated quaternions ``[w, x, y, z]``, sensor → ENU (magnetic north), one per sample
        of the trial, or one per ``decimate``-th sample (rows ``0, d, 2d, ...``).
    trial : BroadTrial or str
        The trial (or its name / alias, loaded with :func:`thesis_lib.data.datasets.load_broad`).
    decimate : int, optional
        Step ``d`` between the trial rows that ``q`` covers; by default inferred from the
        lengths (``M == ceil(N / d)``).

    Returns
    -------
    dict
        ``{"total", "heading", "inclination"}`` in degrees, plus ``"n"`` (rows evaluated).

    Raises
    ------
    ValueError
        If ``q`` does not have 4 columns or its length fits no decimation of the trial.
    """
    if isinstance(trial, str):
        from thesis_lib.data.datasets import load_broad
        trial = load_broad(trial)
    q = np.asarray(q, dtype=float)
    n = trial.quat.shape[0]
    if q.ndim != 2 or q.shape[1] != 4:
        raise ValueError(f"broad_errors: q must have shape (M, 4), got {q.shape}")
    if decimate is None:
        decimate = max(1, int(round(n / max(q.shape[0], 1))))
        while decimate > 1 and -(-n // decimate) > q.shape[0]:
            decimate += 1
    d = int(decimate)
    if d < 1 or -(-n // d) != q.shape[0]:
        raise ValueError(f"broad_errors: {q.shape[0]} estimates do not cover trial "
                         f"{trial.name} ({n} samples) at a step of {d} (expected {-(-n // d)})")
    truth = trial.quat[::d]
    mask = trial.movement[::d] & np.isfinite(truth).all(axis=1)
    e = error_angles(q, truth)
    out = {k: rmse_deg(v, mask) for k, v in e.items()}
    out["n"] = int(mask.sum())
    return out
