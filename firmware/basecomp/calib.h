// The board's calibration (protocol 3, PROTOCOL.md "Calibration"): accelerometer offsets and
// scales, gyro bias, magnetometer hard iron and soft-iron matrix, the lever arm and the heading
// source, kept in an EEPROM record (0x20, CRC-16/CCITT-FALSE) and changed by the K command.
// With the thesis's values (the compiled-in default) the conditioning is Eq 5.1 with the
// sketch's constants, bit for bit, except the gyro's (the datasheet's 7505.7 counts per rad/s,
// not the sketch's erratum 2500: attitude.h). Pure code: host-checked (firmware/host/hostcheck.cpp).
#ifndef BASECOMP_CALIB_H
#define BASECOMP_CALIB_H

#include <stdint.h>

struct Calibration {
  float acc_off[3];    // counts: AcX = acc_scale * (AX - acc_off) / 16400 (Y 16500, Z 16600)
  float acc_scale[3];  // unitless, 1 = the thesis's gains
  float gyro_bias[3];  // counts at +-250 deg/s (the chip's word x 8): Gy = (G - gyro_bias) / 7505.7
  float mag_off[3];    // counts (hard iron): d = (M - mag_off) / (354, 365, 348)
  float soft[9];       // unitless, row-major: Mg = soft * d (identity = the thesis's)
  float lever[3];      // m, body frame: sensor position from the ship's motion centre (issue 19)
  float heading_src;   // 0 magnetometer, 1 gyrocompass (issue 19)
};

#define CAL_N_FLOATS 25
#define CAL_RECORD_ADDR 0x20
#define CAL_MAGIC 0xCA
#define CAL_LAYOUT 1
#define CAL_RECORD_LEN (2 + 4 * CAL_N_FLOATS + 2)  // magic, layout, floats, CRC (104 B)

// The thesis's values (the sketch's Eq 5.1 constants, identity soft iron, no lever arm).
void calib_thesis(Calibration* c);
// CRC-16/CCITT-FALSE: polynomial 0x1021, initial 0xFFFF, no reflection, no final XOR
// (check value 0x29B1 for "123456789").
uint16_t crc16_ccitt_false(const uint8_t* p, uint8_t n);
// The EEPROM image: magic, layout, the 25 floats little-endian, the CRC of the bytes before it
// (little-endian).
void calib_encode(const Calibration* c, uint8_t rec[CAL_RECORD_LEN]);
// 0: never written (all 0xFF), 1: valid (*c set), 2: corrupt (bad magic, layout, CRC or a
// non-finite value); *c is untouched unless 1.
uint8_t calib_decode(const uint8_t rec[CAL_RECORD_LEN], Calibration* c);

// K fields (PROTOCOL.md "K"): 0 acc offset, 1 acc scale, 2 gyro bias, 3 mag offset,
// 4..6 soft-iron rows, 7 lever arm. The three floats of a field.
float* calib_field(Calibration* c, uint8_t field);
// Decimal digits the K reply prints for a field.
uint8_t calib_field_digits(uint8_t field);
// Largest magnitude a K write accepts for a field (counts: 32768; unitless: 100; lever: 100 m).
float calib_field_limit(uint8_t field);

#endif
