// gyrocompass.js - the ship's gyrocompass of the emulated prototype: NMEA 0183 HDT sentences of
// the true heading, the feed the simavr harness gives with its `gyrocompass HZ NOISE BIAS`
// command (firmware/twin/twin.c gyrocompass_service; thesis_lib Twin.gyrocompass) and the
// firmware takes with H1 (firmware/PROTOCOL.md "H and NMEA HDT").
//
// The same as the harness's: "$HEHDT,<deg>,T*hh\r\n" with the heading -yaw in degrees clockwise
// from north plus a bias and seeded white noise, in hundredths, and the NMEA checksum (XOR of
// the bytes between '$' and '*', two upper-case hex digits); the noise from the same xorshift64*
// generator, seeded the same way from the noise seed, through the same Box-Muller transform, so
// that a seed gives the same sentences on both (web/test/gyrocompass.test.mjs).
import { lround } from './gy87.js';

const M64 = (1n << 64n) - 1n;

/** The harness's gc_rng: xorshift64*, seeded from the noise seed (twin.c). */
export class GyrocompassRng {
  /** @param {number|bigint} seed the noise seed (the harness's --seed) */
  constructor(seed) {
    const s = BigInt.asUintN(64, BigInt(seed));
    this.state = 0x9e3779b97f4a7c15n ^ ((s * 0x2545f4914f6cdd1dn) & M64);
    if (this.state === 0n) this.state = 1n;
  }

  /** A uniform deviate in (0, 1) (twin.c's gc_uniform). */
  uniform() {
    let x = this.state;
    x ^= x >> 12n;
    x = (x ^ (x << 25n)) & M64;
    x ^= x >> 27n;
    this.state = x;
    return (Number(((x * 2685821657736338717n) & M64) >> 11n) + 0.5) / 9007199254740992.0;
  }

  /** A normal deviate of RMS `sigma` (Box-Muller, as the harness: the log's deviate first). */
  normal(sigma) {
    const u1 = this.uniform();
    const u2 = this.uniform();
    return sigma * Math.sqrt(-2.0 * Math.log(u1)) * Math.cos(2.0 * Math.PI * u2);
  }
}

/** The NMEA 0183 checksum of a sentence's body (the bytes between '$' and '*'): two hex digits. */
export function nmeaChecksum(body) {
  let x = 0;
  for (let i = 0; i < body.length; i++) x ^= body.charCodeAt(i);
  return x.toString(16).toUpperCase().padStart(2, '0');
}

/**
 * The HDT sentence of a heading (degrees, any value: taken modulo 360, in hundredths rounded
 * half away from zero as the harness's lround), with its checksum and CR LF.
 */
export function hdtSentence(headingDeg) {
  if (!Number.isFinite(headingDeg)) throw new Error(`hdtSentence: heading must be finite, got ${headingDeg}`);
  let h = headingDeg % 360.0; // C's fmod
  if (h < 0) h += 360.0;
  const c = lround(h * 100.0) % 36000;
  const body = `HEHDT,${Math.trunc(c / 100)}.${String(c % 100).padStart(2, '0')},T`;
  return `$${body}*${nmeaChecksum(body)}\r\n`;
}

/** Check the feed's parameters as the harness does (0 < hz <= 50, noise >= 0, a finite bias). */
export function checkGyrocompass(hz, noiseDeg, biasDeg) {
  if (!(hz > 0 && hz <= 50) || !(Number.isFinite(noiseDeg) && noiseDeg >= 0) || !Number.isFinite(biasDeg)) {
    throw new Error(`gyrocompass: need 0 < hz <= 50, noise_deg >= 0 and a finite bias_deg, got ${hz}, ${noiseDeg}, ${biasDeg}`);
  }
}
