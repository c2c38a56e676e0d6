// Onboard pointing (PROTOCOL.md "T", "P"): the target direction set by T, the closed-form IK
// run every loop on the filtered attitude (ik_closed.h), the servo pulses it gives, and the
// EEPROM record that keeps the target across resets. Pure code (no Arduino headers): the
// EEPROM bytes are written by the sketch (basecomp.ino), one byte per loop iteration.
#ifndef BASECOMP_POINTING_H
#define BASECOMP_POINTING_H

#include <stdint.h>

#include "ik_closed.h"

// Pointing flags (the P reply's <pflags>, PROTOCOL.md "P").
#define PF_UNREACHABLE 0x01  // the last solve found no joints inside the limits: clamped
#define PF_HOLD 0x02         // a sensor fault: servos held where they are, no solve
#define PF_EEPROM_BAD 0x04   // the stored target was corrupt at boot and was ignored
#define PF_RESTORED 0x08     // the target was restored from EEPROM at boot
#define PF_EEPROM_BUSY 0x10  // a new record is being written to EEPROM

// Target limits in 0.01 degree (PROTOCOL.md "T").
#define T_YAW_MAX_CDEG 18000
#define T_ELEV_MAX_CDEG 9000

// EEPROM record (PROTOCOL.md "Onboard target in EEPROM").
#define EE_RECORD_ADDR 0x10
#define EE_RECORD_LEN 8
#define EE_MAGIC 0xB7
#define EE_LAYOUT 1

struct Pointing {
  uint8_t active;          // 1: onboard pointing, 0: host mode
  uint8_t pflags;          // PF_*
  int16_t yaw_cdeg;        // target yaw_e, 0.01 deg, [-18000, 18000]
  int16_t elev_cdeg;       // target elevation, 0.01 deg, [-9000, 9000]
  IkTarget target;         // the same in rad and as a direction (pitch_d = -elevation)
  float theta[3];          // joints of the last solve (rad): theta0 of the next one
  uint32_t solves;         // IK solves since boot
};

void pointing_init(Pointing* ob);
// Set the target (0.01 deg, in range) and switch to onboard pointing. theta_now: the joints the
// arm is at (rad), the continuity reference of the first solve.
void pointing_set_target(Pointing* ob, int16_t yaw_cdeg, int16_t elev_cdeg, const float theta_now[3]);
// One loop iteration in onboard mode: sensors_ok = no sensor fault flag. Returns 1 with new
// pulse widths in us[3] (544..2400 us), 0 when the servos are to stay where they are.
uint8_t pointing_step(Pointing* ob, float roll, float pitch, float yaw, uint8_t sensors_ok,
                     uint16_t us[3]);

// Servo pulse (us, rounded) of a joint angle in rad, clamped to [-pi/2, pi/2]: the
// Servo.write convention 544 + (90 - theta_deg) * 1856 / 180 at full resolution.
uint16_t servo_pulse_from_rad(float theta);

// CRC-8 (polynomial 0x07, init 0, no reflection: CRC-8/SMBUS) of n bytes.
uint8_t crc8(const uint8_t* p, uint8_t n);
// Record: magic, layout, mode, yaw (int16 LE), elevation (int16 LE), CRC-8 of bytes 0..6.
void pointing_encode(const Pointing* ob, uint8_t rec[EE_RECORD_LEN]);
// Decode a record read from EEPROM: 0 blank (all 0xFF, nothing stored), 1 valid (mode and
// target in *mode, *yaw_cdeg, *elev_cdeg), 2 corrupt (bad magic, layout, CRC, mode or range).
uint8_t pointing_decode(const uint8_t rec[EE_RECORD_LEN], uint8_t* mode, int16_t* yaw_cdeg,
                       int16_t* elev_cdeg);

#endif
