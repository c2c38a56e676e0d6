/*
 * gy87.c - emulated MPU6050 + HMC5883L on simavr's TWI bus (see gy87.h).
 *
 * Register behaviour modelled (from the public datasheets):
 *   MPU6050: WHO_AM_I (0x75) = 0x68; PWR_MGMT_1 (0x6B) resets to 0x40 (asleep, data stays 0);
 *   bit 7 of PWR_MGMT_1 resets the registers; 14 data bytes from 0x3B (accel XYZ, temperature,
 *   gyro XYZ, big-endian int16), ranges from ACCEL_CONFIG/GYRO_CONFIG bits 4:3; INT_PIN_CFG
 *   (0x37) bit 1 = bypass, which puts the HMC5883L on the main bus while USER_CTRL (0x6A) bit 5
 *   (I2C master) is clear; in master mode slaves 0-3 (0x25..0x2F) reading the HMC5883L fill
 *   EXT_SENS_DATA from 0x49 (the thesis sketch's own set-up, Appendix C).
 *   HMC5883L: CRA (rate bits 4:2), CRB (gain bits 7:5), mode (0 continuous, 1 single, then idle),
 *   data registers 3-8 in X, Z, Y order, status 9, identification 10-12 = "H43"; a value out
 *   of the 12-bit range reads -4096.
 *   QMC5883L (a clone's magnetometer, instead of the HMC5883L): data X, Y, Z little-endian at
 *   0x00-0x05, status 0x06 (bit 0 DRDY, cleared by a data read; bit 1 overflow), control 1 at
 *   0x09 (MODE 00 standby / 01 continuous, ODR 10/50/100/200 Hz, RNG +-2 G = 12000 LSB/G or
 *   +-8 G = 3000 LSB/G), control 2 at 0x0A (bit 7 soft reset, bit 6 pointer roll-over 0x00-0x06),
 *   SET/RESET period 0x0B, chip id 0x0D = 0xFF; powers up in standby (data 0).
 * The register pointer survives a repeated start. Data are sampled when a read transaction
 * starts, from a deterministic, seeded noise model indexed by emulated time.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <simavr/avr_ioport.h>
#include <simavr/avr_twi.h>
#include <simavr/sim_irq.h>
#include <simavr/sim_io.h>
#include "gy87.h"
#include "hw_facts.h"	/* the GY-87 model's one definition (firmware/hardware.json) */

#define MPU_RATE_HZ HW_GY87_MPU_RATE_HZ	/* accelerometer output rate with the DLPF off */
#define G_M_S2 HW_UNITS_STANDARD_GRAVITY_M_S2	/* standard gravity: a scenario's m/s^2 -> g */

static const double HMC_GAIN[8] = HW_HMC5883L_GAIN_LSB_PER_GAUSS;	/* CRB GN 0..7, LSB/G */
static const double HMC_RATE[8] = HW_HMC5883L_RATE_HZ;		/* CRA DO 0..7, Hz */
static const double QMC_RATE[4] = {10, 50, 100, 200};
static const double QMC_LSB[4] = {12000, 3000, 3000, 3000};	/* RNG 00: 2 G, 01: 8 G (1x: reserved) */

/* ---------- deterministic noise: counter-based, so it depends on time, not on call order */
static uint64_t mix64(uint64_t x)
{
	x += 0x9E3779B97F4A7C15ull;
	x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
	x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
	return x ^ (x >> 31);
}

static double normal(uint64_t seed, uint64_t channel, int64_t index)
{
	uint64_t h = mix64(seed ^ mix64(channel * 0x100000001B3ull ^ mix64((uint64_t)index)));
	double u1 = ((h >> 11) + 1.0) / 9007199254740993.0;	/* (0, 1] */
	double u2 = (mix64(h) >> 11) / 9007199254740992.0;
	return sqrt(-2.0 * log(u1)) * cos(2.0 * M_PI * u2);
}

static void sda_force(gy87_t *g);

static double now_s(gy87_t *g)
{
	return (double)g->avr->cycle / (double)g->avr->frequency;
}

/* ---------- attitude sources */
void gy87_attitude(gy87_t *g, double t, double att[3], double rate[3])
{
	if (g->source == SRC_SCENARIO && g->nrows > 0) {
		traj_row_t *r = g->rows;
		int n = g->nrows;
		if (t <= r[0].t || n == 1) {
			for (int i = 0; i < 3; i++) { att[i] = r[0].v[i]; rate[i] = 0; }
			return;
		}
		if (t >= r[n - 1].t) {
			for (int i = 0; i < 3; i++) { att[i] = r[n - 1].v[i]; rate[i] = 0; }
			return;
		}
		int lo = 0, hi = n - 1;		/* r[lo].t <= t < r[hi].t */
		while (hi - lo > 1) {
			int mid = (lo + hi) / 2;
			if (r[mid].t <= t) lo = mid; else hi = mid;
		}
		double dt = r[hi].t - r[lo].t, w = (t - r[lo].t) / dt;
		for (int i = 0; i < 3; i++) {
			att[i] = r[lo].v[i] + w * (r[hi].v[i] - r[lo].v[i]);
			rate[i] = (r[hi].v[i] - r[lo].v[i]) / dt;
		}
		return;
	}
	for (int i = 0; i < 3; i++) {
		att[i] = g->att[i] + g->rate[i] * t;	/* live: t counts from the "set" */
		rate[i] = g->rate[i];
	}
}

