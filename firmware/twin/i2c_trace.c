/* i2c_trace.c - see i2c_trace.h. */
#include <stdint.h>
#include <stdio.h>

#include <simavr/avr_twi.h>
#include <simavr/sim_io.h>
#include <simavr/sim_irq.h>

#include "i2c_trace.h"

static FILE *trace;
static avr_t *trace_avr;

static void trace_hook(struct avr_irq_t *irq, uint32_t value, void *param)
{
	(void)irq;
	if (!trace) return;
	avr_twi_msg_irq_t m;
	m.u.v = value;
	fprintf(trace, "%.7f %c %02x %02x %02x\n",
		(double)trace_avr->cycle / (double)trace_avr->frequency, (int)(intptr_t)param,
		m.u.twi.msg, m.u.twi.addr, m.u.twi.data);
}

int i2c_trace_open(avr_t *avr, const char *path)
{
	trace = fopen(path, "w");
	if (!trace) return -1;
	trace_avr = avr;
	fprintf(trace, "# emulated I2C bus (simavr TWI messages): t_s dir msg addr data\n"
		"# dir M = master (ATmega328P), S = slave answer; msg bits START 01 STOP 02 "
		"ADDR 04 ACK 08 WRITE 10 READ 20\n");
	/* simavr calls the most recently registered hook first: registered after the GY-87,
	 * the master's message is logged before the slave's answer it provokes */
	avr_irq_register_notify(avr_io_getirq(avr, AVR_IOCTL_TWI_GETIRQ(0), TWI_IRQ_OUTPUT),
				trace_hook, (void *)(intptr_t)'M');
	avr_irq_register_notify(avr_io_getirq(avr, AVR_IOCTL_TWI_GETIRQ(0), TWI_IRQ_INPUT),
				trace_hook, (void *)(intptr_t)'S');
	return 0;
}

void i2c_trace_flush(void)
{
	if (trace) fflush(trace);
}

void i2c_trace_close(void)
{
	if (trace) fclose(trace);
	trace = NULL;
}
