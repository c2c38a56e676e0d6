/* servo_model.c - HS-422 servo dynamics (see servo_model.h) */
#include "servo_model.h"
#include "hw_facts.h"

#include <math.h>

void servo_params_init(servo_params_t *p, double supply_v, double tau_s, double deadband_us,
		       double min_us, double max_us)
{
	/* datasheet: 0.21 s / 60 deg at 4.8 V, 0.16 s / 60 deg at 6.0 V; linear in between */
	double v = supply_v < 4.8 ? 4.8 : supply_v > 6.0 ? 6.0 : supply_v;
	double s_per_60 = HW_SERVO_SPEED_S_PER_60DEG_AT_4V8 + (v - 4.8) * (HW_SERVO_SPEED_S_PER_60DEG_AT_6V0 - HW_SERVO_SPEED_S_PER_60DEG_AT_4V8) / (6.0 - 4.8);
	p->rate_dps = 60.0 / s_per_60;
	p->tau_s = tau_s > 0 ? tau_s : 0;
	p->deadband_deg = deadband_us * 180.0 / (max_us - min_us);
}

void servo_model_init(servo_model_t *s, double pos_deg, double t)
{
	s->pos = s->cmd = pos_deg;
	s->t = t;
	s->have_cmd = 0;
}

void servo_model_advance(servo_model_t *s, const servo_params_t *p, double t)
{
	double dt = t - s->t;
	if (dt <= 0)
		return;
	s->t = t;
	double e = s->cmd - s->pos, half = 0.5 * p->deadband_deg;
	double mag = fabs(e), sgn = e < 0 ? -1.0 : 1.0;
	if (mag <= half)
		return;		/* inside the deadband: the motor does not drive */
	double knee = p->rate_dps * p->tau_s;	/* |error| below which the lag, not the rate, limits */
	if (knee < half)
		knee = half;
	if (mag > knee) {	/* saturated: a ramp at w_max */
		double t_ramp = (mag - knee) / p->rate_dps;
		if (dt <= t_ramp) {
			s->pos += sgn * p->rate_dps * dt;
			return;
		}
		dt -= t_ramp;
		mag = knee;
	}
	if (p->tau_s <= 0) {	/* pure rate limit: stops at the deadband edge */
		s->pos = s->cmd - sgn * half;
		return;
	}
	/* exponential approach |e|(t) = mag exp(-t / tau), stopping at the deadband edge */
	double t_stop = p->tau_s * log(mag / half);
	if (dt >= t_stop)
		s->pos = s->cmd - sgn * half;
	else
		s->pos = s->cmd - sgn * mag * exp(-dt / p->tau_s);
}

void servo_model_command(servo_model_t *s, const servo_params_t *p, double t, double cmd_deg)
{
	servo_model_advance(s, p, t);
	s->cmd = cmd_deg;
	s->have_cmd = 1;
}
