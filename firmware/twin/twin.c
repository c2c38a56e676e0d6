/*
 * twin.c - the emulated prototype: the firmware's real ELF on an emulated ATmega328P
 * (simavr, 16 MHz) with an emulated GY-87 on its I2C bus, its UART bridged to a
 * pseudo-terminal, its three servo pulse trains decoded into joint angles.
 *
 *   twin [options] firmware.elf
 *
 * Channels
 *   serial   a pty; its slave path is printed as "pty PATH" on the control output. Opening it
 *            resets the MCU (as a UNO's DTR does) after --boot-ms of wall time.
 *   control  commands on stdin, one per line; replies ("ok ...", "err ...") and events
 *            ("event ...") on stdout. simavr's own messages go to stderr.
 *
 * Commands (angles in degrees, rates in deg/s, times in s)
 *   set R P Y [dR dP dY]   live base attitude (roll, pitch, yaw), optionally ramping
 *   scenario FILE          play "t roll pitch yaw" rows from now (linear interpolation); rows
 *                          of 10 columns add "fx fy fz" (m/s^2) "wx wy wz" (rad/s), body frame:
 *                          the accelerometer and gyroscope read those (six degrees of freedom)
 *   counts FILE            replay raw counts "t ax ay az gx gy gz mx my mz" from now
 *   fault NAME on|off      noack-mpu, noack-hmc, freeze-mpu, freeze-hmc, mag-overflow,
 *                          sda-stuck, sda-stuck-hard
 *   fault clear
 *   attitude               the emulated attitude now
 *   time                   emulated time, cycles, wall time
 *   servo                  last decoded pulse of each servo, and the median of the last 5
 *   target YAW ELEV | off  the pointing target of the true error (Table 6 convention: yaw_e
 *                          about z up, elevation above the horizon, degrees)
 *   truth                  actual joint angles of the HS-422 models (servo_model.h), their
 *                          commands, the true base attitude, the arm's actual pointing (FK of
 *                          the actual joints on the true base) and its angle to the target
 *   eeprom ADDR [VALUE]    read (or write) one byte of the MCU's EEPROM (kept across resets)
 *   profile [reset]        cycles per GPIOR0 phase marker and per loop iteration
 *   stats                  bus and UART counters
 *   gyrocompass HZ [NOISE [BIAS]] | off
 *                          (issue 19) a ship's gyrocompass on the serial line: NMEA 0183
 *                          "$HEHDT,<deg>,T*hh" sentences of the true heading (-yaw, degrees
 *                          clockwise from north) plus BIAS and white noise of NOISE degrees
 *                          RMS (seeded), HZ per second; a sentence waits while a host line is
 *                          partly received, so neither is spliced into the other
 *   run S [N] [nl]         (--lockstep) advance S emulated seconds, reply when done with the
 *                          pty byte counts (tx = sent to the host); first wait until N host
 *                          bytes have arrived (so that they land at the same cycle every time;
 *                          "err run: only ..." if they do not within --lockstep-wait s; the
 *                          host bytes wait in a ring that grows to 4 MiB, bytes beyond it are
 *                          counted as arrived and reported as undelivered=, never waited for);
 *                          with "nl", end the run early right after the MCU sends a '\n'
 *                          (the host sees a reply line when it is complete, in one round trip)
 *   stack [reset]          lowest SP since the application started (the stack's high-water
 *                          mark; SP is read after every instruction)
 *   boot                   the bootloader's state and counters (--bootloader, boot.h)
 *   reset                  reset the MCU now (an external reset: with --bootloader, into it)
 *   quit
 *
 * Options: see usage() below.
 */
#define _GNU_SOURCE
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <poll.h>
#include <pty.h>
#include <signal.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/inotify.h>
#include <sys/prctl.h>
#include <termios.h>
#include <time.h>
#include <unistd.h>

#include <simavr/sim_avr.h>
#include <simavr/sim_elf.h>
#include <simavr/sim_io.h>
#include <simavr/sim_irq.h>
#include <simavr/avr_uart.h>
#include <simavr/avr_ioport.h>

#include "gy87.h"
#include "hw_facts.h"
#include "fastidle.h"
#include "i2c_trace.h"
#include "servo_model.h"
#include "boot.h"
#include <simavr/avr_eeprom.h>
#include <ctype.h>

#define F_CPU_HZ 16000000u
#define POLL_CYCLES 4096u		/* 256 us of emulated time between I/O polls */
#define GPIOR0_ADDR 0x3E		/* data-space address of GPIOR0 (I/O 0x1E) */
#define NSERVO 3

static avr_t *avr;
static gy87_t gy;
static FILE *ctl;			/* control output (the original stdout) */
static volatile sig_atomic_t stop_flag;

/* options */
static int realtime, lockstep, reset_on_open = 1, run_before_open, quiet;
static double duration = 0, boot_ms = 100, servo_min_us = HW_SERVO_MIN_US, servo_max_us = HW_SERVO_MAX_US;
static double servo_event_us = 4.0;	/* report a servo change larger than this */
static double rx_wait_s = 60.0;		/* lockstep: wall seconds to wait for the host's bytes */
static int loop_marker = 1;
static int fast_idle = 1;		/* skip the idle busy-wait (fastidle.h); --no-fast-idle */
#define IDLE_MARKER 0			/* GPIOR0 value of the idle phase (firmware/PROTOCOL.md) */
static const char *link_path, *servo_log_path, *marker_log_path, *uart_log_path;
static const char *i2c_log_path;	/* --i2c-log: every TWI message (i2c_trace.c) */
static FILE *servo_log, *marker_log, *uart_log;
static const char *boot_hex;		/* --bootloader: optiboot in the flash (boot.h) */
static int flash_empty;			/* --flash-empty: erased application flash */
static elf_firmware_t fw;		/* the ELF given (its flash image: fast idle's check) */
static int have_elf, fast_idle_wanted;

/* stack high-water mark: the lowest SP since the application started (SPL/SPH) */
#define SPL_ADDR 0x5D
#define SPH_ADDR 0x5E
static uint16_t sp_min = 0xFFFF;

/* pty */
static int master = -1;
static int ino_fd = -1;			/* inotify on the slave: sees every open, however brief */
static char slave_name[256];
static int client_open;			/* a client holds the slave open */
static int held = 1;			/* MCU held in reset (no client yet, or booting) */
static double hold_until_wall = -1;

/* uart */
static avr_irq_t *uart_in;
static int uart_xon = 1;
/* host bytes waiting for the UART: a ring that grows (doubling) up to RXBUF_MAX, so a host
 * that writes far ahead never blocks the harness; beyond it a byte is counted undelivered
 * (rx_undelivered, in "stats" and "run" replies) and never waited for */
#define RXBUF_MIN 4096
#define RXBUF_MAX (4u << 20)
static uint8_t *rxbuf;
static size_t rx_cap, rx_head, rx_len;
static uint64_t rx_undelivered;
static uint64_t uart_tx_bytes, uart_rx_bytes, uart_dropped;
static int host_in_line;	/* the host has sent part of a line (not yet its EOL) */

/* gyrocompass (issue 19): NMEA HDT of the true heading into the UART between host lines */
static double gc_hz, gc_noise_deg, gc_bias_deg;
static uint64_t gc_next_cycle, gc_sent, gc_deferred, gc_rng = 0x9E3779B97F4A7C15ull;

/* lockstep / realtime */
static uint64_t run_until_cycle;	/* lockstep budget */
static uint64_t run_seq, run_done_seq;	/* run commands received / answered */
static uint64_t run_expect_rx;		/* host bytes that must have arrived before the run */
static int run_until_nl;		/* this run ends after the MCU sends a newline */
static double rx_wait_deadline;
static uint64_t pty_rx_total, pty_tx_total;	/* bytes read from / written to the pty */
static double rt_ref_wall;
static uint64_t rt_ref_cycle;
static int reset_pending;

/* servos */
typedef struct {
	uint64_t rise, last_rise;
	int high;
	double width_us, period_us, reported_us;
	double t_rise;
	uint64_t pulses;
	double hist[5];			/* last five widths: their median rejects ISR-latency jitter */
} servo_t;
static servo_t servo[NSERVO];

