// calibration.js - the firmware's EEPROM calibration record for the browser's emulated board.
import { HW_GY87_ACC_OFFSET_COUNTS, HW_GY87_MAG_OFFSET_COUNTS } from './hw_facts.js';

// The calibration record (PROTOCOL.md "Calibration record in EEPROM", address 0x20) of the
// thesis's board: its compiled-in values (accelerometer and magnetometer offsets of
// firmware/hardware.json, unit scales, no gyro bias, identity soft iron, no lever arm, magnetometer
// heading). The emulated thesis board carries it, as the simavr twin does (Twin(calibration="auto")),
// so the page's board reads as calibrated (no CAL_DEFAULT flag).
export const CAL_RECORD_ADDR = 0x20;
export function thesisCalibrationRecord() {
  const floats = [...HW_GY87_ACC_OFFSET_COUNTS, 1, 1, 1, 0, 0, 0, ...HW_GY87_MAG_OFFSET_COUNTS,
    1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 0];
  const rec = new Uint8Array(2 + 4 * floats.length + 2);
  rec[0] = 0xca; rec[1] = 1;
  const view = new DataView(rec.buffer);
  floats.forEach((v, i) => view.setFloat32(2 + 4 * i, v, true));
  let crc = 0xffff; // CRC-16/CCITT-FALSE of the bytes before it, little-endian last
  for (let i = 0; i < rec.length - 2; i++) {
    crc ^= rec[i] << 8;
    for (let b = 0; b < 8; b++) crc = crc & 0x8000 ? ((crc << 1) ^ 0x1021) & 0xffff : (crc << 1) & 0xffff;
  }
  rec[rec.length - 2] = crc & 0xff; rec[rec.length - 1] = crc >> 8;
  return rec;
}
