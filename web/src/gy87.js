// gy87.js - the emulated GY-87 board (MPU6050 + HMC5883L) on avr8js's TWI bus.
//
// A statement-by-statement mirror of the simavr harness's model, firmware/twin/gy87.c: the same
// registers, the same counts (the inverse of the thesis sketch's conditioning, Appendix C,
// Eq 5.1), the same counter-based seeded noise (splitmix64 finaliser + Box-Muller, indexed by the
// 1 kHz sample number of the emulated time), the same seeded constant gyro bias, the same fault
// modes, and the same datasheet sensor model (the harness's --sensor-model datasheet and
// --calibrated: sensorModel 'datasheet', firmware/hardware.json section gy87_datasheet). tests
// (web/test/equivalence.test.mjs) check that the firmware answers byte for byte the same on both
// emulators, with either sensor model.
//
//   AX = 16400 ax + 200, AY = 16500 ay + 200, AZ = 16600 az - 800   (g)
//   G  = 7505.7 w  (a real MPU6050's 131 LSB/(deg/s), not the sketch's G/2500)   (rad/s)
//   MX = 354 bx - 390,  MY = 365 by + 302,  MZ = 348 bz - 302        (unit field, incl. -36 deg)

import * as HW from './hw_facts.js';

export const MPU_ADDR = 0x68;
export const HMC_ADDR = 0x1e;
export const QMC_ADDR = 0x0d;
/** The magnetometers a GY-87 can carry (the harness's --magnetometer). */
export const MAGNETOMETERS = ['hmc5883l', 'qmc5883l'];
const QMC_RATE = [10, 50, 100, 200];
const QMC_LSB = [12000, 3000, 3000, 3000];

export const SRC_LIVE = 0;
export const SRC_SCENARIO = 1;
export const SRC_COUNTS = 2;

export const FAULT_NOACK_MPU = 1 << 0;
export const FAULT_NOACK_HMC = 1 << 1;
export const FAULT_FREEZE_MPU = 1 << 2;
export const FAULT_FREEZE_HMC = 1 << 3;
export const FAULT_MAG_OVERFLOW = 1 << 4;

/** Fault names of the harness's `fault NAME on|off` command. */
export const FAULTS = {
  'noack-mpu': FAULT_NOACK_MPU,
  'noack-hmc': FAULT_NOACK_HMC,
  noack: FAULT_NOACK_MPU | FAULT_NOACK_HMC,
  'freeze-mpu': FAULT_FREEZE_MPU,
  'freeze-hmc': FAULT_FREEZE_HMC,
  freeze: FAULT_FREEZE_MPU | FAULT_FREEZE_HMC,
  'mag-overflow': FAULT_MAG_OVERFLOW,
};

const MPU_RATE_HZ = HW.HW_GY87_MPU_RATE_HZ;
// The GY-87 model's one definition (firmware/hardware.json, generated into hw_facts.js).
const ACC_K = HW.HW_GY87_ACC_COUNTS_PER_G;
const ACC_O = HW.HW_GY87_ACC_OFFSET_COUNTS;
const MAG_K = HW.HW_GY87_MAG_COUNTS_PER_UNIT;
const MAG_O = HW.HW_GY87_MAG_OFFSET_COUNTS;
const G_M_S2 = HW.HW_UNITS_STANDARD_GRAVITY_M_S2; // standard gravity: a scenario's m/s^2 -> g (gy87.c)
const HMC_GAIN = HW.HW_HMC5883L_GAIN_LSB_PER_GAUSS; // CRB GN 0..7, LSB/G
const HMC_RATE = HW.HW_HMC5883L_RATE_HZ; // CRA DO 0..7, Hz
/** The sensor models (the harness's --sensor-model): the thesis's sigmas, or the datasheets'. */
export const SENSOR_MODELS = ['thesis', 'datasheet'];
const DS = {
  gyroNd: HW.HW_GY87_DATASHEET_GYRO_NOISE_DENSITY_DPS,
  accNd: HW.HW_GY87_DATASHEET_ACC_NOISE_DENSITY_G,
  magNoise: HW.HW_GY87_DATASHEET_MAG_NOISE_GAUSS,
  magCounts: HW.HW_GY87_DATASHEET_MAG_NOISE_COUNTS_PER_UNIT,
  gyroRw: HW.HW_GY87_DATASHEET_GYRO_BIAS_WALK_DPS_PER_RT_S,
  hullHard: HW.HW_GY87_DATASHEET_HULL_HARD_IRON,
  hullSoft: HW.HW_GY87_DATASHEET_HULL_SOFT_IRON,
  accTol: HW.HW_GY87_DATASHEET_ACC_ZERO_G_TOLERANCE_G,
  accBw: HW.HW_GY87_DATASHEET_ACC_DLPF_BANDWIDTH_HZ,
  gyroBw: HW.HW_GY87_DATASHEET_GYRO_DLPF_BANDWIDTH_HZ,
};
const M64 = (1n << 64n) - 1n;