/* servo dynamics and the true pointing error (servo_model.h) */
static servo_params_t servo_par;
static servo_model_t servo_mod[NSERVO];
static double servo_supply_v = 4.8, servo_tau_s = HW_SERVO_TAU_S, servo_deadband_us = HW_SERVO_DEADBAND_US;
static int have_target;
static double target_deg[2];		/* yaw_e, elevation */
static const char *truth_log_path;
static FILE *truth_log;
static double truth_dt = 0.01;		/* s between truth-log rows */
static uint64_t next_truth_cycle;

/* profiling (GPIOR0 markers) */
typedef struct { uint64_t n, total, min, max; } stat_t;
static stat_t phase[256], loopst;
static int cur_marker = -1;
static uint64_t cur_marker_cycle, loop_start_cycle;
static int have_loop_start;

static double wall_now(void)
{
	struct timespec ts;
	clock_gettime(CLOCK_MONOTONIC, &ts);
	return ts.tv_sec + ts.tv_nsec * 1e-9;
}

static double emu_now(void) { return (double)avr->cycle / F_CPU_HZ; }

static void say(const char *fmt, ...)
{
	va_list ap;
	va_start(ap, fmt);
	vfprintf(ctl, fmt, ap);
	va_end(ap);
	fputc('\n', ctl);
	fflush(ctl);
}

static void stat_add(stat_t *s, uint64_t v)
{
	if (s->n == 0 || v < s->min) s->min = v;
	if (v > s->max) s->max = v;
	s->n++;
	s->total += v;
}

/* ------------------------------------------------------------------ serial */
static void uart_out_hook(struct avr_irq_t *irq, uint32_t value, void *param)
{
	(void)irq; (void)param;
	uint8_t b = (uint8_t)value;
	uart_tx_bytes++;
	if (uart_log) fprintf(uart_log, "%.6f > %02x\n", emu_now(), b);
	if (client_open && !held) {
		if (write(master, &b, 1) != 1) uart_dropped++;
		else pty_tx_total++;
		if (run_until_nl && b == '\n' && avr->cycle < run_until_cycle) {
			run_until_cycle = avr->cycle;		/* "run S N nl": the line is complete */
			run_until_nl = 0;
		}
	} else
		uart_dropped++;
}

static void uart_xon_hook(struct avr_irq_t *irq, uint32_t value, void *param)
{
	(void)irq; (void)param;
	if (value) uart_xon = 1;
}

static void uart_xoff_hook(struct avr_irq_t *irq, uint32_t value, void *param)
{
	(void)irq; (void)param;
	if (value) uart_xon = 0;
}

/* keep one byte from the host: grow the ring if it is full (up to RXBUF_MAX) */
static void rx_push(uint8_t b)
{
	if (rx_len == rx_cap) {
		size_t cap = rx_cap ? 2 * rx_cap : RXBUF_MIN;
		uint8_t *nb = cap <= RXBUF_MAX ? malloc(cap) : NULL;
		if (!nb) { rx_undelivered++; return; }
		for (size_t i = 0; i < rx_len; i++) nb[i] = rxbuf[(rx_head + i) % rx_cap];
		free(rxbuf);
		rxbuf = nb;
		rx_cap = cap;
		rx_head = 0;
	}
	rxbuf[(rx_head + rx_len) % rx_cap] = b;
	rx_len++;
}

static double gc_uniform(void)	/* xorshift64*, (0, 1) */
{
	gc_rng ^= gc_rng >> 12;
	gc_rng ^= gc_rng << 25;
	gc_rng ^= gc_rng >> 27;
	return ((double)((gc_rng * 2685821657736338717ull) >> 11) + 0.5) / 9007199254740992.0;
}

static void gyrocompass_service(void)
{
	if (!(gc_hz > 0) || avr->cycle < gc_next_cycle || held) return;
	if (rx_len > 0 || host_in_line) {
		gc_deferred++;	/* a host line is on its way: send after it */
		return;
	}
	gc_next_cycle += (uint64_t)llround(F_CPU_HZ / gc_hz);
	if (gc_next_cycle <= avr->cycle) gc_next_cycle = avr->cycle + (uint64_t)llround(F_CPU_HZ / gc_hz);
	double att[3], rate[3];
	if (gy.source == SRC_COUNTS) return;	/* replayed counts: no true heading */
	gy87_attitude(&gy, (double)(avr->cycle - gy.origin_cycle) / F_CPU_HZ, att, rate);
	double noise = 0;
	if (gc_noise_deg > 0)	/* Box-Muller */
		noise = gc_noise_deg * sqrt(-2.0 * log(gc_uniform())) * cos(2.0 * M_PI * gc_uniform());
	double h = fmod(-att[2] * 180.0 / M_PI + gc_bias_deg + noise, 360.0);
	if (h < 0) h += 360.0;
	long c = lround(h * 100.0) % 36000;
	char body[32], line[48];
	snprintf(body, sizeof body, "HEHDT,%ld.%02ld,T", c / 100, c % 100);
	uint8_t x = 0;
	for (const char *q = body; *q; q++) x ^= (uint8_t)*q;
	int n = snprintf(line, sizeof line, "$%s*%02X\r\n", body, x);
	for (int i = 0; i < n; i++) rx_push((uint8_t)line[i]);
	gc_sent++;
}

static void feed_uart(void)
{
	while (rx_len > 0 && uart_xon && !held) {
		uint8_t b = rxbuf[rx_head];
		rx_head = (rx_head + 1) % rx_cap;
		rx_len--;
		uart_rx_bytes++;
		if (uart_log) fprintf(uart_log, "%.6f < %02x\n", emu_now(), b);
		avr_raise_irq(uart_in, b);
	}
}

/* ------------------------------------------------------------------ servos */
static void servo_hook(struct avr_irq_t *irq, uint32_t value, void *param)
{
	(void)irq;
	servo_t *s = &servo[(intptr_t)param];
	int ch = (int)(intptr_t)param;
	if (value && !s->high) {
		s->high = 1;
		s->last_rise = s->rise;
		s->rise = avr->cycle;
		s->t_rise = emu_now();
	} else if (!value && s->high) {
		s->high = 0;
		if (!s->rise) return;
		double w = (double)(avr->cycle - s->rise) * 1e6 / F_CPU_HZ;
		s->width_us = w;
		s->hist[s->pulses % 5] = w;
		s->period_us = s->last_rise ? (double)(s->rise - s->last_rise) * 1e6 / F_CPU_HZ : 0;
		s->pulses++;
		double sdeg = (w - servo_min_us) * 180.0 / (servo_max_us - servo_min_us);
		double joint = 90.0 - sdeg;	/* the sketch's map(val, 90, -90, 0, 180) */
		/* the servo takes the new command over at the end of the pulse */
		servo_model_command(&servo_mod[ch], &servo_par, emu_now(), joint);
		if (servo_log)
			fprintf(servo_log, "%.6f %d %.2f %.2f %.2f %.1f\n", s->t_rise, ch + 1, w,
				sdeg, joint, s->period_us);
		if (fabs(w - s->reported_us) > servo_event_us) {
			s->reported_us = w;
			if (!quiet)
				say("event servo ch=%d t=%.6f us=%.2f servo_deg=%.2f joint_deg=%.2f",
				    ch + 1, s->t_rise, w, sdeg, joint);
		}
	}
}

static double servo_median(const servo_t *s)
{
	int n = s->pulses < 5 ? (int)s->pulses : 5;
	double v[5];
	for (int i = 0; i < n; i++) v[i] = s->hist[i];
	for (int i = 1; i < n; i++)
		for (int j = i; j > 0 && v[j - 1] > v[j]; j--) { double x = v[j]; v[j] = v[j - 1]; v[j - 1] = x; }
	return n ? v[n / 2] : 0.0;
}

/* ------------------------------------------------------------------ true pointing error */
/* The arm's actual pointing: x axis d = Rz(yaw) Ry(pitch) Rx(roll) [C23 C1, C23 S1, S23] (Eq 2.10,
 * 2.6) of the actual joints on the true base; the target t = [Cy Ce, Sy Ce, Se]; error = angle. */
typedef struct {
	double t, cmd[NSERVO], act[NSERVO], att[3], yaw_e, elev, err_deg;
} truth_t;