/* ---------- a six-degree-of-freedom scenario: the specific force and body rates it carries.
 * Rows of 10 columns (t roll pitch yaw fx fy fz wx wy wz; f in m/s^2 and w in rad/s, body
 * frame, thesis_lib.data.sea) give what the accelerometer and the gyroscope feel, linearly
 * interpolated; before the first and after the last row the base is held (at rest, as the
 * attitude). Returns 1 when f (in g) and w (rad/s) were filled, 0 for a 4-column scenario or
 * any other source (then the caller's "at rest" model applies). */
static int scenario_imu(gy87_t *g, double t, double f[3], double w[3])
{
	if (g->source != SRC_SCENARIO || !g->scn_6dof || g->nrows < 2) return 0;
	traj_row_t *r = g->rows;
	int n = g->nrows;
	if (t <= r[0].t || t >= r[n - 1].t) return 0;
	int lo = 0, hi = n - 1;
	while (hi - lo > 1) {
		int mid = (lo + hi) / 2;
		if (r[mid].t <= t) lo = mid; else hi = mid;
	}
	double u = (t - r[lo].t) / (r[hi].t - r[lo].t);
	for (int i = 0; i < 3; i++) {
		f[i] = (r[lo].v[3 + i] + u * (r[hi].v[3 + i] - r[lo].v[3 + i])) / G_M_S2;
		w[i] = r[lo].v[6 + i] + u * (r[hi].v[6 + i] - r[lo].v[6 + i]);
	}
	return 1;
}

/* ---------- the datasheet sensor model (--sensor-model datasheet; gy87.h, README.md)
 * MPU-6000/MPU-6050 Product Specification rev. 3.4 (section 6.1, 6.2): gyro rate noise density
 * 0.005 deg/s/sqrt(Hz), accelerometer noise density 400 ug/sqrt(Hz), both white; the RMS per
 * sample is density * sqrt(bandwidth of the DLPF set in CONFIG 0x1A: the datasheet's own
 * "0.05 deg/s RMS at 100 Hz"); accelerometer zero-g initial tolerance +-50 mg (X, Y), +-80 mg
 * (Z). HMC5883L datasheet: noise floor 2 mG (one sample; the averaging of CRA bits 6:5 divides
 * it by sqrt(n)). Assumptions (labelled, not datasheet figures): a gyro bias random walk of
 * GYRO_RW deg/s/sqrt(s) on top of the seeded constant bias; a steel hull's hard iron (a seeded
 * body-frame offset of HULL_HARD of the earth's field) and soft iron (I + a seeded symmetric
 * matrix of entries within +-HULL_SOFT). --calibrated leaves the noise and the bias walk but no
 * accelerometer offsets and no hull iron (what a calibration record would remove).
 * The figures are firmware/hardware.json's section gy87_datasheet (hw_facts.h), which the
 * browser's emulator (web/src/gy87.js) reads too: both give the same counts for a seed. */
#define GYRO_ND_DPS HW_GY87_DATASHEET_GYRO_NOISE_DENSITY_DPS	/* deg/s/sqrt(Hz) */
#define ACC_ND_G HW_GY87_DATASHEET_ACC_NOISE_DENSITY_G		/* g/sqrt(Hz) */
#define HMC_NOISE_G HW_GY87_DATASHEET_MAG_NOISE_GAUSS		/* G, one sample */
#define GYRO_RW HW_GY87_DATASHEET_GYRO_BIAS_WALK_DPS_PER_RT_S	/* deg/s/sqrt(s): the bias random walk (assumption) */
#define HULL_HARD HW_GY87_DATASHEET_HULL_HARD_IRON		/* hard-iron offset, fraction of the earth's field */
#define HULL_SOFT HW_GY87_DATASHEET_HULL_SOFT_IRON		/* soft-iron matrix entries, +- */

static double uniform_pm(uint64_t seed, uint64_t channel)	/* [-1, 1), from the seed */
{
	return 2.0 * ((mix64(seed ^ mix64(channel)) >> 11) / 9007199254740992.0) - 1.0;
}

