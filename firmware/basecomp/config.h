// basecomp: build-time constants shared by the firmware modules (pure: no Arduino headers).
#ifndef BASECOMP_CONFIG_H
#define BASECOMP_CONFIG_H

#include <stdint.h>

#include "hw_facts.h"

#define BASECOMP_VERSION "1.2.0"
#define BASECOMP_PROTO 3

// Main loop: fixed 50 Hz (PROTOCOL.md "Main loop").
#define LOOP_HZ 50
static const uint32_t LOOP_PERIOD_US = 1000000UL / LOOP_HZ;
#define SERIAL_BAUD 9600

// Loop phase: an iteration starts this long before a servo frame (Timer1 and micros() run off
// the same crystal, so the phase holds): the onboard IK (done ~4.9 ms into the iteration)
// reaches the servos at the next frame start, so a base step is at most one loop period plus
// this lead from its first pulse (PROTOCOL.md "Main loop").
#define FRAME_LEAD_US 6000UL
// Timer1's first frame starts this long after servo_begin (servo_timer1.cpp: OCR1A = 200 ticks).
#define FRAME_FIRST_US 100UL

// Handshake: with an onboard target restored from EEPROM the wait for the host's 'a' ends
// after this long (a board pointing by itself needs no host); without one it waits forever.
#define HANDSHAKE_ONBOARD_MS 3000UL

// I2C bus: the thesis's 100 kHz in host mode; in onboard mode the 400 kHz fast mode that both
// chips are rated for (MPU6050, HMC5883L datasheets) cuts the sensor reads from ~2.4 ms to
// ~0.6 ms of the 5 ms loop budget. Boards with weak pull-ups: set 100000 (PROTOCOL.md).
#define I2C_HZ 100000UL
#define ONBOARD_I2C_HZ 400000UL

// Protocol limits (PROTOCOL.md "Commands" / "Errors").
#define CMD_TIMEOUT_MS 1000UL  // a command with arguments must reach its EOL within this silence
#define LINE_MAX 40            // longest accepted command line, letter included, EOL excluded
#define NUM_MAX 10             // longest number token
#define REPLY_MAX 128          // every reply / stream row fits in this buffer (NUL included;
                               // the longest, Q v3 with every counter at 2^32-1: 115 B)

// Sensor health (PROTOCOL.md "Flags").
#define FROZEN_READS 50        // identical consecutive reads that mean "frozen" (1 s at 50 Hz)
#define HMC_OVERFLOW_COUNT (-4096)
// (v3) SATURATED below this accelerometer norm: 0.2 g in the firmware's words, 3277 at the
// thesis's +-2 g (16384 LSB/g) shifted by AFS_SEL (hw_facts.h; +-8 g: 819, 4096 LSB/g)
#define ACC_NORM_MIN_COUNTS (3277L >> HW_MPU6050_AFS_SEL)

// Phase markers written to GPIOR0 (PROTOCOL.md "Main loop, timing and phase markers").
#define PHASE_IDLE 0
#define PHASE_SENSORS 1
#define PHASE_ATTITUDE 2
#define PHASE_FILTERS 3
#define PHASE_SERIAL 4
#define PHASE_ONBOARD 6        // the onboard quaternion estimator (qfilter_step.h), every loop
#define PHASE_ONBOARD_ANGLES 7 // its quaternion -> roll, pitch, yaw for R/F (only when O1)
#define PHASE_IK 5             // onboard mode: closed-form IK + servo update
#define PHASE_SETUP 8

// Fault flags (PROTOCOL.md "Flags").
#define FLAG_MPU_NACK 0x01
#define FLAG_MPU_FROZEN 0x02
#define FLAG_MPU_ID 0x04
#define FLAG_HMC_NACK 0x08
#define FLAG_HMC_FROZEN 0x10
#define FLAG_HMC_OVERFLOW 0x20
#define FLAG_HMC_ID 0x40
#define FLAG_OVERRUN 0x80
// protocol 3: flags are 16 bits (PROTOCOL.md "Version 3")
#define FLAG_SATURATED 0x100   // (v3) bit 8: an MPU6050 word at full scale, or |acc| < 0.2 g
#define FLAG_CAL_DEFAULT 0x0200  // bit 9: no valid calibration record, the thesis's values used
#define FLAG_HDT_STALE 0x0400    // bit 10: H1 and no valid NMEA HDT for HDT_TIMEOUT_MS (nmea_hdt.h)
#define FLAG_BUS_STUCK 0x0800    // bit 11: SDA held low and the bus clear did not free it
#define FLAGS_MPU_FAULT (FLAG_MPU_NACK | FLAG_MPU_FROZEN | FLAG_MPU_ID | FLAG_SATURATED)
#define FLAGS_HMC_FAULT (FLAG_HMC_NACK | FLAG_HMC_FROZEN | FLAG_HMC_OVERFLOW | FLAG_HMC_ID)
#define FLAGS_SENSOR_FAULT (FLAGS_MPU_FAULT | FLAGS_HMC_FAULT)

#endif