// ---------- deterministic noise (gy87.c: mix64, normal), in 64-bit unsigned BigInt arithmetic
export function mix64(x) {
  x = (x + 0x9e3779b97f4a7c15n) & M64;
  x = ((x ^ (x >> 30n)) * 0xbf58476d1ce4e5b9n) & M64;
  x = ((x ^ (x >> 27n)) * 0x94d049bb133111ebn) & M64;
  return x ^ (x >> 31n);
}

export function normal(seed, channel, index) {
  const idx = BigInt.asUintN(64, BigInt(index));
  const h = mix64(seed ^ mix64(((BigInt(channel) * 0x100000001b3n) & M64) ^ mix64(idx)));
  const u1 = (Number(h >> 11n) + 1.0) / 9007199254740993.0; // (0, 1]; the literal is 2^53
  const u2 = Number(mix64(h) >> 11n) / 9007199254740992.0;
  return Math.sqrt(-2.0 * Math.log(u1)) * Math.cos(2.0 * Math.PI * u2);
}

/** [-1, 1) from the seed and a channel (gy87.c's uniform_pm). */
export function uniformPm(seed, channel) {
  return 2.0 * (Number(mix64(seed ^ mix64(BigInt(channel))) >> 11n) / 9007199254740992.0) - 1.0;
}

/** C's lround/round: to the nearest integer, halves away from zero. */
export function lround(v) {
  let r = Math.trunc(v);
  if (Math.abs(v - r) >= 0.5) r += Math.sign(v);
  return r;
}

function clamp16(v) {
  const r = lround(v);
  return r > 32767 ? 32767 : r < -32768 ? -32768 : r;
}

// The gyro word at FS_SEL fs of a count at the thesis's range: count / 2^fs, and the full-scale
// word beyond the datasheet's full scale of that range (hardware.json "mpu6050"; gy87.c's
// gyro_word): the emulated gyro counts a real chip's 7505.7 per rad/s at FS_SEL 0.
function gyroWord(count, fs) {
  const lim = HW.HW_MPU6050_GYRO_FULL_SCALE_DPS[fs] * Math.PI / 180.0 * HW.HW_GY87_GYRO_COUNTS_PER_RAD_S;
  if (count > lim) return 32767;
  if (count < -lim) return -32768;
  return clamp16(count / (1 << fs));
}

function put16(a, i, v) {
  a[i] = (v >> 8) & 0xff;
  a[i + 1] = v & 0xff;
}

/**
 * Parse a table as the harness's gy87_load_table does: rows `t roll pitch yaw` (s, degrees) for
 * a scenario, `t ax ay az gx gy gz mx my mz` for raw counts; '#' comments; separators space,
 * tab, comma. Errors name the line and field.
 */
