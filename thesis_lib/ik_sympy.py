"""Appendix B as it ran: symbolic model, ``subs`` inside the IK loop (thesis §5.1, App. B).

The MATLAB program builds ``T_final`` (Eq 4.1) with ``syms``, extracts α, β (Eq 2.7 with
Appendix B's ``sqrt(R32² + R33²)``), takes ``Jf = jacobian(f_rot, [th1 th2 th3])`` once, and
then, at *every* iteration, evaluates ``double(subs(...))`` on six expressions: the base z
axis and the origins of frames 1–3 (for the live plot), the pointing ``f_rot`` and the
Jacobian ``Jf``. Symbolic substitution costs milliseconds per expression, which is why a
solve took up to more than a second (§5.1.3, Figure 25) and the prototype could not track in
real time (§5.4, §6).

This module does the same with sympy: :func:`thesis_symbolic_model` builds the expressions
(cached; ~0.3 s), :func:`solve_thesis_sympy` runs the loop with ``Expr.subs`` and ``float``.
Its iterates equal those of :func:`thesis_lib.ik.solve_thesis` to rounding (tested).

MATLAB ran ``simplify`` on the products; sympy's ``simplify``/``trigsimp`` of the full 4×4
takes ~10 s, so only ``A2·A3`` is simplified (to ``cos(θ2+θ3)`` …), which gives the same
functions. Because the pointing then depends on ``th2 + th3`` only, the two Jacobian columns
are the same expression and evaluate to bitwise-equal floats, so ``det(JᵀJ)`` is exactly 0
and the guard fires, as in MATLAB.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache
from typing import Literal

import numpy as np

from .kinematics import Arm, as_vec3

__all__ = ["SymbolicModel", "thesis_symbolic_model", "solve_thesis_sympy"]


@dataclass(frozen=True)
class SymbolicModel:
    """The symbolic expressions of Appendix B.

    Attributes
    ----------
    symbols : tuple
        ``(l1, l2, l3, th1, th2, th3, g, b, a)`` — the MATLAB ``syms`` (g = roll γ,
        b = pitch β, a = yaw α of the base).
    f_rot : sympy.Matrix
        2×1 pointing ``[alpha; beta]``.
    Jf : sympy.Matrix
        2×3 ``jacobian(f_rot, [th1 th2 th3])``.
    f_J : tuple of sympy.Matrix
        ``(f_J0, f_J1, f_J2, f_J3)``: base z axis and the origins of frames 1, 2, 3.
    """

    symbols: tuple
    f_rot: object
    Jf: object
    f_J: tuple


@lru_cache(maxsize=1)
def thesis_symbolic_model() -> SymbolicModel:
    """Build (once per process) the symbolic model of Appendix B with sympy."""
    import sympy as sp

    l1, l2, l3, th1, th2, th3, g, b, a = sp.symbols("l1 l2 l3 th1 th2 th3 g b a", real=True)
    cos, sin = sp.cos, sp.sin
    Tf = sp.Matrix([
        [cos(a) * cos(b), cos(a) * sin(b) * sin(g) - sin(a) * cos(g),
         cos(a) * sin(b) * cos(g) + sin(a) * sin(g), 0],
        [sin(a) * cos(b), sin(a) * sin(b) * sin(g) + cos(a) * cos(g),
         sin(a) * sin(b) * cos(g) - cos(a) * sin(g), 0],
        [-sin(b), cos(b) * sin(g), cos(b) * cos(g), 0],
        [0, 0, 0, 1]])
    RRR1 = sp.Matrix([[cos(th1), 0, sin(th1), 0],          # DH joint 0-1 (α = π/2)
                      [sin(th1), 0, -cos(th1), 0],
                      [0, 1, 0, l1],
                      [0, 0, 0, 1]])
    RRR2 = sp.Matrix([[cos(th2), -sin(th2), 0, l2 * cos(th2)],
                      [sin(th2), cos(th2), 0, l2 * sin(th2)],
                      [0, 0, 1, 0], [0, 0, 0, 1]])
    RRR3 = sp.Matrix([[cos(th3), -sin(th3), 0, l3 * cos(th3)],
                      [sin(th3), cos(th3), 0, l3 * sin(th3)],
                      [0, 0, 1, 0], [0, 0, 0, 1]])
    R23 = (RRR2 * RRR3).applyfunc(sp.trigsimp)
    TH0 = Tf
    TH1 = Tf * RRR1
    TH2 = TH1 * RRR2
    TH3 = TH1 * R23
    R = TH3[:3, :3]
    alpha = sp.atan2(R[1, 0], R[0, 0])
    beta = sp.atan2(-R[2, 0], sp.sqrt(R[2, 1] ** 2 + R[2, 2] ** 2))
    f_rot = sp.Matrix([alpha, beta])
    Jf = f_rot.jacobian([th1, th2, th3])
    f_J = (TH0[:3, 2], TH1[:3, 3], TH2[:3, 3], TH3[:3, 3])
    return SymbolicModel(symbols=(l1, l2, l3, th1, th2, th3, g, b, a), f_rot=f_rot, Jf=Jf,
                         f_J=f_J)


def _double(M, values: dict) -> np.ndarray:
    """MATLAB's ``double(subs(M, syms, values))``: substitute, then convert to float."""
    S = M.subs(values)
    return np.array([[float(S[i, j]) for j in range(S.shape[1])] for i in range(S.shape[0])])


