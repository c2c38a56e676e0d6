/*
 * gy87.h - the emulated GY-87 board: an MPU6050 (accelerometer + gyroscope) and an
 * HMC5883L (magnetometer) on the ATmega328P's I2C bus, driven by a base-attitude source.
 *
 * Part of the emulated prototype of the thesis package (see firmware/twin/README.md).
 * The sensor counts are the inverse of the firmware's conditioning (the thesis sketch's,
 * Appendix C, except the gyro's):
 *   AcX = (AX - 200)/16400, AcY = (AY - 200)/16500, AcZ = (AZ + 800)/16600   [g]
 *   GyX = GX/7505.7                                                         [rad/s]
 *   MgX = (MX + 390)/354, MgY = (MY - 302)/365, MgZ = (MZ + 302)/348        [field units]
 * so that the firmware's own equations return the emulated attitude. The gyro counts what a
 * real MPU6050 counts, the datasheet's 131 LSB/(deg/s) at +-250 deg/s (HW_GY87_GYRO_COUNTS_PER_RAD_S),
 * not the sketch's G/2500 (the thesis's erratum, 3.0x the true rate). Other sensors (an ideal
 * one, a clone with other offsets and hard iron) have other gains and offsets (acc_gain,
 * acc_off, mag_gain, mag_off, mag_soft below; twin --acc-offset ...): counts = gain * value +
 * offset per axis, the field first multiplied by mag_soft (soft iron).
 */
#ifndef TWIN_GY87_H
#define TWIN_GY87_H

#include <stdint.h>
#include <simavr/sim_avr.h>

#define MPU_ADDR 0x68
#define HMC_ADDR 0x1E
#define QMC_ADDR 0x0D

/* which magnetometer the board carries (the thesis's HMC5883L or a clone's QMC5883L) */
enum { MAG_HMC5883L = 0, MAG_QMC5883L };

/* where the attitude comes from */
enum { SRC_LIVE = 0, SRC_SCENARIO, SRC_COUNTS };

/* sensor models: the thesis default (sigmas in counts, --noise) or the datasheets' */
enum { SENSOR_THESIS = 0, SENSOR_DATASHEET };

/* fault flags (bit mask) */
enum {
	FAULT_NOACK_MPU = 1 << 0,	/* MPU6050 does not acknowledge its address */
	FAULT_NOACK_HMC = 1 << 1,	/* HMC5883L does not acknowledge its address */
	FAULT_FREEZE_MPU = 1 << 2,	/* MPU6050 data registers stop updating */
	FAULT_FREEZE_HMC = 1 << 3,	/* HMC5883L data registers stop updating */
	FAULT_MAG_OVERFLOW = 1 << 4,	/* HMC5883L data registers read -4096 */
	/* the MPU6050 holds SDA low (a read cut off mid-byte): nothing on the bus answers; it lets
	 * go after SDA_STUCK_CLOCKS SCL pulses of a bus clear (the fault then clears itself) */
	FAULT_SDA_STUCK = 1 << 5,
	FAULT_SDA_STUCK_HARD = 1 << 6,	/* the same, but no number of SCL pulses frees it */
};

typedef struct {
	double t;			/* s, relative to the last MCU reset */
	double v[9];			/* scenario: roll, pitch, yaw (rad) [, f (m/s^2), w (rad/s)];
					   counts: 9 raw counts */
} traj_row_t;