static void truth_now(truth_t *o)
{
	double now = emu_now(), rate[3];
	o->t = now;
	for (int i = 0; i < NSERVO; i++) {
		servo_model_advance(&servo_mod[i], &servo_par, now);
		o->cmd[i] = servo_mod[i].cmd;
		o->act[i] = servo_mod[i].pos;
	}
	o->yaw_e = o->elev = o->err_deg = NAN;
	if (gy.source == SRC_COUNTS) {	/* replayed counts: the true attitude is not known */
		o->att[0] = o->att[1] = o->att[2] = NAN;
		return;
	}
	gy87_attitude(&gy, (double)(avr->cycle - gy.origin_cycle) / F_CPU_HZ, o->att, rate);
	double r = M_PI / 180.0, t1 = o->act[0] * r, t23 = (o->act[1] + o->act[2]) * r;
	double u[3] = {cos(t23) * cos(t1), cos(t23) * sin(t1), sin(t23)};
	double cr = cos(o->att[0]), sr = sin(o->att[0]), cp = cos(o->att[1]), sp = sin(o->att[1]);
	double cy = cos(o->att[2]), sy = sin(o->att[2]);
	double R[3][3] = {
		{cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr},
		{sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr},
		{-sp, cp * sr, cp * cr},
	};
	double d[3];
	for (int i = 0; i < 3; i++) d[i] = R[i][0] * u[0] + R[i][1] * u[1] + R[i][2] * u[2];
	o->yaw_e = atan2(d[1], d[0]) / r;
	o->elev = atan2(d[2], hypot(d[0], d[1])) / r;
	if (have_target) {
		double ty = target_deg[0] * r, te = target_deg[1] * r;
		double tv[3] = {cos(ty) * cos(te), sin(ty) * cos(te), sin(te)};
		double cx = d[1] * tv[2] - d[2] * tv[1], cyy = d[2] * tv[0] - d[0] * tv[2];
		double cz = d[0] * tv[1] - d[1] * tv[0];
		double dot = d[0] * tv[0] + d[1] * tv[1] + d[2] * tv[2];
		o->err_deg = atan2(sqrt(cx * cx + cyy * cyy + cz * cz), dot) / r;
	}
}

static void truth_log_row(void)
{
	truth_t o;
	truth_now(&o);
	fprintf(truth_log, "%.6f %.4f %.4f %.4f %.4f %.4f %.4f %.5f %.5f %.5f %.4f %.4f %.5f\n", o.t,
		o.cmd[0], o.cmd[1], o.cmd[2], o.act[0], o.act[1], o.act[2], o.att[0] * 180 / M_PI,
		o.att[1] * 180 / M_PI, o.att[2] * 180 / M_PI, o.yaw_e, o.elev, o.err_deg);
}

/* ------------------------------------------------------------------ profiling */
static void gpior0_hook(struct avr_t *a, avr_io_addr_t addr, uint8_t v, void *param)
{
	(void)param;
	a->data[addr] = v;	/* an I/O write callback stores the value itself */
	fastidle_marker();	/* a phase change: the idle poll's period is measured afresh */
	uint64_t c = a->cycle;
	if (cur_marker >= 0)
		stat_add(&phase[cur_marker], c - cur_marker_cycle);
	cur_marker = v;
	cur_marker_cycle = c;
	if (v == loop_marker) {
		if (have_loop_start) stat_add(&loopst, c - loop_start_cycle);
		loop_start_cycle = c;
		have_loop_start = 1;
	}
	if (marker_log) fprintf(marker_log, "%llu %u\n", (unsigned long long)c, v);
}

static void profile_reset(void)
{
	memset(phase, 0, sizeof phase);
	memset(&loopst, 0, sizeof loopst);
	cur_marker = -1;
	have_loop_start = 0;
}

static void profile_report(void)
{
	char buf[8192];
	int n = snprintf(buf, sizeof buf, "ok profile loop_marker=%d loops=%llu loop_mean=%.1f "
			 "loop_min=%llu loop_max=%llu", loop_marker, (unsigned long long)loopst.n,
			 loopst.n ? (double)loopst.total / loopst.n : 0.0,
			 (unsigned long long)loopst.min, (unsigned long long)loopst.max);
	for (int i = 0; i < 256 && n < (int)sizeof buf - 100; i++)
		if (phase[i].n)
			n += snprintf(buf + n, sizeof buf - n, " phase%d=%llu,%llu,%llu,%llu", i,
				      (unsigned long long)phase[i].n,
				      (unsigned long long)phase[i].total,
				      (unsigned long long)phase[i].min,
				      (unsigned long long)phase[i].max);
	say("%s", buf);
}

/* ------------------------------------------------------------------ reset */
static void do_reset(const char *why)
{
	/* keep a live ramp continuous across the reset: fold the elapsed ramp in */
	if (gy.source == SRC_LIVE) {
		double a[3], d[3];
		double tr = (double)(avr->cycle - gy.origin_cycle) / F_CPU_HZ;
		gy87_attitude(&gy, tr, a, d);
		for (int i = 0; i < 3; i++) gy.att[i] = a[i];
	}
	avr_reset(avr);
	if (strcmp(why, "power-on")) boot_external_reset(avr);	/* DTR / reset button: EXTRF */
	sp_min = 0xFFFF;
	gy87_reset(&gy);
	gy.origin_cycle = avr->cycle;
	uart_xon = 1;
	rx_len = rx_head = 0;		/* bytes sent during the boot are lost, as on a UNO */
	for (int i = 0; i < NSERVO; i++) {
		servo[i].high = 0;
		servo[i].rise = servo[i].last_rise = 0;
		servo[i].reported_us = 0;
		servo[i].pulses = 0;
	}
	cur_marker = -1;
	have_loop_start = 0;
	rt_ref_wall = wall_now();
	rt_ref_cycle = avr->cycle;
	if (servo_log) { fprintf(servo_log, "# reset at t=%.6f (%s)\n", emu_now(), why); fflush(servo_log); }
	say("event reset t=%.6f cycle=%llu why=%s", emu_now(), (unsigned long long)avr->cycle, why);
}

/* ------------------------------------------------------------------ bootloader */
/* fast idle needs the ELF's symbols: only while the flash holds exactly that ELF's image */
static int flash_is_elf(void)
{
	if (!have_elf || !fw.flash || fw.flashbase + fw.flashsize > avr->flashend + 1) return 0;
	return !memcmp(avr->flash + fw.flashbase, fw.flash, fw.flashsize);
}

/* boot_step() said the application starts (1) or would start with erased flash (2) */
static void app_start(int how)
{
	for (int i = 0; i < NSERVO; i++) {
		servo[i].high = 0;
		servo[i].rise = servo[i].last_rise = 0;
		servo[i].reported_us = 0;
		servo[i].pulses = 0;
	}
	cur_marker = -1;
	have_loop_start = 0;
	sp_min = 0xFFFF;
	if (how == 2) {			/* nothing to run: hold until the next reset */
		held = 1;
		hold_until_wall = -1;
		say("event noapp t=%.6f (application flash erased: waiting for a reset)", emu_now());
		return;
	}
	fast_idle = fast_idle_wanted && flash_is_elf();
	say("event appstart t=%.6f cycle=%llu elf=%d", emu_now(), (unsigned long long)avr->cycle,
	    flash_is_elf());
}

/* ------------------------------------------------------------------ commands */
static int parse_fault(const char *name)
{
	if (!strcmp(name, "noack-mpu")) return FAULT_NOACK_MPU;
	if (!strcmp(name, "noack-hmc")) return FAULT_NOACK_HMC;
	if (!strcmp(name, "noack")) return FAULT_NOACK_MPU | FAULT_NOACK_HMC;
	if (!strcmp(name, "freeze-mpu")) return FAULT_FREEZE_MPU;
	if (!strcmp(name, "freeze-hmc")) return FAULT_FREEZE_HMC;
	if (!strcmp(name, "freeze")) return FAULT_FREEZE_MPU | FAULT_FREEZE_HMC;
	if (!strcmp(name, "mag-overflow")) return FAULT_MAG_OVERFLOW;
	if (!strcmp(name, "sda-stuck")) return FAULT_SDA_STUCK;
	if (!strcmp(name, "sda-stuck-hard")) return FAULT_SDA_STUCK_HARD;
	return 0;
}