def solve_thesis_sympy(arm: Arm, target, base=(0.0, 0.0, 0.0), theta0=(0.0, 0.0, 0.0),
                       eta: float = 0.4, zeta: float = 5e-4, *, max_iter: int = 500,
                       guard: Literal["exact", "always"] = "exact", delta: float = 1e-5,
                       positions: bool = True, record: bool = False):
    """Appendix B's IK loop with symbolic substitution at every iteration.

    Same algorithm, arguments and result as :func:`thesis_lib.ik.solve_thesis`; the pointing
    and the Jacobian come from ``subs`` on the sympy expressions of
    :func:`thesis_symbolic_model`. With ``positions=True`` (default, as Appendix B) the four
    plot expressions ``f_J0 … f_J3`` are substituted too at each evaluation, as the MATLAB
    did for its live plot — that is part of why it was slow.

    Returns
    -------
    thesis_lib.ik.IKResult
    """
    from .ik import IKResult, _as_target, _limits, _within

    yd, pd = _as_target(target, "solve_thesis_sympy")
    gb = as_vec3(base, "base (yaw, pitch, roll)")
    t = np.array(as_vec3(theta0, "theta0"), dtype=float)
    lims = _limits(arm, None)
    if guard not in ("exact", "always"):
        raise ValueError(f"guard must be 'exact' or 'always', got {guard!r}")
    model = thesis_symbolic_model()
    l1, l2, l3, th1, th2, th3, g, b, a = model.symbols
    G = np.array([yd, pd])

    def values(th):
        # subs(..., [l1 l2 l3 th1 th2 th3 g b a], [L1 L2 L3 Theta' angx angy angz])
        return {l1: arm.L1, l2: arm.L2, l3: arm.L3, th1: float(th[0]), th2: float(th[1]),
                th3: float(th[2]), g: gb[2], b: gb[1], a: gb[0]}

    def evaluate(th):
        v = values(th)
        if positions:
            for fj in model.f_J:
                _double(fj, v)
        return _double(model.f_rot, v)[:, 0]

    P = evaluate(t)
    hist = [t.copy()] if record else None
    phist = [P.copy()] if record else None
    EQM = float(np.mean((G - P) ** 2))
    it = skipped = 0
    reason = None
    while EQM > zeta:
        if it >= max_iter:
            reason = f"max_iter = {max_iter} updates reached with EQM = {EQM:.3g} > ζ = {zeta:g}"
            break
        GradEQM = -(G - P)
        J = _double(model.Jf, values(t))
        J2 = J.T @ J
        if guard == "always" or np.linalg.det(J2) == 0:
            J2 = J2 + delta * np.eye(3)
        else:
            skipped += 1
        try:
            psJ = np.linalg.inv(J2) @ J.T
        except np.linalg.LinAlgError as exc:
            reason = f"singular matrix in the pseudo-inverse ({exc})"
            break
        t = t - eta * psJ @ GradEQM
        it += 1
        if not np.all(np.isfinite(t)):
            reason = "diverged: θ became non-finite"
            break
        P = evaluate(t)
        if record:
            hist.append(t.copy())
            phist.append(P.copy())
        EQM = float(np.mean((G - P) ** 2))
    e = G - P
    within = bool(np.all(np.isfinite(t))) and _within(t, lims)
    if reason is None and not within:
        reason = "EQM ≤ ζ reached but θ is outside the joint limits (Appendix B does not clip)"
    return IKResult(theta=t, iterations=it, error=math.hypot(e[0], e[1]),
                    converged=reason is None, reason=reason, mse=EQM,
                    e=(float(e[0]), float(e[1])), method=f"thesis_sympy(guard={guard})",
                    within_limits=within, history=np.array(hist) if record else None,
                    pointing_history=np.array(phist) if record else None,
                    guard_skipped=skipped)