void gy87_datasheet_init(gy87_t *g, int calibrated)
{
	g->sensor_model = SENSOR_DATASHEET;
	static const double acc_tol_g[3] = HW_GY87_DATASHEET_ACC_ZERO_G_TOLERANCE_G;
	double h[3], n = 0;
	for (int i = 0; i < 3; i++) {
		g->acc_offset_g[i] = calibrated ? 0.0 : acc_tol_g[i] * uniform_pm(g->seed, 0xACC0 + i);
		h[i] = uniform_pm(g->seed, 0x4A6D + i);
		n += h[i] * h[i];
	}
	n = sqrt(n) > 1e-9 ? sqrt(n) : 1.0;
	for (int i = 0; i < 3; i++) {
		g->hard_iron[i] = calibrated ? 0.0 : HULL_HARD * g->mag_norm * h[i] / n;
		for (int j = 0; j < 3; j++) g->soft_iron[i][j] = i == j;
	}
	if (!calibrated)
		for (int i = 0; i < 3; i++)
			for (int j = i; j < 3; j++) {
				double e = HULL_SOFT * uniform_pm(g->seed, 0x5F10 + 3 * i + j);
				g->soft_iron[i][j] += e;
				if (j != i) g->soft_iron[j][i] += e;
			}
	free(g->rw);
	g->rw = NULL;
	g->rw_n = g->rw_cap = 0;
}

/* the bias random walk at time t: a step every second (knots, kept in a growing table so any
 * time can be asked again), linear between them; a function of the seed and of time only */
static double walk_knot(gy87_t *g, int64_t k, int i)
{
	while (g->rw_n <= k) {
		if (g->rw_n == g->rw_cap) {
			g->rw_cap = g->rw_cap ? 2 * g->rw_cap : 1024;
			g->rw = realloc(g->rw, (size_t)g->rw_cap * 3 * sizeof *g->rw);
		}
		int64_t n = g->rw_n;
		for (int j = 0; j < 3; j++)
			g->rw[3 * n + j] = n == 0 ? 0.0 : g->rw[3 * (n - 1) + j]
				+ GYRO_RW * M_PI / 180.0 * normal(g->seed ^ 0x7A1Cull, 12 + j, n);
		g->rw_n++;
	}
	return g->rw[3 * k + i];
}

static void gyro_walk(gy87_t *g, double t, double out[3])
{
	if (!(t > 0)) t = 0;
	int64_t k = (int64_t)floor(t);
	double u = t - (double)k;
	for (int i = 0; i < 3; i++) {
		double a = walk_knot(g, k, i), b = walk_knot(g, k + 1, i);
		out[i] = a + u * (b - a);
	}
}

/* apply the datasheet model to the noise-free f (g), w (rad/s), b (field units) at time t and
 * give the white-noise sigmas in counts (accel, gyro, mag) */
static void datasheet_sensor(gy87_t *g, double t, double f[3], double w[3], double b[3],
			     double sig[3])
{
	static const double acc_bw[8] = HW_GY87_DATASHEET_ACC_DLPF_BANDWIDTH_HZ;
	static const double gyro_bw[8] = HW_GY87_DATASHEET_GYRO_DLPF_BANDWIDTH_HZ;
	int dlpf = g->mpu[0x1A] & 7;
	double walk[3], bb[3];
	gyro_walk(g, t, walk);
	for (int i = 0; i < 3; i++) {
		f[i] += g->acc_offset_g[i];
		w[i] += walk[i];
	}
	for (int i = 0; i < 3; i++)
		bb[i] = g->soft_iron[i][0] * b[0] + g->soft_iron[i][1] * b[1] + g->soft_iron[i][2] * b[2]
			+ g->hard_iron[i];
	for (int i = 0; i < 3; i++) b[i] = bb[i];
	int navg = 1 << ((g->hmc[0] >> 5) & 3);
	sig[0] = HW_GY87_ACC_COUNTS_PER_G_Y * ACC_ND_G * sqrt(acc_bw[dlpf]);
	sig[1] = HW_GY87_GYRO_COUNTS_PER_RAD_S * GYRO_ND_DPS * M_PI / 180.0 * sqrt(gyro_bw[dlpf]);
	/* the model's field unit in gauss: 354 counts at the thesis's gain (1370/G) */
	double field_unit_g = HW_GY87_MAG_COUNTS_PER_UNIT_X / HMC_GAIN[0];
	sig[2] = HW_GY87_DATASHEET_MAG_NOISE_COUNTS_PER_UNIT * HMC_NOISE_G / field_unit_g / sqrt((double)navg);
}

static int32_t clamp16(double v)
{
	long r = lround(v);
	return r > 32767 ? 32767 : r < -32768 ? -32768 : (int32_t)r;
}

/* The gyro word at FS_SEL fs of a count at the thesis's range: count / 2^fs, and the full-scale
 * word beyond the datasheet's full scale of that range (firmware/hardware.json "mpu6050"). The
 * emulated gyro counts a real chip's 7505.7 per rad/s at FS_SEL 0 (131 LSB/(deg/s)), so the
 * full scale is a word of about 32750; the test keeps the clip at the datasheet's full scale
 * whatever the sensitivity. */
static int32_t gyro_word(int32_t count, int fs)
{
	static const double fs_dps[4] = HW_MPU6050_GYRO_FULL_SCALE_DPS;
	double lim = fs_dps[fs] * M_PI / 180.0 * HW_GY87_GYRO_COUNTS_PER_RAD_S;
	if (count > lim) return 32767;
	if (count < -lim) return -32768;
	return clamp16(count / (double)(1 << fs));
}

