// basecomp: build-time constants shared by the firmware modules (pure: no Arduino headers).
#ifndef BASECOMP_CONFIG_H
#define BASECOMP_CONFIG_H

#include <stdint.h>

#define BASECOMP_VERSION "1.0.0"
#define BASECOMP_PROTO 1

// Main loop: fixed 50 Hz (PROTOCOL.md "Main loop").
#define LOOP_HZ 50
static const uint32_t LOOP_PERIOD_US = 1000000UL / LOOP_HZ;
#define SERIAL_BAUD 9600

// Protocol limits (PROTOCOL.md "Commands" / "Errors").
#define CMD_TIMEOUT_MS 1000UL  // a command with arguments must reach its EOL within this silence
#define LINE_MAX 40            // longest accepted command line, letter included, EOL excluded
#define NUM_MAX 10             // longest number token
#define REPLY_MAX 96           // every reply / stream row fits in this buffer (NUL included)

// Sensor health (PROTOCOL.md "Flags").
#define FROZEN_READS 50        // identical consecutive reads that mean "frozen" (1 s at 50 Hz)
#define HMC_OVERFLOW_COUNT (-4096)

// Phase markers written to GPIOR0 (PROTOCOL.md "Main loop, timing and phase markers").
#define PHASE_IDLE 0
#define PHASE_SENSORS 1
#define PHASE_ATTITUDE 2
#define PHASE_FILTERS 3
#define PHASE_SERIAL 4
#define PHASE_ONBOARD 6        // the onboard quaternion estimator (onboard.h), every loop
#define PHASE_ONBOARD_ANGLES 7 // its quaternion -> roll, pitch, yaw for R/F (only when O1)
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
#define FLAGS_MPU_FAULT (FLAG_MPU_NACK | FLAG_MPU_FROZEN | FLAG_MPU_ID)
#define FLAGS_HMC_FAULT (FLAG_HMC_NACK | FLAG_HMC_FROZEN | FLAG_HMC_OVERFLOW | FLAG_HMC_ID)
#define FLAGS_SENSOR_FAULT (FLAGS_MPU_FAULT | FLAGS_HMC_FAULT)

#endif
