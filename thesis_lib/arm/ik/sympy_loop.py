"""Appendix B as it ran: symbolic model, ``subs`` inside the IK loop (thesis §5.1, App. B).

The MATLAB program builds ``T_final`` (Eq 4.1) with ``syms``, extracts α, β (Eq 2.7 with
Appendix B's ``sqrt(R32² + R33²)``), takes ``Jf = jacobian(f_rot, [th1 th2 th3])`` once, and
then, at *every* iteration, evaluates ``double(subs(...))`` on six expressions: the base z
axis and the origins of frames 1–3 (for the live plot), the pointing ``f_rot`` and the
Jacobian ``Jf``. Symbolic substitution costs milliseconds to tenths of a second per
expression, which is why a solve took up to more than a second (§5.1.3, Figure 25) and the
prototype could not track in real time (§5.4, §6).

This module does the same with sympy: :func:`thesis_symbolic_model` builds the expressions
(cached; ~0.3 s), :func:`solve_thesis_sympy` runs the loop of
:func:`thesis_lib.arm.ik.appendix_b_loop` (the one :func:`thesis_lib.arm.ik.solve_thesis` runs) with
``Expr.subs`` and ``float`` as the evaluator; its iterates equal the float solver's to
rounding (tested). :func:`substitution_costs` compares ``subs`` with ``xreplace`` and floats.

MATLAB ran ``simplify`` on the products; sympy's ``simplify``/``trigsimp`` of the full 4×4
takes ~10 s, so only ``A2·A3`` is simplified (to ``cos(θ2+θ3)`` …), which gives the same
functions. Because the pointing then depends on ``th2 + th3`` only, the two Jacobian columns
are the same expression and evaluate to bitwise-equal floats, so ``det(JᵀJ)`` is exactly 0
and the guard fires, as in MATLAB.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from typing import Literal

import numpy as np

from thesis_lib.arm.kinematics import Arm, Vec3, as_vec3
from thesis_lib.arm.ik.common import as_target, resolve_limits
from thesis_lib.arm.ik.thesis import ETA, THESIS_DELTA, ZETA, appendix_b_loop

__all__ = ["SymbolicModel", "thesis_symbolic_model", "solve_thesis_sympy", "clear_sympy_cache",
           "substitution_costs"]


def clear_sympy_cache() -> None:
    """Empty sympy's memo cache (not the model), so a timed run starts as a fresh loop would.

    sympy caches the results of building expressions (``sin(0.3)`` …); repeating a solve with
    the very same values is then ~3x faster than a loop that meets new values, as Case II
    does. Timings that repeat identical solves call this before each repeat.
    """
    from sympy.core.cache import clear_cache

    clear_cache()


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
    """MATLAB's ``double(subs(M, syms, values))``: substitute, then convert to float.

    Entries that do not evaluate to a real number (``zoo`` where the pointing is undefined)
    become NaN, as MATLAB's ``double`` gives NaN/Inf; the IK loop reports them.
    """
    S = M.subs(values)

    def num(e) -> float:
        try:
            return float(e)
        except TypeError:
            return float("nan")

    return np.array([[num(S[i, j]) for j in range(S.shape[1])] for i in range(S.shape[0])])


def solve_thesis_sympy(arm: Arm, target, base: Vec3 = (0.0, 0.0, 0.0),
                       theta0: Vec3 = (0.0, 0.0, 0.0), eta: float = ETA, zeta: float = ZETA, *,
                       max_iter: int = 500, guard: Literal["exact", "always", "pinv"] = "exact",
                       delta: float = THESIS_DELTA, positions: bool = True, record: bool = False):
    """Appendix B's IK loop with symbolic substitution at every iteration.

    Same loop (:func:`thesis_lib.arm.ik.appendix_b_loop`), arguments and result as
    :func:`thesis_lib.arm.ik.solve_thesis`; the pointing and the Jacobian come from ``subs`` on
    the sympy expressions of :func:`thesis_symbolic_model`. With ``positions=True`` (default,
    as Appendix B) the four plot expressions ``f_J0 … f_J3`` are substituted too at each
    evaluation of the pointing, as the MATLAB did for its live plot — part of why it was slow.

    Parameters
    ----------
    arm : Arm
        Link lengths (substituted for ``l1 l2 l3``) and joint limits (checked on the result).
    target : (float, float)
        ``G = (yaw_d, pitch_d)``, rad.
    base : (float, float, float)
        Base attitude (roll, pitch, yaw), rad — substituted for ``g``, ``b``, ``a``.
    theta0, eta, zeta, max_iter, guard, delta, record
        As :func:`thesis_lib.arm.ik.solve_thesis`.
    positions : bool
        Also substitute the four plot expressions at every evaluation (Appendix B does).

    Returns
    -------
    thesis_lib.arm.ik.IKResult
    """
    G = as_target(target, "solve_thesis_sympy")
    roll_b, pitch_b, yaw_b = as_vec3(base, "base (roll, pitch, yaw)")
    model = thesis_symbolic_model()
    l1, l2, l3, th1, th2, th3, g, b, a = model.symbols

    def values(th) -> dict:
        # subs(..., [l1 l2 l3 th1 th2 th3 g b a], [L1 L2 L3 Theta' angx angy angz])
        return {l1: arm.L1, l2: arm.L2, l3: arm.L3, th1: float(th[0]), th2: float(th[1]),
                th3: float(th[2]), g: roll_b, b: pitch_b, a: yaw_b}

    def point(th) -> tuple[float, float]:
        v = values(th)
        if positions:
            for fj in model.f_J:
                _double(fj, v)
        P = _double(model.f_rot, v)
        return float(P[0, 0]), float(P[1, 0])

    def jac(th) -> np.ndarray:
        return _double(model.Jf, values(th))

    return appendix_b_loop(point, jac, G, theta0, eta, zeta, max_iter=max_iter, guard=guard,
                           delta=delta, record=record, limits=resolve_limits(arm, None),
                           method="thesis_sympy", who="solve_thesis_sympy")


def substitution_costs(arm: Arm, theta: Vec3, base: Vec3, *, repeats: int = 3) -> dict:
    """Wall-clock cost of one evaluation of ``f_rot`` and ``Jf`` by three routes, and their values.

    * ``"subs"`` — ``Expr.subs(dict)``, what :func:`solve_thesis_sympy` does: sympy substitutes
      the nine symbols one after the other and re-evaluates the partly substituted expression
      (``atan2``, ``sqrt`` … with symbolic arguments) after each;
    * ``"xreplace"`` — one simultaneous rewrite of the tree with all nine numbers, evaluated
      once (closer to what a vector ``subs`` call means in MATLAB, whose cost we cannot
      measure here);
    * ``"float"`` — :meth:`Arm.pointing` and :meth:`Arm.pointing_jacobian`.

    sympy's memo cache is emptied before each sympy repeat.

    Returns
    -------
    dict
        ``{route: {"seconds": median over repeats, "x_e": (2,), "J": (2, 3)}}``.
    """
    import statistics
    import time

    model = thesis_symbolic_model()
    l1, l2, l3, th1, th2, th3, g, b, a = model.symbols
    t = as_vec3(theta, "theta")
    gb = as_vec3(base, "base (roll, pitch, yaw)")
    v = {l1: arm.L1, l2: arm.L2, l3: arm.L3, th1: t[0], th2: t[1], th3: t[2],
         g: gb[0], b: gb[1], a: gb[2]}

    def via_subs():
        return _double(model.f_rot, v)[:, 0], _double(model.Jf, v)

    def via_xreplace():
        conv = lambda M: np.array(M.xreplace(v).tolist(), dtype=float)   # noqa: E731
        return conv(model.f_rot)[:, 0], conv(model.Jf)

    def via_float():
        return np.array(arm.pointing(t, gb)), arm.pointing_jacobian(t, gb)

    out = {}
    for name, fn in (("subs", via_subs), ("xreplace", via_xreplace), ("float", via_float)):
        secs = []
        for _ in range(int(repeats)):
            if name != "float":
                clear_sympy_cache()
            t0 = time.perf_counter()
            x_e, J = fn()
            secs.append(time.perf_counter() - t0)
        out[name] = {"seconds": statistics.median(secs), "x_e": x_e, "J": J}
    return out