export function parseTable(text, source, name = 'table') {
  let want = source === SRC_COUNTS ? 10 : 4;
  const rows = [];
  const lines = text.split('\n');
  for (let ln = 0; ln < lines.length; ln++) {
    const s = lines[ln].replace(/\r$/, '').trim();
    if (!s || s[0] === '#') continue;
    const toks = s.split(/[\s,]+/).filter((x) => x.length);
    const v = toks.map(Number);
    const bad = v.findIndex((x) => !Number.isFinite(x));
    if (bad >= 0) throw new Error(`${name}:${ln + 1}: field ${bad + 1} is not a number`);
    // a scenario's first row fixes its format: 4 columns, or 10 (six degrees of freedom)
    if (source === SRC_SCENARIO && !rows.length && (v.length === 4 || v.length === 10)) want = v.length;
    if (v.length !== want) {
      throw new Error(`${name}:${ln + 1}: expected ${want} columns (${source === SRC_COUNTS
        ? 't ax ay az gx gy gz mx my mz' : want === 10
          ? 't roll pitch yaw (s, degrees) fx fy fz (m/s^2) wx wy wz (rad/s)'
          : 't roll pitch yaw (s, degrees), or 10 with fx fy fz wx wy wz'}), found ${v.length}`);
    }
    if (rows.length && v[0] <= rows[rows.length - 1].t) {
      throw new Error(`${name}:${ln + 1}: time ${v[0]} does not increase`);
    }
    rows.push({ t: v[0], v: v.slice(1).map((x, i) => (source === SRC_COUNTS || i > 2 ? x : (x * Math.PI) / 180.0)) });
  }
  if (!rows.length) throw new Error(`${name}: no data rows`);
  return rows;
}

export class GY87 {
  /**
   * @param {() => number} nowCycles absolute emulated cycle count (never reset)
   * @param {number} frequency CPU clock (Hz)
   * @param {number|bigint} seed noise seed (the harness's --seed, default 1)
   */
  constructor(nowCycles, frequency = 16e6, seed = 1, magnetometer = 'hmc5883l', { sensorModel = 'thesis', calibrated = false } = {}) {
    if (!MAGNETOMETERS.includes(magnetometer)) throw new Error(`GY87: magnetometer ${magnetometer}?`);
    if (!SENSOR_MODELS.includes(sensorModel)) {
      throw new Error(`GY87: sensorModel must be one of ${SENSOR_MODELS.join(', ')}, got '${sensorModel}'`);
    }
    if (calibrated && sensorModel !== 'datasheet') throw new Error("GY87: calibrated needs sensorModel 'datasheet'");
    this.magChip = magnetometer;
    this.qmc = new Uint8Array(14);
    this.nowCycles = nowCycles;
    this.frequency = frequency;
    this.seed = BigInt.asUintN(64, BigInt(seed));
    this.source = SRC_LIVE;
    this.att = [0, 0, 0];
    this.rate = [0, 0, 0];
    this.rows = [];
    this.originCycle = 0;
    this.sigmaAcc = HW.HW_GY87_NOISE_ACC_COUNTS;
    this.sigmaGyro = HW.HW_GY87_NOISE_GYRO_COUNTS;
    this.sigmaMag = HW.HW_GY87_NOISE_MAG_COUNTS;
    this.magIncl = (HW.HW_GY87_FIELD_INCLINATION_DEG * Math.PI) / 180.0;
    this.magNorm = 1.0;
    this.gyroBias = [0, 1, 2].map((i) => lround(HW.HW_GY87_GYRO_BIAS_MAX_COUNTS * (2.0 * (Number(mix64(this.seed ^ BigInt(0xb1a5 + i)) >> 11n)
      / 9007199254740992.0) - 1.0)));
    this.faults = 0;
    this.mpu = new Uint8Array(128);
    this.hmc = new Uint8Array(13);
    this.hmcLatched = [0, 0, 0];
    this.reads = 0;
    this.sensorModel = 'thesis';
    if (sensorModel === 'datasheet') this.datasheetInit(calibrated);
    this.reset();
  }