void gy87_counts(gy87_t *g, double t, int32_t out[9])
{
	double tr = t - (double)g->origin_cycle / (double)g->avr->frequency;
	if (g->source == SRC_COUNTS && g->nrows > 0) {
		int lo = 0, hi = g->nrows;
		while (hi - lo > 1) {		/* last row with row.t <= t (sample and hold) */
			int mid = (lo + hi) / 2;
			if (g->rows[mid].t <= tr) lo = mid; else hi = mid;
		}
		for (int i = 0; i < 9; i++)
			out[i] = (int32_t)lround(g->rows[lo].v[i]);
		return;
	}
	double a[3], d[3];
	gy87_attitude(g, tr, a, d);
	double cr = cos(a[0]), sr = sin(a[0]), cp = cos(a[1]), sp = sin(a[1]);
	double cy = cos(a[2]), sy = sin(a[2]);
	/* R = Rz(yaw) Ry(pitch) Rx(roll), body -> world (x north, y west, z up). Body vectors
	 * are R^T times the world vectors. */
	double R[3][3] = {
		{cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr},
		{sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr},
		{-sp, cp * sr, cp * cr},
	};
	/* specific force of a body at rest: +1 g up */
	double f[3] = {R[2][0], R[2][1], R[2][2]};
	/* body angular velocity from the ZYX Euler rates */
	double w[3] = {
		d[0] - d[2] * sp,
		d[1] * cr + d[2] * cp * sr,
		-d[1] * sr + d[2] * cp * cr,
	};
	scenario_imu(g, tr, f, w);	/* a 6-DOF scenario: what the ship's motion makes them feel */
	/* field: magnetic north along x, inclination mag_incl below the horizon */
	double m[3] = {g->mag_norm * cos(g->mag_incl), 0.0, -g->mag_norm * sin(g->mag_incl)};
	double b[3];
	for (int j = 0; j < 3; j++)
		b[j] = R[0][j] * m[0] + R[1][j] * m[1] + R[2][j] * m[2];
	double sig[3] = {g->sigma_acc, g->sigma_gyro, g->sigma_mag};
	if (g->sensor_model == SENSOR_DATASHEET)
		datasheet_sensor(g, t, f, w, b, sig);
	int64_t k = (int64_t)floor(t * MPU_RATE_HZ);
	uint64_t s = g->seed;
	/* counts at the thesis's ranges (FS_SEL = AFS_SEL = 0), not clipped: mpu_update scales
	 * them to the configured full scale and saturates there */
	for (int i = 0; i < 3; i++)
		out[i] = (int32_t)lround(g->acc_gain[i] * f[i] + g->acc_off[i] + sig[0] * normal(s, i, k));
	for (int i = 0; i < 3; i++)
		out[3 + i] = (int32_t)lround(HW_GY87_GYRO_COUNTS_PER_RAD_S * w[i] + g->gyro_bias[i] + sig[1] * normal(s, 3 + i, k));
	/* the magnetometer has its own sample clock: index by its sample instant */
	int64_t km = (int64_t)floor(t * 1000.0);
	for (int i = 0; i < 3; i++) {
		const double *row = g->mag_soft + 3 * i;
		double bs = row[0] * b[0] + row[1] * b[1] + row[2] * b[2];
		out[6 + i] = clamp16(g->mag_gain[i] * bs + g->mag_off[i] + sig[2] * normal(s, 6 + i, km));
	}
}

/* ---------- register files */
static void put16(uint8_t *p, int32_t v)
{
	p[0] = (uint8_t)((v >> 8) & 0xFF);
	p[1] = (uint8_t)(v & 0xFF);
}

void gy87_reset(gy87_t *g)
{
	memset(g->mpu, 0, sizeof g->mpu);
	g->mpu[0x6B] = 0x40;		/* PWR_MGMT_1: SLEEP */
	g->mpu[0x75] = 0x68;		/* WHO_AM_I */
	g->mpu_ptr = 0;
	memset(g->hmc, 0, sizeof g->hmc);
	g->hmc[0] = 0x10;		/* CRA: 15 Hz, 1 sample averaged */
	g->hmc[1] = 0x20;		/* CRB: gain 1090 LSB/G */
	g->hmc[2] = 0x03;		/* mode: idle after the power-on single measurement */
	g->hmc[9] = 0x00;
	g->hmc[10] = 'H'; g->hmc[11] = '4'; g->hmc[12] = '3';
	g->hmc_ptr = 0;
	g->hmc_sample = -1;
	memset(g->qmc, 0, sizeof g->qmc);
	g->qmc[0x0D] = 0xFF;		/* chip id */
	g->qmc_ptr = 0;
	g->qmc_sample = -1;
	g->qmc_have_frozen = 0;
	g->mpu_have_frozen = g->hmc_have_frozen = 0;
	g->selected = 0;
	if (g->avr) sda_force(g);	/* the sensors keep power over an MCU reset: so does SDA */
}