typedef struct gy87_t {
	avr_t *avr;
	avr_irq_t *twi_in;		/* TWI_IRQ_INPUT: our answers to the master */
	/* attitude source */
	int source;
	double att[3];			/* live attitude roll, pitch, yaw (rad) */
	double rate[3];			/* live Euler rates (rad/s) */
	traj_row_t *rows;
	int nrows;
	int counts_cols;		/* 9 for a counts file */
	int scn_6dof;			/* scenario rows carry fx fy fz (m/s^2) wx wy wz (rad/s) */
	uint64_t origin_cycle;		/* time origin of the source: last reset, load or set */
	/* model parameters */
	uint64_t seed;
	double sigma_acc, sigma_gyro, sigma_mag;	/* counts (at the thesis's ranges) */
	double gyro_bias[3];		/* counts */
	double mag_incl;		/* rad, field inclination (negative: points up, south) */
	double mag_norm;		/* field magnitude in the sketch's conditioned units */
	double acc_gain[3], acc_off[3];	/* counts per g, counts (thesis: 16400 16500 16600; 200 200 -800) */
	double mag_gain[3], mag_off[3];	/* counts per field unit, counts (354 365 348; -390 302 -302) */
	double mag_soft[9];		/* row-major soft-iron matrix on the body field (identity) */
	int faults;
	/* the datasheet sensor model (gy87_datasheet_init; SENSOR_THESIS: none of it) */
	int sensor_model;
	double acc_offset_g[3];		/* accelerometer zero-g offsets, g */
	double hard_iron[3];		/* hull hard iron, field units, body frame */
	double soft_iron[3][3];		/* hull soft iron, b' = S b + h */
	double *rw;			/* gyro bias random walk at knots 0, 1, 2 ... s (rad/s, x3) */
	int64_t rw_n, rw_cap;
	/* MPU6050 */
	uint8_t mpu[128];
	uint8_t mpu_ptr;
	int mpu_sel, mpu_first_write;
	/* HMC5883L */
	uint8_t hmc[13];
	uint8_t hmc_ptr;
	int hmc_sel, hmc_first_write;
	/* QMC5883L (when mag_chip == MAG_QMC5883L): registers 0x00-0x0D */
	int mag_chip;
	uint8_t qmc[14];
	uint8_t qmc_ptr;
	int qmc_first_write;
	int64_t qmc_sample;
	int qmc_have_frozen;
	int16_t hmc_latched[3];		/* X, Y, Z counts of the current measurement */
	int64_t hmc_sample;		/* index of the last continuous-mode sample */
	uint8_t mpu_frozen[14], hmc_frozen[6];
	int mpu_have_frozen, hmc_have_frozen;
	int selected;			/* 0 none, 1 mpu, 2 hmc, 3 qmc */
	uint64_t reads;			/* number of I2C read transactions served */
	/* SDA/SCL as port pins (PC4/PC5), for the bus clear with the TWI disabled */
	avr_irq_t *sda_pin, *scl_pin;
	int sda_clocks;			/* SCL pulses seen since SDA got stuck */
	uint64_t scl_pulses;		/* SCL falling edges driven by the MCU as a port pin */
} gy87_t;

void gy87_init(gy87_t *g, avr_t *avr, uint64_t seed);
void gy87_reset(gy87_t *g);	/* power-on register values (called on MCU reset too) */
/* attitude (rad) and Euler rates (rad/s) at time t (s since the source's origin) */
void gy87_attitude(gy87_t *g, double t, double att[3], double rate[3]);
/* raw counts (ax, ay, az, gx, gy, gz, mx, my, mz) at the thesis's ranges (FS_SEL = AFS_SEL = 0; the
 * MPU6050 channels not clipped: the chip scales them to its configured full scale), at absolute
 * emulated time t (s since the harness started; the source's origin is subtracted) */
void gy87_counts(gy87_t *g, double t, int32_t out[9]);
/* call after changing g->faults: drives the SDA pin for the stuck-SDA faults */
void gy87_faults_changed(gy87_t *g);
#define SDA_STUCK_CLOCKS 5
int gy87_load_table(gy87_t *g, const char *path, int source, char *err, int errlen);
/* select the datasheet sensor model (noise densities, gyro bias walk and, unless calibrated,
 * seeded accelerometer offsets and hull iron); after gy87_init and any --inclination */
void gy87_datasheet_init(gy87_t *g, int calibrated);

#endif