  /**
   * Select the datasheet sensor model (gy87.c's gy87_datasheet_init): seeded accelerometer
   * zero-g offsets within the datasheet's tolerance and a steel hull's seeded hard and soft iron
   * (none of them when `calibrated`), the noise densities and the gyro bias walk in any case.
   */
  datasheetInit(calibrated = false) {
    this.sensorModel = 'datasheet';
    const s = this.seed, h = [0, 0, 0];
    let n = 0;
    this.accOffsetG = [0, 0, 0];
    for (let i = 0; i < 3; i++) {
      this.accOffsetG[i] = calibrated ? 0.0 : DS.accTol[i] * uniformPm(s, 0xacc0 + i);
      h[i] = uniformPm(s, 0x4a6d + i);
      n += h[i] * h[i];
    }
    n = Math.sqrt(n) > 1e-9 ? Math.sqrt(n) : 1.0;
    this.hardIron = [0, 0, 0];
    this.softIron = [[1, 0, 0], [0, 1, 0], [0, 0, 1]];
    for (let i = 0; i < 3; i++) this.hardIron[i] = calibrated ? 0.0 : DS.hullHard * this.magNorm * h[i] / n;
    if (!calibrated) {
      for (let i = 0; i < 3; i++) {
        for (let j = i; j < 3; j++) {
          const e = DS.hullSoft * uniformPm(s, 0x5f10 + 3 * i + j);
          this.softIron[i][j] += e;
          if (j !== i) this.softIron[j][i] += e;
        }
      }
    }
    this.rw = []; // bias-walk knots, 3 per second of emulated time (walkKnot)
  }

  // the bias random walk at time t: a knot every second, kept so any time can be asked again,
  // linear between them; a function of the seed and of time only (gy87.c's walk_knot)
  walkKnot(k, i) {
    const rw = this.rw;
    const seed = this.seed ^ 0x7a1cn;
    while (rw.length <= 3 * k) {
      const n = rw.length / 3;
      for (let j = 0; j < 3; j++) {
        rw.push(n === 0 ? 0.0 : rw[3 * (n - 1) + j] + DS.gyroRw * Math.PI / 180.0 * normal(seed, 12 + j, n));
      }
    }
    return rw[3 * k + i];
  }

  // apply the datasheet model to the noise-free f (g), w (rad/s), b (field units) at absolute
  // time t; returns the white-noise sigmas in counts [accel, gyro, mag] (gy87.c's datasheet_sensor)
  datasheetSensor(t, f, w, b) {
    const dlpf = this.mpu[0x1a] & 7;
    const tt = t > 0 ? t : 0;
    const k = Math.floor(tt), u = tt - k;
    for (let i = 0; i < 3; i++) {
      const a = this.walkKnot(k, i), c = this.walkKnot(k + 1, i);
      f[i] += this.accOffsetG[i];
      w[i] += a + u * (c - a);
    }
    const S = this.softIron, bb = [0, 0, 0];
    for (let i = 0; i < 3; i++) bb[i] = S[i][0] * b[0] + S[i][1] * b[1] + S[i][2] * b[2] + this.hardIron[i];
    for (let i = 0; i < 3; i++) b[i] = bb[i];
    const navg = 1 << ((this.hmc[0] >> 5) & 3);
    const fieldUnitG = MAG_K[0] / HMC_GAIN[0]; // the model's field unit in gauss
    return [
      ACC_K[1] * DS.accNd * Math.sqrt(DS.accBw[dlpf]),
      HW.HW_GY87_GYRO_COUNTS_PER_RAD_S * DS.gyroNd * Math.PI / 180.0 * Math.sqrt(DS.gyroBw[dlpf]),
      DS.magCounts * DS.magNoise / fieldUnitG / Math.sqrt(navg),
    ];
  }

  /** Power-on register values (also on an MCU reset, as the harness). */
  reset() {
    this.mpu.fill(0);
    this.mpu[0x6b] = 0x40;
    this.mpu[0x75] = 0x68;
    this.mpuPtr = 0;
    this.hmc.fill(0);
    this.hmc[0] = 0x10;
    this.hmc[1] = 0x20;
    this.hmc[2] = 0x03;
    this.hmc[10] = 0x48; this.hmc[11] = 0x34; this.hmc[12] = 0x33; // "H43"
    this.hmcPtr = 0;
    this.hmcSample = -1;
    this.qmc.fill(0);
    this.qmc[0x0d] = 0xff; // chip id
    this.qmcPtr = 0;
    this.qmcSample = -1;
    this.qmcHaveFrozen = false;
    this.qmcFirstWrite = false;
    this.mpuHaveFrozen = false;
    this.hmcHaveFrozen = false;
    this.selected = 0;
    this.mpuFirstWrite = false;
    this.hmcFirstWrite = false;
  }