static void command(char *line)
{
	char *argv[16];
	int argc = 0;
	for (char *tok = strtok(line, " \t\r\n"); tok && argc < 16; tok = strtok(NULL, " \t\r\n"))
		argv[argc++] = tok;
	if (argc == 0) return;
	const char *c = argv[0];
	char err[512];
	if (!strcmp(c, "set")) {
		if (argc != 4 && argc != 7) { say("err set: expected 'set ROLL PITCH YAW [dROLL dPITCH dYAW]' (degrees)"); return; }
		double v[6] = {0};
		for (int i = 1; i < argc; i++) {
			char *end;
			v[i - 1] = strtod(argv[i], &end);
			if (*end || end == argv[i] || !isfinite(v[i - 1])) { say("err set: argument %d '%s' is not a number", i, argv[i]); return; }
		}
		for (int i = 0; i < 3; i++) {
			gy.att[i] = v[i] * M_PI / 180.0;
			gy.rate[i] = v[3 + i] * M_PI / 180.0;
		}
		gy.source = SRC_LIVE;
		gy.origin_cycle = avr->cycle;
		say("ok set t=%.6f cycle=%llu", emu_now(), (unsigned long long)avr->cycle);
	} else if (!strcmp(c, "scenario") || !strcmp(c, "counts")) {
		if (argc != 2) { say("err %s: expected a file name", c); return; }
		if (gy87_load_table(&gy, argv[1], !strcmp(c, "counts") ? SRC_COUNTS : SRC_SCENARIO, err, sizeof err)) {
			say("err %s", err); return;
		}
		gy.origin_cycle = avr->cycle;
		say("ok %s rows=%d t=%.6f", c, gy.nrows, emu_now());
	} else if (!strcmp(c, "fault")) {
		if (argc == 2 && !strcmp(argv[1], "clear")) { gy.faults = 0; gy87_faults_changed(&gy); say("ok fault mask=0"); return; }
		int f = argc == 3 ? parse_fault(argv[1]) : 0;
		if (!f || (strcmp(argv[2], "on") && strcmp(argv[2], "off"))) {
			say("err fault: expected 'fault noack-mpu|noack-hmc|noack|freeze-mpu|freeze-hmc|freeze|mag-overflow|sda-stuck|sda-stuck-hard on|off' or 'fault clear'");
			return;
		}
		if (!strcmp(argv[2], "on")) gy.faults |= f; else gy.faults &= ~f;
		gy87_faults_changed(&gy);
		say("ok fault mask=%d t=%.6f", gy.faults, emu_now());
	} else if (!strcmp(c, "attitude")) {
		double a[3], d[3];
		gy87_attitude(&gy, (double)(avr->cycle - gy.origin_cycle) / F_CPU_HZ, a, d);
		say("ok attitude t=%.6f roll=%.6f pitch=%.6f yaw=%.6f", emu_now(),
		    a[0] * 180 / M_PI, a[1] * 180 / M_PI, a[2] * 180 / M_PI);
	} else if (!strcmp(c, "time")) {
		if (servo_log) fflush(servo_log);	/* a reader of the logs sees every row so far */
		if (truth_log) fflush(truth_log);
		say("ok time t=%.6f cycle=%llu wall=%.6f held=%d client=%d", emu_now(),
		    (unsigned long long)avr->cycle, wall_now(), held, client_open);
	} else if (!strcmp(c, "servo")) {
		char buf[512];
		int n = snprintf(buf, sizeof buf, "ok servo t=%.6f", emu_now());
		for (int i = 0; i < NSERVO; i++)
			n += snprintf(buf + n, sizeof buf - n, " us%d=%.2f med%d=%.2f period%d=%.1f pulses%d=%llu",
				      i + 1, servo[i].width_us, i + 1, servo_median(&servo[i]), i + 1,
				      servo[i].period_us, i + 1, (unsigned long long)servo[i].pulses);
		say("%s", buf);
	} else if (!strcmp(c, "target")) {
		if (argc == 2 && !strcmp(argv[1], "off")) { have_target = 0; say("ok target off t=%.6f", emu_now()); return; }
		double v[2];
		char *end0 = NULL, *end1 = NULL;
		if (argc == 3) { v[0] = strtod(argv[1], &end0); v[1] = strtod(argv[2], &end1); }
		if (argc != 3 || *end0 || *end1 || !isfinite(v[0]) || !isfinite(v[1]) || fabs(v[1]) > 90) {
			say("err target: expected 'target YAW_E ELEVATION' (degrees, |elevation| <= 90) or 'target off'");
			return;
		}
		have_target = 1;
		target_deg[0] = v[0];
		target_deg[1] = v[1];
		if (truth_log) fprintf(truth_log, "# target %.4f %.4f at t=%.6f\n", v[0], v[1], emu_now());
		say("ok target yaw=%.4f elev=%.4f t=%.6f", v[0], v[1], emu_now());
	} else if (!strcmp(c, "truth")) {
		truth_t o;
		truth_now(&o);
		say("ok truth t=%.6f cmd1=%.4f cmd2=%.4f cmd3=%.4f act1=%.4f act2=%.4f act3=%.4f "
		    "roll=%.5f pitch=%.5f yaw=%.5f yaw_e=%.4f elev=%.4f err_deg=%.5f", o.t, o.cmd[0],
		    o.cmd[1], o.cmd[2], o.act[0], o.act[1], o.act[2], o.att[0] * 180 / M_PI,
		    o.att[1] * 180 / M_PI, o.att[2] * 180 / M_PI, o.yaw_e, o.elev, o.err_deg);
	} else if (!strcmp(c, "eeprom")) {
		char *e1 = NULL, *e2 = NULL;
		long addr = argc >= 2 ? strtol(argv[1], &e1, 0) : -1;
		long val = argc == 3 ? strtol(argv[2], &e2, 0) : 0;
		if (argc < 2 || argc > 3 || *e1 || addr < 0 || addr >= 1024 || (argc == 3 && (*e2 || val < 0 || val > 255))) {
			say("err eeprom: expected 'eeprom ADDR [VALUE]' (ADDR 0..1023, VALUE 0..255)");
			return;
		}
		uint8_t b = (uint8_t)val;
		avr_eeprom_desc_t ee = {.ee = &b, .offset = (uint16_t)addr, .size = 1};
		if (argc == 3) {
			avr_ioctl(avr, AVR_IOCTL_EEPROM_SET, &ee);
		}
		ee.ee = NULL;
		avr_ioctl(avr, AVR_IOCTL_EEPROM_GET, &ee);
		say("ok eeprom addr=%ld value=%u", addr, ee.ee ? ee.ee[0] : 0u);
	} else if (!strcmp(c, "profile")) {
		if (argc == 2 && !strcmp(argv[1], "reset")) { profile_reset(); say("ok profile reset"); }
		else profile_report();
	} else if (!strcmp(c, "stats")) {
		/* TWBR (0xB8) and the TWPS bits of TWSR (0xB9): the I2C clock the firmware set
		 * (simavr times the bus independently of it; see README "Caveats") */
		say("ok stats t=%.6f i2c_reads=%llu uart_tx=%llu uart_rx=%llu uart_dropped=%llu rx_undelivered=%llu faults=%d "
		    "twbr=%u twps=%u fast_idle=%d idle_sleeps=%llu scl_pulses=%llu", emu_now(), (unsigned long long)gy.reads,
		    (unsigned long long)uart_tx_bytes, (unsigned long long)uart_rx_bytes,
		    (unsigned long long)uart_dropped, (unsigned long long)rx_undelivered, gy.faults, avr->data[0xB8], avr->data[0xB9] & 3u,
		    fast_idle, (unsigned long long)fastidle_sleeps, (unsigned long long)gy.scl_pulses);
	} else if (!strcmp(c, "run")) {
		char *end = NULL, *end2 = NULL;
		double s = argc >= 2 ? strtod(argv[1], &end) : -1;
		unsigned long long rx = argc >= 3 ? strtoull(argv[2], &end2, 10) : 0;
		if (!lockstep) { say("err run: only with --lockstep"); return; }
		if (argc < 2 || argc > 4 || *end || s < 0 || (argc >= 3 && *end2) ||
		    (argc == 4 && strcmp(argv[3], "nl"))) {
			say("err run: expected 'run SECONDS [HOST_BYTES_SENT [nl]]'"); return;
		}
		run_until_nl = argc == 4;
		run_until_cycle = avr->cycle + (uint64_t)llround(s * F_CPU_HZ);
		run_expect_rx = rx;
		rx_wait_deadline = wall_now() + rx_wait_s;
		run_seq++;
	} else if (!strcmp(c, "stack")) {
		if (argc == 2 && !strcmp(argv[1], "reset")) { sp_min = 0xFFFF; say("ok stack reset"); return; }
		say("ok stack t=%.6f sp_min=%u ramend=%u", emu_now(), (unsigned)sp_min, (unsigned)avr->ramend);
	} else if (!strcmp(c, "boot")) {
		say("ok boot active=%d base=%u spilled=%u dtr_resets=%llu wdt_fixes=%llu app_starts=%llu "
		    "app_empty=%d flash_is_elf=%d fast_idle=%d", boot_active, boot_base, boot_spilled,
		    (unsigned long long)boot_dtr_resets, (unsigned long long)boot_wdt_fixes,
		    (unsigned long long)boot_app_starts, boot_active ? boot_app_empty(avr) : 0,
		    flash_is_elf(), fast_idle);
	} else if (!strcmp(c, "reset")) {
		reset_pending = 1;
	} else if (!strcmp(c, "gyrocompass")) {
		if (argc == 2 && !strcmp(argv[1], "off")) {
			gc_hz = 0;
		} else if (argc >= 2 && argc <= 4 && atof(argv[1]) > 0 && atof(argv[1]) <= 50) {
			gc_hz = atof(argv[1]);
			gc_noise_deg = argc > 2 ? atof(argv[2]) : 0.0;
			gc_bias_deg = argc > 3 ? atof(argv[3]) : 0.0;
			gc_next_cycle = avr->cycle;
		} else {
			say("err gyrocompass: HZ (0 < HZ <= 50) [NOISE_DEG [BIAS_DEG]] or off");
			return;
		}
		say("ok gyrocompass hz=%g noise=%g bias=%g sent=%llu deferred=%llu", gc_hz, gc_noise_deg,
		    gc_bias_deg, (unsigned long long)gc_sent, (unsigned long long)gc_deferred);
	} else if (!strcmp(c, "quit")) {
		stop_flag = 1;
	} else {
		say("err unknown command '%s' (set, scenario, counts, fault, attitude, time, servo, target, truth, eeprom, profile, stats, stack, boot, run, reset, gyrocompass, quit)", c);
	}
}