/* write the HMC5883L data registers from counts at the thesis's gain (1370 LSB/G) */
static void hmc_latch(gy87_t *g, double t)
{
	if (g->faults & FAULT_FREEZE_HMC) {
		if (g->hmc_have_frozen) return;
		g->hmc_have_frozen = 1;
	} else
		g->hmc_have_frozen = 0;
	int32_t c[9];
	gy87_counts(g, t, c);
	double k = HMC_GAIN[(g->hmc[1] >> 5) & 7] / HMC_GAIN[0];
	int32_t xyz[3] = {c[6], c[7], c[8]};
	for (int i = 0; i < 3; i++) {
		long v = lround(xyz[i] * k);
		if (v < -2048 || v > 2047 || (g->faults & FAULT_MAG_OVERFLOW))
			v = -4096;
		g->hmc_latched[i] = (int16_t)v;
	}
	put16(&g->hmc[3], g->hmc_latched[0]);	/* X */
	put16(&g->hmc[5], g->hmc_latched[2]);	/* Z */
	put16(&g->hmc[7], g->hmc_latched[1]);	/* Y */
	g->hmc[9] |= 0x01;			/* RDY */
}

/* bring the HMC5883L data up to date with its sample clock at time t */
static void hmc_update(gy87_t *g, double t)
{
	int mode = g->hmc[2] & 3;
	if (mode == 0) {
		double rate = HMC_RATE[(g->hmc[0] >> 2) & 7];
		int64_t k = (int64_t)floor(t * rate);
		if (k != g->hmc_sample) {
			g->hmc_sample = k;
			hmc_latch(g, k / rate);
		}
	} else if (g->faults & FAULT_MAG_OVERFLOW) {
		for (int i = 3; i <= 8; i += 2) put16(&g->hmc[i], -4096);
	}
}

static uint8_t hmc_read_next(gy87_t *g)
{
	uint8_t v = g->hmc_ptr < 13 ? g->hmc[g->hmc_ptr] : 0;
	if (g->hmc_ptr == 8) g->hmc_ptr = 3;		/* data registers wrap 8 -> 3 */
	else if (++g->hmc_ptr > 12) g->hmc_ptr = 0;
	return v;
}

static void hmc_write_reg(gy87_t *g, uint8_t reg, uint8_t v, double t)
{
	if (reg > 2) return;				/* read-only */
	g->hmc[reg] = v;
	if (reg == 2) {
		int mode = v & 3;
		if (mode == 1) {			/* single measurement, then idle */
			hmc_latch(g, t);
			g->hmc[2] = (v & ~3) | 3;
		} else if (mode == 0) {
			g->hmc_sample = -1;
			hmc_update(g, t);
		}
	}
}

/* ---------- QMC5883L */
/* write the QMC5883L data registers from the counts (HMC5883L units at gain 1370) */
static void qmc_latch(gy87_t *g, double t)
{
	if (g->faults & FAULT_FREEZE_HMC) {
		if (g->qmc_have_frozen) return;
		g->qmc_have_frozen = 1;
	} else
		g->qmc_have_frozen = 0;
	int32_t c[9];
	gy87_counts(g, t, c);
	double k = QMC_LSB[(g->qmc[0x09] >> 4) & 3] / HMC_GAIN[0];
	int ovl = (g->faults & FAULT_MAG_OVERFLOW) != 0;
	for (int i = 0; i < 3; i++) {
		long v = lround(c[6 + i] * k);
		if (v > 32767 || v < -32768) { ovl = 1; v = v > 0 ? 32767 : -32768; }
		g->qmc[2 * i] = (uint8_t)(v & 0xFF);		/* little-endian */
		g->qmc[2 * i + 1] = (uint8_t)((v >> 8) & 0xFF);
	}
	g->qmc[0x06] = (uint8_t)((g->qmc[0x06] & 0x01 ? 0x04 : 0) | 0x01 | (ovl ? 0x02 : 0));
}

static void qmc_update(gy87_t *g, double t)
{
	if ((g->qmc[0x09] & 3) != 1) return;		/* standby: data hold */
	double rate = QMC_RATE[(g->qmc[0x09] >> 2) & 3];
	int64_t k = (int64_t)floor(t * rate);
	if (k != g->qmc_sample) {
		g->qmc_sample = k;
		qmc_latch(g, k / rate);
	}
}

static uint8_t qmc_read_next(gy87_t *g)
{
	uint8_t p = g->qmc_ptr, v = p < 14 ? g->qmc[p] : 0;
	if (p <= 0x05) g->qmc[0x06] &= (uint8_t)~0x05;	/* a data read clears DRDY and DOR */
	if ((g->qmc[0x0A] & 0x40) && p == 0x06) g->qmc_ptr = 0;	/* roll-over */
	else g->qmc_ptr = (uint8_t)((p + 1) % 14);
	return v;
}

