// arm.js - the RRR pointing arm for drawing and for the page's host mode: a port of
// thesis_lib.arm.kinematics (DH model of Table 1, Appendix B link lengths, Eq 2.6, 2.9, 2.10, 4.1)
// and of thesis_lib.arm.ik.solve_closed_form (the pointing solved exactly, split theta2 = theta3).
// Radians inside. Base attitude in the order (roll, pitch, yaw), as the project's public API.
// tests/test_webwidget.py checks this port against the Python library on random vectors.

export const L1 = 3.567, L2 = 10.99, L3 = 4.5; // cm
export const LIMIT = Math.PI / 2;

/** Row-major R_zyx = Rz(yaw) Ry(pitch) Rx(roll) (Eq 2.6). */
export function zyx(roll, pitch, yaw) {
  const ca = Math.cos(yaw), sa = Math.sin(yaw), cb = Math.cos(pitch), sb = Math.sin(pitch);
  const cg = Math.cos(roll), sg = Math.sin(roll);
  return [ca * cb, ca * sb * sg - sa * cg, ca * sb * cg + sa * sg,
    sa * cb, sa * sb * sg + ca * cg, sa * sb * cg - ca * sg,
    -sb, cb * sg, cb * cg];
}

/** 4x4 (row-major arrays) product. */
function mul(A, B) {
  const C = [];
  for (let i = 0; i < 4; i++) {
    C.push([0, 1, 2, 3].map((j) => A[i][0] * B[0][j] + A[i][1] * B[1][j] + A[i][2] * B[2][j] + A[i][3] * B[3][j]));
  }
  return C;
}

function dh(theta, d, a, alpha) {
  const ct = Math.cos(theta), st = Math.sin(theta), ca = Math.cos(alpha), sa = Math.sin(alpha);
  return [[ct, -st * ca, st * sa, a * ct], [st, ct * ca, -ct * sa, a * st], [0, sa, ca, d], [0, 0, 0, 1]];
}

/** Frames [T_b, T_b A1, T_b A1 A2, T_final] (Eq 4.1); theta in rad, base (roll, pitch, yaw). */
export function frames(theta, base = [0, 0, 0]) {
  const R = zyx(base[0], base[1], base[2]);
  let T = [[R[0], R[1], R[2], 0], [R[3], R[4], R[5], 0], [R[6], R[7], R[8], 0], [0, 0, 0, 1]];
  const out = [T];
  const table = [[L1, 0, Math.PI / 2], [0, L2, 0], [0, L3, 0]];
  for (let i = 0; i < 3; i++) {
    T = mul(T, dh(theta[i], table[i][0], table[i][1], table[i][2]));
    out.push(T);
  }
  return out;
}

/** Pointing (yaw_e, pitch_e) of the end-effector x axis (Eq 2.7 on T_final). */
export function pointing(theta, base = [0, 0, 0]) {
  const R = zyx(base[0], base[1], base[2]);
  const c1 = Math.cos(theta[0]), s1 = Math.sin(theta[0]);
  const t23 = theta[1] + theta[2], c23 = Math.cos(t23), s23 = Math.sin(t23);
  const ux = c23 * c1, uy = c23 * s1;
  const dx = R[0] * ux + R[1] * uy + R[2] * s23;
  const dy = R[3] * ux + R[4] * uy + R[5] * s23;
  const dz = R[6] * ux + R[7] * uy + R[8] * s23;
  return [Math.atan2(dy, dx), Math.atan2(-dz, Math.hypot(dx, dy))];
}

function split(t23) {
  const a = Math.max(-LIMIT, t23 - LIMIT), b = Math.min(LIMIT, t23 + LIMIT);
  if (a > b + 1e-12) return null;
  const t2 = Math.min(Math.max(0.5 * t23, a), b);
  return [t2, Math.min(Math.max(t23 - t2, -LIMIT), LIMIT)];
}

/**
 * Joint angles (rad) pointing the arm at target (yaw_d, pitch_d) on a base (roll, pitch, yaw):
 * thesis_lib.arm.ik.solve_closed_form with the +-90 deg limits; theta0 prefers the nearest solution.
 * Returns null when no solution lies inside the limits.
 */
export function solveClosedForm(target, base = [0, 0, 0], theta0 = null) {
  const [yd, pd] = target;
  const R = zyx(base[0], base[1], base[2]);
  const cp = Math.cos(pd);
  const dx = Math.cos(yd) * cp, dy = Math.sin(yd) * cp, dz = -Math.sin(pd);
  const ux = R[0] * dx + R[3] * dy + R[6] * dz;
  const uy = R[1] * dx + R[4] * dy + R[7] * dz;
  const uz = R[2] * dx + R[5] * dy + R[8] * dz;
  const h = Math.hypot(ux, uy);
  let branches;
  if (h < 1e-12) {
    const t0 = theta0 ? theta0[0] : 0;
    branches = [[Math.min(Math.max(t0, -LIMIT), LIMIT), Math.sign(uz || 1) * Math.PI / 2]];
  } else {
    branches = [[Math.atan2(uy, ux), Math.atan2(uz, h)], [Math.atan2(-uy, -ux), Math.atan2(uz, -h)]];
  }
  let best = null, bestCost = Infinity;
  for (const [b1, b23] of branches) {
    const sp = split(b23);
    if (!sp) continue;
    for (const c1 of [b1, b1 - 2 * Math.PI, b1 + 2 * Math.PI]) {
      if (!(c1 >= -LIMIT - 1e-12 && c1 <= LIMIT + 1e-12)) continue;
      const cand = [Math.min(Math.max(c1, -LIMIT), LIMIT), sp[0], sp[1]];
      if (!theta0) { best = cand; break; }
      const cost = (cand[0] - theta0[0]) ** 2 + (cand[1] - theta0[1]) ** 2 + (cand[2] - theta0[2]) ** 2;
      if (cost < bestCost) { best = cand; bestCost = cost; }
    }
    if (best && !theta0) break;
  }
  return best;
}

export const deg = (r) => (r * 180) / Math.PI;
export const rad = (d) => (d * Math.PI) / 180;