static char cmdbuf[4096];
static int cmdlen;

static void read_stdin(void)
{
	char tmp[1024];
	ssize_t n = read(0, tmp, sizeof tmp);
	if (n == 0) { stop_flag = 1; return; }	/* the controlling process went away */
	if (n < 0) return;
	for (ssize_t i = 0; i < n; i++) {
		if (tmp[i] == '\n') {
			cmdbuf[cmdlen] = 0;
			command(cmdbuf);
			cmdlen = 0;
		} else if (cmdlen < (int)sizeof cmdbuf - 1)
			cmdbuf[cmdlen++] = tmp[i];
	}
}

/* poll the control channel and the pty; wait up to timeout_ms */
static void io_poll(int timeout_ms)
{
	struct pollfd pf[3] = {{.fd = 0, .events = POLLIN}, {.fd = master, .events = POLLIN},
			       {.fd = ino_fd, .events = POLLIN}};
	int r = poll(pf, ino_fd >= 0 ? 3 : 2, timeout_ms);
	if (r < 0) return;
	if (pf[0].revents & (POLLIN | POLLHUP)) read_stdin();
	/* a client opened the port: an inotify IN_OPEN (catches a close + reopen between two
	 * polls), or the master's hang-up state clearing */
	int opens = 0;
	if (ino_fd >= 0 && (pf[2].revents & POLLIN)) {
		char evbuf[4096];
		ssize_t n = read(ino_fd, evbuf, sizeof evbuf);
		for (char *p = evbuf; n > 0 && p < evbuf + n;) {
			struct inotify_event *e = (struct inotify_event *)p;
			if (e->mask & IN_OPEN) opens++;
			p += sizeof *e + e->len;
		}
	}
	int open_now = !(pf[1].revents & POLLHUP);
	if ((open_now && !client_open) || (opens && open_now)) {
		client_open = 1;
		say("event open t=%.6f", emu_now());
		if (reset_on_open || held) {
			held = 1;
			hold_until_wall = wall_now() + boot_ms / 1000.0;
		}
	} else if (!open_now && client_open) {
		client_open = 0;
		say("event close t=%.6f", emu_now());
	}
	if (client_open && (pf[1].revents & POLLIN)) {
		uint8_t tmp[512];
		ssize_t n = read(master, tmp, sizeof tmp);
		for (ssize_t i = 0; i < n; i++) {
			rx_push(tmp[i]);
			/* between lines after an EOL or a command complete at its letter (R F I Q P, a) */
			if (tmp[i] == '\r' || tmp[i] == '\n') host_in_line = 0;
			else if (!host_in_line && !strchr("RFIQPa \t", tmp[i])) host_in_line = 1;
			pty_rx_total++;	/* counted even if undelivered: a run never waits for it */
		}
	}
	if (held && hold_until_wall >= 0 && wall_now() >= hold_until_wall) {
		held = 0;
		hold_until_wall = -1;
		do_reset("open");
	}
	if (reset_pending && !held) {
		reset_pending = 0;
		do_reset("command");
	}
	feed_uart();
}

/* ------------------------------------------------------------------ main */
static void sleep_noop(avr_t *a, avr_cycle_count_t howlong) { (void)a; (void)howlong; }

static void on_signal(int sig) { (void)sig; stop_flag = 1; }

static void usage(void)
{
	fprintf(stderr,
		"usage: twin [options] firmware.elf\n"
		"  --link PATH          symlink to the serial pty\n"
		"  --scenario FILE      base attitude 't roll pitch yaw' rows (s, degrees) [+ 'fx fy fz'\n"
		"                       m/s^2 'wx wy wz' rad/s, body frame: the sensors feel those]\n"
		"  --counts FILE        raw counts 't ax ay az gx gy gz mx my mz' rows\n"
		"  --attitude R,P,Y     initial live attitude (degrees, default 0,0,0)\n"
		"  --seed N             noise seed (default 1)\n"
		"  --noise A,G,M        noise sigma in counts: accel, gyro, mag (default 60,4,3)\n"
		"  --gyro-bias X,Y,Z    gyro bias in counts (default: drawn from the seed)\n"
		"  --inclination DEG    magnetic field inclination (default -36)\n"
		"  --sensor-model M     thesis (default: --noise sigmas) or datasheet: MPU6050/HMC5883L\n"
		"                       noise densities, gyro bias walk, seeded accel offsets, hull iron\n"
		"  --calibrated         (datasheet) no accel offsets and no hull iron\n"
		"  --acc-offset X,Y,Z   accelerometer offsets, counts (default 200,200,-800: the thesis's)\n"
		"  --acc-gain X,Y,Z     accelerometer gains, counts per g (default 16400,16500,16600)\n"
		"  --mag-offset X,Y,Z   magnetometer offsets incl. hard iron, counts (default -390,302,-302)\n"
		"  --mag-gain X,Y,Z     magnetometer gains, counts per field unit (default 354,365,348)\n"
		"  --mag-soft A,..,I    soft-iron matrix on the body field, 9 values row-major (identity)\n"
		"  --eeprom-init A:HEX  EEPROM bytes at power-on from address A (e.g. 0x20:ca01...; repeatable)\n"
		"  --magnetometer CHIP  hmc5883l (the thesis's, default) or qmc5883l (a GY-87 clone's)\n"
		"  --fault LIST         comma list: noack-mpu,noack-hmc,freeze-mpu,freeze-hmc,mag-overflow,\n"
		"                       sda-stuck (freed by a bus clear), sda-stuck-hard (never freed)\n"
		"  --realtime           throttle emulated time to wall-clock time\n"
		"  --lockstep           advance only on 'run SECONDS' commands\n"
		"  --lockstep-wait S    wall seconds a run waits for the host's bytes (default 60)\n"
		"  --duration S         stop after S emulated seconds\n"
		"  --servo-log FILE     decoded pulses: t_rise ch width_us servo_deg joint_deg period_us\n"
		"  --servo-us MIN,MAX   pulse widths of servo 0 and 180 degrees (default 544,2400)\n"
		"  --servo-supply V     HS-422 supply: speed 0.21 s/60 deg at 4.8 V .. 0.16 at 6.0 (default 4.8)\n"
		"  --servo-tau S        first-order lag of each servo, s (default 0.03)\n"
		"  --servo-deadband US  servo deadband width, us (default 8)\n"
		"  --target YAW,ELEV    pointing target of the true error (degrees)\n"
		"  --truth-log FILE     rows every --truth-dt s: t cmd1..3 act1..3 roll pitch yaw yaw_e elev err_deg\n"
		"  --truth-dt S         truth-log period (default 0.01)\n"
		"  --marker-log FILE    every GPIOR0 write: cycle value\n"
		"  --loop-marker N      GPIOR0 value that starts a loop iteration (default 1)\n"
		"  --uart-log FILE      every UART byte with its emulated time\n"
		"  --i2c-log FILE       every I2C bus message: t_s dir msg addr data (i2c_trace.h)\n"
		"  --boot-ms MS         wall ms the MCU stays in reset after the port opens (default 100)\n"
		"  --no-reset-on-open   do not reset the MCU when a client opens the port\n"
		"  --run-before-open    run from power-up, before any client opens the port\n"
		"  --quiet              no servo events on the control output\n"
		"  --no-fast-idle       emulate the idle busy-wait instruction by instruction\n"
		"  --bootloader HEX     start in this bootloader (optiboot_atmega328.hex, boot.h); the\n"
		"                       ELF is then optional (the application it flashes by default)\n"
		"  --flash-empty        with --bootloader: erased application flash (flash it with avrdude)\n");
}