static void qmc_write_reg(gy87_t *g, uint8_t reg, uint8_t v, double t)
{
	if (reg == 0x0A && (v & 0x80)) {		/* soft reset */
		memset(g->qmc, 0, sizeof g->qmc);
		g->qmc[0x0D] = 0xFF;
		g->qmc_sample = -1;
		return;
	}
	if (reg < 0x09 || reg > 0x0B) return;		/* read-only */
	g->qmc[reg] = v;
	if (reg == 0x09) {
		g->qmc_sample = -1;
		qmc_update(g, t);
	}
}

static int mpu_asleep(gy87_t *g) { return (g->mpu[0x6B] & 0x40) != 0; }
static int mpu_bypass(gy87_t *g) { return (g->mpu[0x37] & 0x02) && !(g->mpu[0x6A] & 0x20); }

/* refresh 0x3B..0x48 and the external sensor data from the current sample */
static void mpu_update(gy87_t *g, double t)
{
	if (mpu_asleep(g)) return;			/* data registers hold their values */
	if (g->faults & FAULT_FREEZE_MPU) {
		if (g->mpu_have_frozen) return;
		g->mpu_have_frozen = 1;
	} else
		g->mpu_have_frozen = 0;
	int32_t c[9];
	gy87_counts(g, t, c);
	int afs = (g->mpu[0x1C] >> 3) & 3, fs = (g->mpu[0x1B] >> 3) & 3;
	for (int i = 0; i < 3; i++)
		put16(&g->mpu[0x3B + 2 * i], clamp16(c[i] / (double)(1 << afs)));
	put16(&g->mpu[0x41], clamp16((25.0 - 36.53) * 340.0));	/* 25 degC */
	for (int i = 0; i < 3; i++)
		put16(&g->mpu[0x43 + 2 * i], gyro_word(c[3 + i], fs));
	/* I2C master: slaves 0..3 reading the magnetometer into EXT_SENS_DATA_00.. */
	if (g->mpu[0x6A] & 0x20) {
		int pos = 0;
		hmc_update(g, t);
		for (int s = 0; s < 4 && pos < 24; s++) {
			uint8_t addr = g->mpu[0x25 + 3 * s], reg = g->mpu[0x26 + 3 * s];
			uint8_t ctrl = g->mpu[0x27 + 3 * s];
			int len = ctrl & 0x0F;
			if (!(ctrl & 0x80) || !(addr & 0x80) || len == 0) continue;
			uint8_t buf[16];
			for (int i = 0; i < len; i++) buf[i] = 0;
			if ((addr & 0x7F) == HMC_ADDR && g->mag_chip == MAG_HMC5883L &&
			    !(g->faults & FAULT_NOACK_HMC)) {
				uint8_t save = g->hmc_ptr;
				g->hmc_ptr = reg;
				for (int i = 0; i < len; i++) buf[i] = hmc_read_next(g);
				g->hmc_ptr = save;
			}
			if (ctrl & 0x40)		/* BYTE_SW */
				for (int i = 0; i + 1 < len; i += 2) {
					uint8_t x = buf[i]; buf[i] = buf[i + 1]; buf[i + 1] = x;
				}
			for (int i = 0; i < len && pos < 24; i++)
				g->mpu[0x49 + pos++] = buf[i];
		}
	}
	g->mpu[0x3A] |= 0x01;				/* DATA_RDY_INT */
}

static void mpu_write_reg(gy87_t *g, uint8_t reg, uint8_t v)
{
	if (reg >= 128) return;
	if (reg == 0x75 || (reg >= 0x3A && reg <= 0x60)) return;	/* read-only */
	if (reg == 0x6B && (v & 0x80)) {		/* DEVICE_RESET */
		memset(g->mpu, 0, sizeof g->mpu);
		g->mpu[0x6B] = 0x40;
		g->mpu[0x75] = 0x68;
		g->mpu_have_frozen = 0;
		return;
	}
	g->mpu[reg] = v;
}

/* ---------- SDA and SCL as port pins (the MCU's bus clear, PROTOCOL.md "Sensors") */
#define PINC_ADDR 0x26
#define SDA_BIT 0x10

static int sda_stuck(gy87_t *g) { return (g->faults & (FAULT_SDA_STUCK | FAULT_SDA_STUCK_HARD)) != 0; }

/* the wired-AND line: low while the slave holds it; the pull-ups raise it otherwise */
static void sda_force(gy87_t *g)
{
	if (sda_stuck(g)) g->avr->data[PINC_ADDR] &= (uint8_t)~SDA_BIT;
	else g->avr->data[PINC_ADDR] |= SDA_BIT;
}

/* after simavr's own pin update, one cycle later: the slave's drive wins over a pull-up */
static avr_cycle_count_t sda_timer(struct avr_t *avr, avr_cycle_count_t when, void *param)
{
	(void)avr; (void)when;
	gy87_t *g = param;
	if (sda_stuck(g)) sda_force(g);
	return 0;
}

