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

#endif
