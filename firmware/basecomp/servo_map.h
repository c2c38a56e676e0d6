// Joint angle (deg) -> clamped joint -> servo position -> pulse width, as the thesis sketch:
// val = int(theta) (truncation), clamp to [-90, 90], map(val, 90, -90, 0, 180) = 90 - val,
// then the Arduino Servo.write convention 544 + pos * (2400 - 544) / 180 us. Pure code.
#ifndef BASECOMP_SERVO_MAP_H
#define BASECOMP_SERVO_MAP_H

#include <stdint.h>

#include "hw_facts.h"  // the servo law's one definition (firmware/hardware.json)

#define JOINT_MIN (-HW_SERVO_JOINT_LIMIT_DEG)
#define JOINT_MAX HW_SERVO_JOINT_LIMIT_DEG
#define SERVO_MIN_US HW_SERVO_MIN_US
#define SERVO_MAX_US HW_SERVO_MAX_US

// Clamp an (already truncated) joint angle to [-90, 90]; *clamped = 1 when it was changed.
int8_t joint_clamp(int32_t val, uint8_t* clamped);
// Arduino map(val, 90, -90, 0, 180) (long arithmetic, truncating division).
int16_t servo_position(int8_t joint);
// Pulse width in us of a clamped joint angle.
uint16_t servo_pulse_us(int8_t joint);

// (issue 19) Deadband lead for onboard pointing: an HS-422 does not drive while its pulse is
// within half its deadband (HW_SERVO_DEADBAND_US / 2 = 4 us, 0.39 deg) of its position, so a
// servo that follows a moving target stops 4 us short of every new pulse: a lag of 0.39 deg
// per joint (the twin's HS-422 model). servo_lead adds that half deadband to each pulse us[i]
// in the direction it moves from pos[i], the servo's position as this same rule predicts it
// (0: not known yet, taken as us[i]); then updates pos. Clamped to SERVO_MIN_US..MAX_US.
#define SERVO_HALF_DEADBAND_US ((uint16_t)(HW_SERVO_DEADBAND_US / 2))
void servo_lead(uint16_t pos[3], uint16_t us[3]);

#endif