static void sda_hook(struct avr_irq_t *irq, uint32_t value, void *param)
{
	(void)irq; (void)value;
	gy87_t *g = param;
	if (sda_stuck(g)) avr_cycle_timer_register(g->avr, 1, sda_timer, g);
}

static void scl_hook(struct avr_irq_t *irq, uint32_t value, void *param)
{
	(void)irq;
	gy87_t *g = param;
	if (value & 1) return;
	g->scl_pulses++;
	if (!sda_stuck(g)) return;
	if ((g->faults & FAULT_SDA_STUCK) && !(g->faults & FAULT_SDA_STUCK_HARD) &&
	    ++g->sda_clocks >= SDA_STUCK_CLOCKS) {
		g->faults &= ~FAULT_SDA_STUCK;	/* clocked out: the slave lets go */
		g->avr->data[PINC_ADDR] |= SDA_BIT;
	}
}

void gy87_faults_changed(gy87_t *g)
{
	g->sda_clocks = 0;
	sda_force(g);
}

/* ---------- the bus */
static void ack(gy87_t *g, uint8_t addr)
{
	avr_raise_irq(g->twi_in, avr_twi_irq_msg(TWI_COND_ACK, addr, 1));
}

static void twi_hook(struct avr_irq_t *irq, uint32_t value, void *param)
{
	(void)irq;
	gy87_t *g = param;
	avr_twi_msg_irq_t m;
	m.u.v = value;
	uint8_t msg = m.u.twi.msg, addr = m.u.twi.addr, data = m.u.twi.data;
	double t = now_s(g);

	if (msg & TWI_COND_STOP) {
		g->selected = 0;
	}
	if (msg & TWI_COND_START) {
		g->selected = 0;
		if (sda_stuck(g)) return;		/* SDA held low: nobody can be addressed */
		uint8_t a7 = addr >> 1;
		int rd = addr & 1;
		if (a7 == MPU_ADDR && !(g->faults & FAULT_NOACK_MPU)) {
			g->selected = 1;
			g->mpu_first_write = !rd;
			if (rd) { mpu_update(g, t); g->reads++; }
			ack(g, addr);
		} else if (a7 == QMC_ADDR && g->mag_chip == MAG_QMC5883L && mpu_bypass(g) &&
			   !(g->faults & FAULT_NOACK_HMC)) {
			g->selected = 3;
			g->qmc_first_write = !rd;
			if (rd) { qmc_update(g, t); g->reads++; }
			ack(g, addr);
		} else if (a7 == HMC_ADDR && g->mag_chip == MAG_HMC5883L && mpu_bypass(g) &&
			   !(g->faults & FAULT_NOACK_HMC)) {
			g->selected = 2;
			g->hmc_first_write = !rd;
			if (rd) { hmc_update(g, t); g->reads++; }
			ack(g, addr);
		}
		return;
	}
	if (!g->selected) return;
	if (msg & TWI_COND_WRITE) {
		ack(g, addr);
		if (g->selected == 1) {
			if (g->mpu_first_write) { g->mpu_ptr = data & 0x7F; g->mpu_first_write = 0; }
			else { mpu_write_reg(g, g->mpu_ptr, data); g->mpu_ptr = (g->mpu_ptr + 1) & 0x7F; }
		} else if (g->selected == 3) {
			if (g->qmc_first_write) { g->qmc_ptr = data % 14; g->qmc_first_write = 0; }
			else { qmc_write_reg(g, g->qmc_ptr, data, t); g->qmc_ptr = (uint8_t)((g->qmc_ptr + 1) % 14); }
		} else {
			if (g->hmc_first_write) { g->hmc_ptr = data; g->hmc_first_write = 0; }
			else { hmc_write_reg(g, g->hmc_ptr, data, t); if (++g->hmc_ptr > 12) g->hmc_ptr = 0; }
		}
	}
	if (msg & TWI_COND_READ) {
		uint8_t v;
		if (g->selected == 1) {
			v = g->mpu[g->mpu_ptr];
			g->mpu_ptr = (g->mpu_ptr + 1) & 0x7F;
		} else if (g->selected == 3)
			v = qmc_read_next(g);
		else
			v = hmc_read_next(g);
		avr_raise_irq(g->twi_in, avr_twi_irq_msg(TWI_COND_READ, addr, v));
	}
}