  nowS() {
    return this.nowCycles() / this.frequency;
  }

  /** Live attitude (rad) and Euler rates (rad/s), from now on (the harness's `set`). */
  setLive(att, rate = [0, 0, 0]) {
    this.att = att.slice();
    this.rate = rate.slice();
    this.source = SRC_LIVE;
    this.originCycle = this.nowCycles();
  }

  /** Play rows {t, v: [roll, pitch, yaw] rad} from now (the harness's `scenario`). */
  setScenario(rows) {
    this.rows = rows;
    this.source = SRC_SCENARIO;
    this.originCycle = this.nowCycles();
  }

  /** Replay raw counts rows {t, v: [9 counts]} from now (the harness's `counts`). */
  setCounts(rows) {
    this.rows = rows;
    this.source = SRC_COUNTS;
    this.originCycle = this.nowCycles();
  }

  attitude(t) {
    const att = [0, 0, 0], rate = [0, 0, 0];
    const r = this.rows, n = r.length;
    if (this.source === SRC_SCENARIO && n > 0) {
      if (t <= r[0].t || n === 1) return { att: r[0].v.slice(0, 3), rate };
      if (t >= r[n - 1].t) return { att: r[n - 1].v.slice(0, 3), rate };
      let lo = 0, hi = n - 1;
      while (hi - lo > 1) {
        const mid = (lo + hi) >> 1;
        if (r[mid].t <= t) lo = mid; else hi = mid;
      }
      const dt = r[hi].t - r[lo].t, w = (t - r[lo].t) / dt;
      for (let i = 0; i < 3; i++) {
        att[i] = r[lo].v[i] + w * (r[hi].v[i] - r[lo].v[i]);
        rate[i] = (r[hi].v[i] - r[lo].v[i]) / dt;
      }
      return { att, rate };
    }
    for (let i = 0; i < 3; i++) {
      att[i] = this.att[i] + this.rate[i] * t;
      rate[i] = this.rate[i];
    }
    return { att, rate };
  }

  /**
   * A six-degree-of-freedom scenario (rows v = [roll, pitch, yaw, fx, fy, fz (m/s^2), wx, wy,
   * wz (rad/s)], body frame, thesis_lib.data.sea): fill f (g) and w (rad/s) by linear
   * interpolation, as the harness's scenario_imu (gy87.c); outside the rows the base is held
   * at rest. Returns whether it did.
   */
  scenarioImu(t, f, w) {
    const r = this.rows, n = r.length;
    if (this.source !== SRC_SCENARIO || n < 2 || r[0].v.length < 9) return false;
    if (t <= r[0].t || t >= r[n - 1].t) return false;
    let lo = 0, hi = n - 1;
    while (hi - lo > 1) {
      const mid = (lo + hi) >> 1;
      if (r[mid].t <= t) lo = mid; else hi = mid;
    }
    const u = (t - r[lo].t) / (r[hi].t - r[lo].t);
    for (let i = 0; i < 3; i++) {
      f[i] = (r[lo].v[3 + i] + u * (r[hi].v[3 + i] - r[lo].v[3 + i])) / G_M_S2;
      w[i] = r[lo].v[6 + i] + u * (r[hi].v[6 + i] - r[lo].v[6 + i]);
    }
    return true;
  }

  /** The attitude now (rad), for drawing the base. */
  attitudeNow() {
    return this.attitude((this.nowCycles() - this.originCycle) / this.frequency).att;
  }