static int parse3(const char *s, double v[3])
{
	return sscanf(s, "%lf,%lf,%lf", &v[0], &v[1], &v[2]) == 3 ? 0 : -1;
}

int main(int argc, char **argv)
{
	/* control output = the original stdout; simavr's printf chatter goes to stderr */
	int ctl_fd = dup(1);
	dup2(2, 1);
	ctl = fdopen(ctl_fd, "w");
	prctl(PR_SET_PDEATHSIG, SIGTERM);
	signal(SIGTERM, on_signal);
	signal(SIGINT, on_signal);
	signal(SIGHUP, on_signal);
	signal(SIGPIPE, SIG_IGN);

	const char *elf = NULL, *scenario = NULL, *counts = NULL, *faults = NULL;
	int mag_chip = MAG_HMC5883L;
	double sens_acc_off[3], sens_acc_gain[3], sens_mag_off[3], sens_mag_gain[3], sens_soft[9];
	int sens_set = 0;
	long ee_init_addr[8];
	const char *ee_init_hex[8];
	int n_ee_init = 0;
	double att0[3] = {0, 0, 0}, noise[3] = {60, 4, 3}, bias[3];
	int have_bias = 0, have_noise = 0, sensor_model = SENSOR_THESIS, calibrated = 0;
	double incl = -36.0;
	uint64_t seed = 1;
	for (int i = 1; i < argc; i++) {
		const char *a = argv[i];
		const char *v = i + 1 < argc ? argv[i + 1] : NULL;
#define NEEDV() do { if (!v) { fprintf(stderr, "twin: %s needs a value\n", a); return 2; } i++; } while (0)
		if (!strcmp(a, "--link")) { NEEDV(); link_path = v; }
		else if (!strcmp(a, "--scenario")) { NEEDV(); scenario = v; }
		else if (!strcmp(a, "--counts")) { NEEDV(); counts = v; }
		else if (!strcmp(a, "--attitude")) { NEEDV(); if (parse3(v, att0)) { fprintf(stderr, "twin: --attitude wants R,P,Y\n"); return 2; } }
		else if (!strcmp(a, "--seed")) { NEEDV(); seed = strtoull(v, NULL, 0); }
		else if (!strcmp(a, "--noise")) { NEEDV(); if (parse3(v, noise)) { fprintf(stderr, "twin: --noise wants A,G,M\n"); return 2; } have_noise = 1; }
		else if (!strcmp(a, "--gyro-bias")) { NEEDV(); if (parse3(v, bias)) { fprintf(stderr, "twin: --gyro-bias wants X,Y,Z\n"); return 2; } have_bias = 1; }
		else if (!strcmp(a, "--inclination")) { NEEDV(); incl = atof(v); }
		else if (!strcmp(a, "--sensor-model")) { NEEDV(); if (!strcmp(v, "datasheet")) sensor_model = SENSOR_DATASHEET; else if (!strcmp(v, "thesis")) sensor_model = SENSOR_THESIS; else { fprintf(stderr, "twin: --sensor-model wants thesis or datasheet, got '%s'\n", v); return 2; } }
		else if (!strcmp(a, "--calibrated")) calibrated = 1;
		else if (!strcmp(a, "--acc-offset") || !strcmp(a, "--acc-gain") || !strcmp(a, "--mag-offset") || !strcmp(a, "--mag-gain")) {
			NEEDV();
			double *dst = !strcmp(a, "--acc-offset") ? sens_acc_off : !strcmp(a, "--acc-gain") ? sens_acc_gain : !strcmp(a, "--mag-offset") ? sens_mag_off : sens_mag_gain;
			if (parse3(v, dst)) { fprintf(stderr, "twin: %s wants X,Y,Z\n", a); return 2; }
			sens_set |= !strcmp(a, "--acc-offset") ? 1 : !strcmp(a, "--acc-gain") ? 2 : !strcmp(a, "--mag-offset") ? 4 : 8;
		}
		else if (!strcmp(a, "--mag-soft")) {
			NEEDV();
			if (sscanf(v, "%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf", &sens_soft[0], &sens_soft[1], &sens_soft[2], &sens_soft[3], &sens_soft[4], &sens_soft[5], &sens_soft[6], &sens_soft[7], &sens_soft[8]) != 9) { fprintf(stderr, "twin: --mag-soft wants 9 comma-separated values\n"); return 2; }
			sens_set |= 16;
		}
		else if (!strcmp(a, "--eeprom-init")) {
			NEEDV();
			char *colon = NULL;
			long at = strtol(v, &colon, 0);
			size_t nhex = colon && *colon == ':' ? strlen(colon + 1) : 1;
			if (!colon || *colon != ':' || at < 0 || nhex % 2 || at + (long)(nhex / 2) > 1024 || n_ee_init >= 8) {
				fprintf(stderr, "twin: --eeprom-init wants ADDR:HEXBYTES inside the 1024-byte EEPROM (at most 8 times)\n");
				return 2;
			}
			for (size_t k = 0; k < nhex; k++)
				if (!isxdigit((unsigned char)colon[1 + k])) { fprintf(stderr, "twin: --eeprom-init: '%c' is not a hex digit\n", colon[1 + k]); return 2; }
			ee_init_addr[n_ee_init] = at;
			ee_init_hex[n_ee_init++] = colon + 1;
		}
		else if (!strcmp(a, "--magnetometer")) { NEEDV(); if (!strcmp(v, "hmc5883l")) mag_chip = MAG_HMC5883L; else if (!strcmp(v, "qmc5883l")) mag_chip = MAG_QMC5883L; else { fprintf(stderr, "twin: --magnetometer wants hmc5883l or qmc5883l, got '%s'\n", v); return 2; } }
		else if (!strcmp(a, "--fault")) { NEEDV(); faults = v; }
		else if (!strcmp(a, "--realtime")) realtime = 1;
		else if (!strcmp(a, "--lockstep")) lockstep = 1;
		else if (!strcmp(a, "--lockstep-wait")) { NEEDV(); rx_wait_s = atof(v); }
		else if (!strcmp(a, "--duration")) { NEEDV(); duration = atof(v); }
		else if (!strcmp(a, "--servo-log")) { NEEDV(); servo_log_path = v; }
		else if (!strcmp(a, "--servo-us")) { NEEDV(); if (sscanf(v, "%lf,%lf", &servo_min_us, &servo_max_us) != 2) { fprintf(stderr, "twin: --servo-us wants MIN,MAX\n"); return 2; } }
		else if (!strcmp(a, "--marker-log")) { NEEDV(); marker_log_path = v; }
		else if (!strcmp(a, "--servo-supply")) { NEEDV(); servo_supply_v = atof(v); if (servo_supply_v < 4.8 || servo_supply_v > 6.0) { fprintf(stderr, "twin: --servo-supply wants 4.8..6.0 V (the HS-422's range)\n"); return 2; } }
		else if (!strcmp(a, "--servo-tau")) { NEEDV(); servo_tau_s = atof(v); if (!(servo_tau_s >= 0)) { fprintf(stderr, "twin: --servo-tau wants seconds >= 0\n"); return 2; } }
		else if (!strcmp(a, "--servo-deadband")) { NEEDV(); servo_deadband_us = atof(v); if (!(servo_deadband_us >= 0)) { fprintf(stderr, "twin: --servo-deadband wants us >= 0\n"); return 2; } }
		else if (!strcmp(a, "--target")) { NEEDV(); if (sscanf(v, "%lf,%lf", &target_deg[0], &target_deg[1]) != 2 || fabs(target_deg[1]) > 90) { fprintf(stderr, "twin: --target wants YAW,ELEV in degrees\n"); return 2; } have_target = 1; }
		else if (!strcmp(a, "--truth-log")) { NEEDV(); truth_log_path = v; }
		else if (!strcmp(a, "--truth-dt")) { NEEDV(); truth_dt = atof(v); if (!(truth_dt > 0)) { fprintf(stderr, "twin: --truth-dt wants seconds > 0\n"); return 2; } }
		else if (!strcmp(a, "--loop-marker")) { NEEDV(); loop_marker = atoi(v); }
		else if (!strcmp(a, "--uart-log")) { NEEDV(); uart_log_path = v; }
		else if (!strcmp(a, "--i2c-log")) { NEEDV(); i2c_log_path = v; }
		else if (!strcmp(a, "--boot-ms")) { NEEDV(); boot_ms = atof(v); }
		else if (!strcmp(a, "--no-reset-on-open")) reset_on_open = 0;
		else if (!strcmp(a, "--run-before-open")) run_before_open = 1;
		else if (!strcmp(a, "--quiet")) quiet = 1;
		else if (!strcmp(a, "--no-fast-idle")) fast_idle = 0;
		else if (!strcmp(a, "--bootloader")) { NEEDV(); boot_hex = v; }
		else if (!strcmp(a, "--flash-empty")) flash_empty = 1;
		else if (!strcmp(a, "-h") || !strcmp(a, "--help")) { usage(); return 0; }
		else if (a[0] == '-') { fprintf(stderr, "twin: unknown option %s\n", a); usage(); return 2; }
		else elf = a;
	}
	if (!elf && !boot_hex) { usage(); return 2; }
	if (flash_empty && !boot_hex) { fprintf(stderr, "twin: --flash-empty needs --bootloader HEX\n"); return 2; }
	if (elf && access(elf, R_OK)) { fprintf(stderr, "twin: cannot read firmware '%s'\n", elf); return 2; }
	if (boot_hex && access(boot_hex, R_OK)) { fprintf(stderr, "twin: cannot read bootloader '%s' (Debian package arduino-core-avr)\n", boot_hex); return 2; }

	memset(&fw, 0, sizeof fw);
	if (elf && elf_read_firmware(elf, &fw)) { fprintf(stderr, "twin: '%s' is not a readable AVR ELF\n", elf); return 2; }
	have_elf = elf != NULL;
	if (!elf) elf = "(none: bootloader only)";
	avr = avr_make_mcu_by_name("atmega328p");
	if (!avr) { fprintf(stderr, "twin: simavr has no atmega328p\n"); return 2; }
	avr_init(avr);
	if (have_elf) avr_load_firmware(avr, &fw);
	avr->frequency = F_CPU_HZ;
	avr->sleep = sleep_noop;
	avr->log = 0;
	if (boot_hex) {
		char berr[512];
		if (boot_load(avr, boot_hex, !flash_empty, berr, sizeof berr)) { fprintf(stderr, "twin: %s\n", berr); return 2; }
	}
	fast_idle_wanted = fast_idle;
	if (fast_idle && !have_elf) fast_idle = 0;
	else if (fast_idle && !fastidle_init(avr, &fw)) {
		fprintf(stderr, "twin: idle skip OFF (every idle instruction emulated, slower): %s %s "
			"(firmware/twin/fastidle.h \"Symbols\")\n", fastidle_why, elf);
		fast_idle = fast_idle_wanted = 0;	/* app_start() must not turn it back on */
	}

	uint32_t flags = 0;
	avr_ioctl(avr, AVR_IOCTL_UART_GET_FLAGS('0'), &flags);
	flags &= ~(AVR_UART_FLAG_STDIO | AVR_UART_FLAG_POLL_SLEEP);
	avr_ioctl(avr, AVR_IOCTL_UART_SET_FLAGS('0'), &flags);
	uart_in = avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_INPUT);
	avr_irq_register_notify(avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_OUTPUT), uart_out_hook, NULL);
	avr_irq_register_notify(avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_OUT_XON), uart_xon_hook, NULL);
	avr_irq_register_notify(avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_OUT_XOFF), uart_xoff_hook, NULL);
	for (int i = 0; i < NSERVO; i++)	/* PB1, PB2, PB3 = D9, D10, D11 */
		avr_irq_register_notify(avr_io_getirq(avr, AVR_IOCTL_IOPORT_GETIRQ('B'), IOPORT_IRQ_PIN1 + i),
					servo_hook, (void *)(intptr_t)i);
	avr_register_io_write(avr, GPIOR0_ADDR, gpior0_hook, NULL);

	gy87_init(&gy, avr, seed);
	gc_rng ^= seed * 0x2545F4914F6CDD1Dull;	/* the gyrocompass noise follows the seed too */
	if (!gc_rng) gc_rng = 1;
	servo_params_init(&servo_par, servo_supply_v, servo_tau_s, servo_deadband_us, servo_min_us, servo_max_us);
	for (int i = 0; i < NSERVO; i++) servo_model_init(&servo_mod[i], 0.0, 0.0);
	if (have_noise) { gy.sigma_acc = noise[0]; gy.sigma_gyro = noise[1]; gy.sigma_mag = noise[2]; }
	if (have_bias) for (int i = 0; i < 3; i++) gy.gyro_bias[i] = bias[i];
	gy.mag_incl = incl * M_PI / 180.0;
	gy.mag_chip = mag_chip;
	for (int k = 0; k < n_ee_init; k++) {	/* the EEPROM as the board was left (it survives resets) */
		size_t nb = strlen(ee_init_hex[k]) / 2;
		for (size_t j = 0; j < nb; j++) {
			char two[3] = {ee_init_hex[k][2 * j], ee_init_hex[k][2 * j + 1], 0};
			uint8_t b = (uint8_t)strtol(two, NULL, 16);
			avr_eeprom_desc_t ee = {.ee = &b, .offset = (uint16_t)(ee_init_addr[k] + j), .size = 1};
			avr_ioctl(avr, AVR_IOCTL_EEPROM_SET, &ee);
		}
	}
	for (int i = 0; i < 3; i++) {
		if (sens_set & 1) gy.acc_off[i] = sens_acc_off[i];
		if (sens_set & 2) gy.acc_gain[i] = sens_acc_gain[i];
		if (sens_set & 4) gy.mag_off[i] = sens_mag_off[i];
		if (sens_set & 8) gy.mag_gain[i] = sens_mag_gain[i];
	}
	if (sens_set & 16) for (int i = 0; i < 9; i++) gy.mag_soft[i] = sens_soft[i];
	if (sensor_model == SENSOR_DATASHEET) {
		if (have_noise) { fprintf(stderr, "twin: --noise is for --sensor-model thesis (the datasheet model has its own)\n"); return 2; }
		gy87_datasheet_init(&gy, calibrated);
	} else if (calibrated) { fprintf(stderr, "twin: --calibrated needs --sensor-model datasheet\n"); return 2; }
	for (int i = 0; i < 3; i++) gy.att[i] = att0[i] * M_PI / 180.0;
	char err[512];
	if (scenario && gy87_load_table(&gy, scenario, SRC_SCENARIO, err, sizeof err)) { fprintf(stderr, "twin: %s\n", err); return 2; }
	if (counts && gy87_load_table(&gy, counts, SRC_COUNTS, err, sizeof err)) { fprintf(stderr, "twin: %s\n", err); return 2; }
	if (faults) {
		char *dup_ = strdup(faults);
		for (char *t = strtok(dup_, ","); t; t = strtok(NULL, ",")) {
			int f = parse_fault(t);
			if (!f) { fprintf(stderr, "twin: unknown fault '%s'\n", t); return 2; }
			gy.faults |= f;
		}
		gy87_faults_changed(&gy);
		free(dup_);
	}
	if (servo_log_path && !(servo_log = fopen(servo_log_path, "w"))) { fprintf(stderr, "twin: cannot write %s\n", servo_log_path); return 2; }
	if (marker_log_path && !(marker_log = fopen(marker_log_path, "w"))) { fprintf(stderr, "twin: cannot write %s\n", marker_log_path); return 2; }
	if (uart_log_path && !(uart_log = fopen(uart_log_path, "w"))) { fprintf(stderr, "twin: cannot write %s\n", uart_log_path); return 2; }
	if (i2c_log_path && i2c_trace_open(avr, i2c_log_path)) { fprintf(stderr, "twin: cannot write %s\n", i2c_log_path); return 2; }
	if (truth_log_path && !(truth_log = fopen(truth_log_path, "w"))) { fprintf(stderr, "twin: cannot write %s\n", truth_log_path); return 2; }
	if (truth_log) {
		fprintf(truth_log, "# emulated prototype: HS-422 models (supply %.2f V: %.1f deg/s, tau %.4f s, deadband %.2f us)\n"
			"# actual joints on the true base attitude; err_deg = angle to the target (nan: none)\n",
			servo_supply_v, servo_par.rate_dps, servo_par.tau_s, servo_deadband_us);
		if (have_target) fprintf(truth_log, "# target %.4f %.4f at t=0.000000\n", target_deg[0], target_deg[1]);
		fprintf(truth_log, "# t_s cmd1 cmd2 cmd3 act1 act2 act3 roll pitch yaw yaw_e elev err_deg\n");
	}
	if (servo_log) {
		fprintf(servo_log, "# emulated prototype: decoded servo pulses (PB1/PB2/PB3 = D9/D10/D11)\n"
			"# firmware %s; servo_deg = (width - %g)/(%g - %g)*180; joint_deg = 90 - servo_deg\n"
			"# t_rise_s servo width_us servo_deg joint_deg period_us\n",
			elf, servo_min_us, servo_max_us, servo_min_us);
		fflush(servo_log);
	}

	int slave;
	if (openpty(&master, &slave, slave_name, NULL, NULL)) { fprintf(stderr, "twin: openpty: %s\n", strerror(errno)); return 2; }
	struct termios tio;
	tcgetattr(slave, &tio);
	cfmakeraw(&tio);
	cfsetispeed(&tio, B9600);
	cfsetospeed(&tio, B9600);
	tcsetattr(slave, TCSANOW, &tio);
	close(slave);			/* POLLHUP on the master until a client opens the slave */
	fcntl(master, F_SETFL, fcntl(master, F_GETFL) | O_NONBLOCK);
	ino_fd = inotify_init1(IN_NONBLOCK | IN_CLOEXEC);
	if (ino_fd >= 0 && inotify_add_watch(ino_fd, slave_name, IN_OPEN) < 0) {
		close(ino_fd);
		ino_fd = -1;
	}
	if (link_path) {
		unlink(link_path);
		if (symlink(slave_name, link_path)) { fprintf(stderr, "twin: symlink %s: %s\n", link_path, strerror(errno)); return 2; }
	}
	say("pty %s", slave_name);
	if (link_path) say("link %s", link_path);
	if (boot_active) fast_idle = fast_idle_wanted && flash_is_elf();
	say("ready mode=%s seed=%llu fast_idle=%d", lockstep ? "lockstep" : realtime ? "realtime" : "free",
	    (unsigned long long)seed, fast_idle);
	if (boot_active)
		say("event bootloader base=0x%04x spilled=%u app=%s", boot_base, boot_spilled,
		    boot_app_empty(avr) ? "erased" : "kept");

	if (run_before_open) { held = 0; do_reset("power-on"); }
	run_until_cycle = lockstep ? avr->cycle : UINT64_MAX;
	uint64_t next_poll = avr->cycle + POLL_CYCLES;
	uint64_t stop_cycle = duration > 0 ? (uint64_t)llround(duration * F_CPU_HZ) : UINT64_MAX;
	uint64_t next_flush = avr->cycle + F_CPU_HZ / 10;
	int rc = 0;
	rt_ref_wall = wall_now();
	rt_ref_cycle = avr->cycle;

	while (!stop_flag) {
		if (held) { io_poll(10); continue; }
		if (lockstep) {
			/* before a run, every byte the host says it sent must have arrived: the
			 * serial input then lands at the same cycle in every run (determinism) */
			if (run_seq != run_done_seq && pty_rx_total < run_expect_rx) {
				if (wall_now() < rx_wait_deadline) {
					io_poll(2);
					continue;
				}
				/* never run on a partial input: that would silently break determinism */
				say("err run: only %llu of %llu host bytes arrived within %.0f s",
				    (unsigned long long)pty_rx_total, (unsigned long long)run_expect_rx,
				    rx_wait_s);
				run_done_seq = run_seq;
				run_until_nl = 0;
				run_until_cycle = avr->cycle;
				continue;
			}
			if (avr->cycle >= run_until_cycle) {
				if (run_seq != run_done_seq) {
					if (servo_log) fflush(servo_log);
					i2c_trace_flush();
					if (truth_log) fflush(truth_log);
					say("ok run t=%.6f cycle=%llu tx=%llu rx=%llu undelivered=%llu", emu_now(),
					    (unsigned long long)avr->cycle, (unsigned long long)pty_tx_total,
					    (unsigned long long)pty_rx_total, (unsigned long long)rx_undelivered);
					run_done_seq = run_seq;
					run_until_nl = 0;
				}
				io_poll(50);
				continue;
			}
		}
		/* run up to the next I/O poll (or the end of the lockstep budget) in a tight loop */
		uint64_t limit = next_poll < run_until_cycle ? next_poll : run_until_cycle;
		int state;
		do {
			state = avr_run(avr);
			uint16_t sp = (uint16_t)(avr->data[SPL_ADDR] | avr->data[SPH_ADDR] << 8);
			if (sp < sp_min) sp_min = sp;
			if (boot_active) {
				int b = boot_step(avr);
				if (b) { app_start(b); if (held) break; }
			}
			if (fast_idle && cur_marker == IDLE_MARKER) fastidle_step(avr, limit);
		} while (avr->cycle < limit && avr->cycle < run_until_cycle && state != cpu_Done &&
			 state != cpu_Crashed);
		if (state == cpu_Done || state == cpu_Crashed) {
			say("event %s t=%.6f pc=0x%04x", state == cpu_Crashed ? "crashed" : "done", emu_now(), avr->pc);
			rc = state == cpu_Crashed ? 3 : 0;
			break;
		}
		if (avr->cycle >= next_poll) {
			next_poll = avr->cycle + POLL_CYCLES;
			gyrocompass_service();
			if (truth_log && avr->cycle >= next_truth_cycle) {
				truth_log_row();
				next_truth_cycle += (uint64_t)llround(truth_dt * F_CPU_HZ);
				if (next_truth_cycle <= avr->cycle) next_truth_cycle = avr->cycle + 1;
			}
			int wait_ms = 0;
			if (realtime) {
				double ahead = (double)(avr->cycle - rt_ref_cycle) / F_CPU_HZ - (wall_now() - rt_ref_wall);
				if (ahead > 0.002) wait_ms = (int)(ahead * 1000.0);
				else if (ahead < -0.5) {	/* fell behind (loaded machine): do not sprint */
					rt_ref_wall = wall_now();
					rt_ref_cycle = avr->cycle;
				}
			}
			io_poll(wait_ms);
			if (avr->cycle >= next_flush) {
				next_flush = avr->cycle + F_CPU_HZ / 10;
				if (servo_log) fflush(servo_log);
				if (marker_log) fflush(marker_log);
				if (uart_log) fflush(uart_log);
				i2c_trace_flush();
				if (truth_log) fflush(truth_log);
			}
			if (avr->cycle >= stop_cycle) { say("event duration t=%.6f", emu_now()); break; }
		}
	}
	if (servo_log) fclose(servo_log);
	if (marker_log) fclose(marker_log);
	if (uart_log) fclose(uart_log);
	i2c_trace_close();
	if (truth_log) fclose(truth_log);
	if (link_path) unlink(link_path);
	say("bye t=%.6f", emu_now());
	close(master);
	return rc;
}