void gy87_init(gy87_t *g, avr_t *avr, uint64_t seed)
{
	memset(g, 0, sizeof *g);
	g->avr = avr;
	g->seed = seed;
	g->sigma_acc = HW_GY87_NOISE_ACC_COUNTS;		/* counts: ~0.0037 g */
	g->sigma_gyro = HW_GY87_NOISE_GYRO_COUNTS;		/* counts: ~0.0016 rad/s (0.092 deg/s) */
	g->sigma_mag = HW_GY87_NOISE_MAG_COUNTS;		/* counts: ~0.008 of the field */
	g->mag_incl = HW_GY87_FIELD_INCLINATION_DEG * M_PI / 180.0;	/* Juiz de Fora, approximately: field points up */
	g->mag_norm = 1.0;
	{	/* the thesis's sensors: the inverse of the sketch's conditioning (gy87.h) */
		/* the thesis's board (firmware/hardware.json): the inverse of the sketch's conditioning */
		static const double ag[3] = HW_GY87_ACC_COUNTS_PER_G, ao[3] = HW_GY87_ACC_OFFSET_COUNTS;
		static const double mg[3] = HW_GY87_MAG_COUNTS_PER_UNIT, mo[3] = HW_GY87_MAG_OFFSET_COUNTS;
		for (int i = 0; i < 3; i++) {
			g->acc_gain[i] = ag[i]; g->acc_off[i] = ao[i];
			g->mag_gain[i] = mg[i]; g->mag_off[i] = mo[i];
			for (int j = 0; j < 3; j++) g->mag_soft[3 * i + j] = i == j;
		}
	}
	for (int i = 0; i < 3; i++)	/* seeded constant gyro bias, up to +-60 counts */
		g->gyro_bias[i] = round(HW_GY87_GYRO_BIAS_MAX_COUNTS * (2.0 * ((mix64(seed ^ (0xB1A5ull + i)) >> 11)
					/ 9007199254740992.0) - 1.0));
	g->twi_in = avr_io_getirq(avr, AVR_IOCTL_TWI_GETIRQ(0), TWI_IRQ_INPUT);
	avr_irq_register_notify(avr_io_getirq(avr, AVR_IOCTL_TWI_GETIRQ(0), TWI_IRQ_OUTPUT),
				twi_hook, g);
	g->sda_pin = avr_io_getirq(avr, AVR_IOCTL_IOPORT_GETIRQ('C'), IOPORT_IRQ_PIN4);
	g->scl_pin = avr_io_getirq(avr, AVR_IOCTL_IOPORT_GETIRQ('C'), IOPORT_IRQ_PIN5);
	avr_irq_register_notify(g->sda_pin, sda_hook, g);
	avr_irq_register_notify(g->scl_pin, scl_hook, g);
	gy87_reset(g);
}

int gy87_load_table(gy87_t *g, const char *path, int source, char *err, int errlen)
{
	FILE *f = fopen(path, "r");
	if (!f) { snprintf(err, errlen, "%s: cannot open", path); return -1; }
	int want = source == SRC_COUNTS ? 10 : 4, cap = 256, n = 0, line = 0;
	traj_row_t *rows = malloc(cap * sizeof *rows);
	char buf[1024];
	while (fgets(buf, sizeof buf, f)) {
		line++;
		char *p = buf;
		while (*p == ' ' || *p == '\t') p++;
		if (*p == '#' || *p == '\n' || *p == '\r' || *p == 0) continue;
		double v[10];
		int k = 0;
		char *end;
		while (k < 10) {
			while (*p == ' ' || *p == '\t' || *p == ',') p++;
			if (*p == '\n' || *p == '\r' || *p == 0) break;
			v[k] = strtod(p, &end);
			if (end == p || !isfinite(v[k])) {	/* nan, inf: refused, not played */
				snprintf(err, errlen, "%s:%d: field %d is not a %snumber", path, line, k + 1,
					 end == p ? "" : "finite ");
				fclose(f); free(rows); return -1;
			}
			p = end; k++;
		}
		if (source == SRC_SCENARIO && n == 0 && (k == 4 || k == 10))
			want = k;	/* the first row fixes the format: 4 or 10 (6-DOF) columns */
		if (k != want) {
			snprintf(err, errlen, "%s:%d: expected %d columns (%s), found %d", path, line, want,
				 source == SRC_COUNTS ? "t ax ay az gx gy gz mx my mz"
				 : want == 10 ? "t roll pitch yaw (s, degrees) fx fy fz (m/s^2) wx wy wz (rad/s)"
				 : "t roll pitch yaw (s, degrees), or 10 with fx fy fz wx wy wz", k);
			fclose(f); free(rows); return -1;
		}
		if (n > 0 && v[0] <= rows[n - 1].t) {
			snprintf(err, errlen, "%s:%d: time %g does not increase", path, line, v[0]);
			fclose(f); free(rows); return -1;
		}
		if (n == cap) { cap *= 2; rows = realloc(rows, cap * sizeof *rows); }
		rows[n].t = v[0];
		for (int i = 1; i < want; i++)	/* scenario: degrees -> rad; f, w as given */
			rows[n].v[i - 1] = source == SRC_COUNTS || i > 3 ? v[i] : v[i] * M_PI / 180.0;
		n++;
	}
	fclose(f);
	if (n == 0) { snprintf(err, errlen, "%s: no data rows", path); free(rows); return -1; }
	free(g->rows);
	g->rows = rows;
	g->nrows = n;
	g->source = source;
	g->scn_6dof = source == SRC_SCENARIO && want == 10;
	return 0;
}
