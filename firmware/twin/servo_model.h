/*
 * servo_model.h - the HS-422 hobby servo as the emulated prototype moves it (firmware/twin).
 *
 * Each servo follows the pulse widths it is sent: the command (joint angle, degrees, from the
 * width by the sketch's map: joint = 90 - (w - 544) * 180 / 1856) is taken over at the pulse's
 * falling edge, and the actual angle theta moves toward it as
 *
 *     d theta / dt = clamp((cmd - theta) / tau, -w_max, +w_max)      while |cmd - theta| > db/2
 *
 * and stands still inside the deadband |cmd - theta| <= db/2 (db = deadband in degrees,
 * 8 us by default: the HS-422 datasheet's "dead band width 8 usec"). w_max is the datasheet's
 * operating speed at the supply voltage: 0.21 s/60 deg at 4.8 V, 0.16 s/60 deg at 6.0 V
 * (linear in between); tau is the first-order lag of the position loop (default 0.03 s, an
 * assumption: the datasheet gives none). Between two commands the motion is integrated in
 * closed form (a ramp at w_max until |error| = w_max tau, then an exponential with time constant
 * tau, stopping at db/2), so the state at any time is exact, not a numerical integration.
 */
#ifndef TWIN_SERVO_MODEL_H
#define TWIN_SERVO_MODEL_H

typedef struct {
	double rate_dps;	/* w_max, deg/s */
	double tau_s;		/* first-order lag time constant, s (0: a pure rate limit) */
	double deadband_deg;	/* full deadband width, degrees */
} servo_params_t;

typedef struct {
	double pos;		/* actual joint angle, deg */
	double cmd;		/* commanded joint angle, deg */
	double t;		/* time of pos, s */
	int have_cmd;		/* a pulse has been seen since power-up */
} servo_model_t;

/* parameters for a supply voltage (4.8..6.0 V), time constant and deadband (us -> deg) */
void servo_params_init(servo_params_t *p, double supply_v, double tau_s, double deadband_us,
		       double min_us, double max_us);
void servo_model_init(servo_model_t *s, double pos_deg, double t);
/* advance to time t (>= s->t) under the current command */
void servo_model_advance(servo_model_t *s, const servo_params_t *p, double t);
/* a new command at time t (advances first) */
void servo_model_command(servo_model_t *s, const servo_params_t *p, double t, double cmd_deg);

#endif
