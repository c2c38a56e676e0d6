// Closed-form inverse kinematics of the pointing (the RRR arm of the thesis, Eq 2.10), on the
// AVR in float32: a mirror of thesis_lib.arm.ik.solve_closed_form, checked against it on shared
// vectors by the host build (firmware/host/hostcheck.cpp `ik`, tests/test_firmware.py).
//
// The x axis of the end effector in the arm frame is u = [C23 C1, C23 S1, S23]; the desired
// world direction d = Rz(yaw_d) Ry(pitch_d) x = [Cy Cp, Sy Cp, -Sp] seen from the base is
// u = R_b^T d (R_b = Rz(yaw) Ry(pitch) Rx(roll), Eq 2.6). Two branches: theta1 = atan2(u_y, u_x),
// theta23 = atan2(u_z, +hypot(u_x, u_y)) (arm facing the target) and theta1 = atan2(-u_y, -u_x),
// theta23 = atan2(u_z, -hypot) (over the top), theta1 also +-2 pi; theta2 = theta3 = theta23 / 2
// (the minimum-norm split, or the nearest split inside the limits). Candidates inside the
// limits are kept; the one nearest theta0 (without theta0: the first) wins. No candidate: the
// direction is unreachable, and the clipped candidate whose pointing is closest (Euler yaw /
// pitch error, as the library) is returned with IK_UNREACHABLE. Pure code (no Arduino headers).
#ifndef BASECOMP_IK_CLOSED_H
#define BASECOMP_IK_CLOSED_H

#include <stdint.h>

// Target: (yaw_d, pitch_d) in rad (pitch_d = beta of Eq 2.7, positive below the horizon;
// an elevation is -pitch_d) and its world direction, computed once per target.
struct IkTarget {
  float yaw, pitch;
  float d[3];
};

// Joint limits (rad): lo[i] < hi[i]. The library's (and the servos'): +-pi/2 on every joint.
struct IkLimits {
  float lo[3], hi[3];
};

#define IK_UNREACHABLE 0x01  // no solution inside the limits: the closest clipped candidate
#define IK_VERTICAL 0x02     // the direction is along the arm's z0 axis: theta1 kept (free)

// |(u_x, u_y)| below which the direction counts as vertical in float32 (the library: 1e-12 in
// double; float32 rounding of u is ~1e-7, where theta1 is meaningless anyway).
#define IK_VERTICAL_TOL 1.0e-5f
// Slack on the limits for float32 rounding (the library: 1e-12 in double).
#define IK_LIMIT_SLACK 1.0e-6f

void ik_limits_default(IkLimits* lim);  // +-pi/2 on all three joints
void ik_target(IkTarget* t, float yaw_d, float pitch_d);
// Solve for a base attitude (roll, pitch, yaw, rad). theta0: prefer the solution nearest to it
// (continuity), or nullptr. Writes theta[3] (always inside the limits); returns IK_* flags.
uint8_t ik_solve(const IkTarget* t, float roll, float pitch, float yaw, const float* theta0,
                 const IkLimits* lim, float theta[3]);

#endif