  /** Raw counts (ax ay az gx gy gz mx my mz) at absolute emulated time t (s). */
  counts(t) {
    const tr = t - this.originCycle / this.frequency;
    const out = new Array(9);
    if (this.source === SRC_COUNTS && this.rows.length > 0) {
      let lo = 0, hi = this.rows.length;
      while (hi - lo > 1) {
        const mid = (lo + hi) >> 1;
        if (this.rows[mid].t <= tr) lo = mid; else hi = mid;
      }
      for (let i = 0; i < 9; i++) out[i] = lround(this.rows[lo].v[i]);
      return out;
    }
    const { att: a, rate: d } = this.attitude(tr);
    const cr = Math.cos(a[0]), sr = Math.sin(a[0]), cp = Math.cos(a[1]), sp = Math.sin(a[1]);
    const cy = Math.cos(a[2]), sy = Math.sin(a[2]);
    const R = [
      [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
      [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
      [-sp, cp * sr, cp * cr],
    ];
    const f = [R[2][0], R[2][1], R[2][2]];
    const w = [d[0] - d[2] * sp, d[1] * cr + d[2] * cp * sr, -d[1] * sr + d[2] * cp * cr];
    this.scenarioImu(tr, f, w); // a 6-DOF scenario: what the ship's motion makes them feel
    const m = [this.magNorm * Math.cos(this.magIncl), 0.0, -this.magNorm * Math.sin(this.magIncl)];
    const b = [0, 0, 0];
    for (let j = 0; j < 3; j++) b[j] = R[0][j] * m[0] + R[1][j] * m[1] + R[2][j] * m[2];
    const [sa, sg, sm] = this.sensorModel === 'datasheet' ? this.datasheetSensor(t, f, w, b)
      : [this.sigmaAcc, this.sigmaGyro, this.sigmaMag];
    const k = Math.floor(t * MPU_RATE_HZ);
    const s = this.seed;
    // counts at the thesis's ranges (FS_SEL = AFS_SEL = 0), not clipped: mpuUpdate scales them
    // to the configured full scale and saturates there (gy87.c)
    out[0] = lround(ACC_K[0] * f[0] + ACC_O[0] + sa * normal(s, 0, k));
    out[1] = lround(ACC_K[1] * f[1] + ACC_O[1] + sa * normal(s, 1, k));
    out[2] = lround(ACC_K[2] * f[2] + ACC_O[2] + sa * normal(s, 2, k));
    for (let i = 0; i < 3; i++) {
      out[3 + i] = lround(HW.HW_GY87_GYRO_COUNTS_PER_RAD_S * w[i] + this.gyroBias[i] + sg * normal(s, 3 + i, k));
    }
    const km = Math.floor(t * 1000.0);
    out[6] = clamp16(MAG_K[0] * b[0] + MAG_O[0] + sm * normal(s, 6, km));
    out[7] = clamp16(MAG_K[1] * b[1] + MAG_O[1] + sm * normal(s, 7, km));
    out[8] = clamp16(MAG_K[2] * b[2] + MAG_O[2] + sm * normal(s, 8, km));
    return out;
  }

  // ---------- HMC5883L
  hmcLatch(t) {
    if (this.faults & FAULT_FREEZE_HMC) {
      if (this.hmcHaveFrozen) return;
      this.hmcHaveFrozen = true;
    } else this.hmcHaveFrozen = false;
    const c = this.counts(t);
    const k = HMC_GAIN[(this.hmc[1] >> 5) & 7] / HMC_GAIN[0];
    const xyz = [c[6], c[7], c[8]];
    for (let i = 0; i < 3; i++) {
      let v = lround(xyz[i] * k);
      if (v < -2048 || v > 2047 || (this.faults & FAULT_MAG_OVERFLOW)) v = -4096;
      this.hmcLatched[i] = v;
    }
    put16(this.hmc, 3, this.hmcLatched[0]);
    put16(this.hmc, 5, this.hmcLatched[2]);
    put16(this.hmc, 7, this.hmcLatched[1]);
    this.hmc[9] |= 0x01;
  }

  hmcUpdate(t) {
    const mode = this.hmc[2] & 3;
    if (mode === 0) {
      const rate = HMC_RATE[(this.hmc[0] >> 2) & 7];
      const k = Math.floor(t * rate);
      if (k !== this.hmcSample) {
        this.hmcSample = k;
        this.hmcLatch(k / rate);
      }
    } else if (this.faults & FAULT_MAG_OVERFLOW) {
      for (let i = 3; i <= 8; i += 2) put16(this.hmc, i, -4096);
    }
  }

  hmcReadNext() {
    const v = this.hmcPtr < 13 ? this.hmc[this.hmcPtr] : 0;
    if (this.hmcPtr === 8) this.hmcPtr = 3;
    else if (++this.hmcPtr > 12) this.hmcPtr = 0;
    return v;
  }

  hmcWriteReg(reg, v, t) {
    if (reg > 2) return;
    this.hmc[reg] = v;
    if (reg === 2) {
      const mode = v & 3;
      if (mode === 1) {
        this.hmcLatch(t);
        this.hmc[2] = (v & ~3) | 3;
      } else if (mode === 0) {
        this.hmcSample = -1;
        this.hmcUpdate(t);
      }
    }
  }

  // ---------- QMC5883L (a clone's magnetometer; the harness's gy87.c)
  qmcLatch(t) {
    if (this.faults & FAULT_FREEZE_HMC) {
      if (this.qmcHaveFrozen) return;
      this.qmcHaveFrozen = true;
    } else this.qmcHaveFrozen = false;
    const c = this.counts(t);
    const k = QMC_LSB[(this.qmc[0x09] >> 4) & 3] / HMC_GAIN[0];
    let ovl = (this.faults & FAULT_MAG_OVERFLOW) !== 0;
    for (let i = 0; i < 3; i++) {
      let v = lround(c[6 + i] * k);
      if (v > 32767 || v < -32768) { ovl = true; v = v > 0 ? 32767 : -32768; }
      this.qmc[2 * i] = v & 0xff; // little-endian
      this.qmc[2 * i + 1] = (v >> 8) & 0xff;
    }
    this.qmc[0x06] = ((this.qmc[0x06] & 0x01) ? 0x04 : 0) | 0x01 | (ovl ? 0x02 : 0);
  }

  qmcUpdate(t) {
    if ((this.qmc[0x09] & 3) !== 1) return;
    const rate = QMC_RATE[(this.qmc[0x09] >> 2) & 3];
    const k = Math.floor(t * rate);
    if (k !== this.qmcSample) {
      this.qmcSample = k;
      this.qmcLatch(k / rate);
    }
  }

  qmcReadNext() {
    const p = this.qmcPtr, v = p < 14 ? this.qmc[p] : 0;
    if (p <= 0x05) this.qmc[0x06] &= ~0x05;
    if ((this.qmc[0x0a] & 0x40) && p === 0x06) this.qmcPtr = 0;
    else this.qmcPtr = (p + 1) % 14;
    return v;
  }

  qmcWriteReg(reg, v, t) {
    if (reg === 0x0a && (v & 0x80)) {
      this.qmc.fill(0);
      this.qmc[0x0d] = 0xff;
      this.qmcSample = -1;
      return;
    }
    if (reg < 0x09 || reg > 0x0b) return;
    this.qmc[reg] = v;
    if (reg === 0x09) {
      this.qmcSample = -1;
      this.qmcUpdate(t);
    }
  }

  // ---------- MPU6050
  mpuAsleep() { return (this.mpu[0x6b] & 0x40) !== 0; }

  mpuBypass() { return (this.mpu[0x37] & 0x02) !== 0 && (this.mpu[0x6a] & 0x20) === 0; }

  mpuUpdate(t) {
    if (this.mpuAsleep()) return;
    if (this.faults & FAULT_FREEZE_MPU) {
      if (this.mpuHaveFrozen) return;
      this.mpuHaveFrozen = true;
    } else this.mpuHaveFrozen = false;
    const c = this.counts(t);
    const afs = (this.mpu[0x1c] >> 3) & 3, fs = (this.mpu[0x1b] >> 3) & 3;
    for (let i = 0; i < 3; i++) put16(this.mpu, 0x3b + 2 * i, clamp16(c[i] / (1 << afs)));
    put16(this.mpu, 0x41, clamp16((25.0 - 36.53) * 340.0));
    for (let i = 0; i < 3; i++) put16(this.mpu, 0x43 + 2 * i, gyroWord(c[3 + i], fs));
    if (this.mpu[0x6a] & 0x20) { // aux I2C master: slaves 0..3 fill EXT_SENS_DATA
      let pos = 0;
      this.hmcUpdate(t);
      for (let s = 0; s < 4 && pos < 24; s++) {
        const addr = this.mpu[0x25 + 3 * s], reg = this.mpu[0x26 + 3 * s], ctrl = this.mpu[0x27 + 3 * s];
        const len = ctrl & 0x0f;
        if (!(ctrl & 0x80) || !(addr & 0x80) || len === 0) continue;
        const buf = new Array(len).fill(0);
        if ((addr & 0x7f) === HMC_ADDR && this.magChip === 'hmc5883l' &&
            !(this.faults & FAULT_NOACK_HMC)) {
          const save = this.hmcPtr;
          this.hmcPtr = reg;
          for (let i = 0; i < len; i++) buf[i] = this.hmcReadNext();
          this.hmcPtr = save;
        }
        if (ctrl & 0x40) {
          for (let i = 0; i + 1 < len; i += 2) { const x = buf[i]; buf[i] = buf[i + 1]; buf[i + 1] = x; }
        }
        for (let i = 0; i < len && pos < 24; i++) this.mpu[0x49 + pos++] = buf[i];
      }
    }
    this.mpu[0x3a] |= 0x01;
  }

  mpuWriteReg(reg, v) {
    if (reg >= 128) return;
    if (reg === 0x75 || (reg >= 0x3a && reg <= 0x60)) return;
    if (reg === 0x6b && (v & 0x80)) {
      this.mpu.fill(0);
      this.mpu[0x6b] = 0x40;
      this.mpu[0x75] = 0x68;
      this.mpuHaveFrozen = false;
      return;
    }
    this.mpu[reg] = v;
  }

  // ---------- bus events (the harness's twi_hook, split by event)
  /** STOP condition. */
  stop() { this.selected = 0; }

  /** START + address byte: returns true for an ACK. */
  connect(a7, read) {
    this.selected = 0;
    const t = this.nowS();
    if (a7 === MPU_ADDR && !(this.faults & FAULT_NOACK_MPU)) {
      this.selected = 1;
      this.mpuFirstWrite = !read;
      if (read) { this.mpuUpdate(t); this.reads++; }
      return true;
    }
    if (a7 === QMC_ADDR && this.magChip === 'qmc5883l' && this.mpuBypass() &&
        !(this.faults & FAULT_NOACK_HMC)) {
      this.selected = 3;
      this.qmcFirstWrite = !read;
      if (read) { this.qmcUpdate(t); this.reads++; }
      return true;
    }
    if (a7 === HMC_ADDR && this.magChip === 'hmc5883l' && this.mpuBypass() &&
        !(this.faults & FAULT_NOACK_HMC)) {
      this.selected = 2;
      this.hmcFirstWrite = !read;
      if (read) { this.hmcUpdate(t); this.reads++; }
      return true;
    }
    return false;
  }

  /** A data byte from the master: returns true for an ACK. */
  write(data) {
    if (!this.selected) return false;
    const t = this.nowS();
    if (this.selected === 1) {
      if (this.mpuFirstWrite) { this.mpuPtr = data & 0x7f; this.mpuFirstWrite = false; }
      else { this.mpuWriteReg(this.mpuPtr, data); this.mpuPtr = (this.mpuPtr + 1) & 0x7f; }
    } else if (this.selected === 3) {
      if (this.qmcFirstWrite) { this.qmcPtr = data % 14; this.qmcFirstWrite = false; }
      else { this.qmcWriteReg(this.qmcPtr, data, t); this.qmcPtr = (this.qmcPtr + 1) % 14; }
    } else if (this.hmcFirstWrite) { this.hmcPtr = data; this.hmcFirstWrite = false; }
    else { this.hmcWriteReg(this.hmcPtr, data, t); if (++this.hmcPtr > 12) this.hmcPtr = 0; }
    return true;
  }

  /** A data byte to the master (null when nobody is selected: nobody drives the bus). */
  read() {
    if (this.selected === 1) {
      const v = this.mpu[this.mpuPtr];
      this.mpuPtr = (this.mpuPtr + 1) & 0x7f;
      return v;
    }
    if (this.selected === 2) return this.hmcReadNext();
    if (this.selected === 3) return this.qmcReadNext();
    return null;
  }
}
