/*
 * simavr_trace.c - a development tool of web/ (not used by the tests): runs the firmware on
 * simavr 1.6 with the harness's GY-87 (firmware/twin/gy87.c) and prints "cycle pc" after every
 * instruction, sending the byte 'a' at cycle A, so that web/tools/js_trace.mjs can find the first
 * instruction at which avr8js's timing departs from simavr's.
 *   cc -O2 -o build/simavr_trace simavr_trace.c ../firmware/twin/gy87.c -I../firmware/twin -lsimavr -lm
 *   simavr_trace firmware.elf N A > trace.txt
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <simavr/sim_avr.h>
#include <simavr/sim_elf.h>
#include <simavr/sim_io.h>
#include <simavr/avr_uart.h>
#include "gy87.h"

static void sleep_noop(avr_t *a, avr_cycle_count_t howlong) { (void)a; (void)howlong; }

int main(int argc, char **argv)
{
	if (argc < 4) { fprintf(stderr, "usage: simavr_trace firmware.elf N A\n"); return 2; }
	elf_firmware_t fw;
	memset(&fw, 0, sizeof fw);
	if (elf_read_firmware(argv[1], &fw)) return 2;
	long n = atol(argv[2]);
	unsigned long long at = strtoull(argv[3], NULL, 10);
	avr_t *avr = avr_make_mcu_by_name("atmega328p");
	avr_init(avr);
	avr_load_firmware(avr, &fw);
	avr->frequency = 16000000;
	avr->sleep = sleep_noop;
	avr->log = 0;
	uint32_t flags = 0;
	avr_ioctl(avr, AVR_IOCTL_UART_GET_FLAGS('0'), &flags);
	flags &= ~(AVR_UART_FLAG_STDIO | AVR_UART_FLAG_POLL_SLEEP);
	avr_ioctl(avr, AVR_IOCTL_UART_SET_FLAGS('0'), &flags);
	avr_irq_t *uart_in = avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_INPUT);
	static gy87_t gy;
	gy87_init(&gy, avr, 1);
	avr_reset(avr);
	gy87_reset(&gy);
	int sent = 0;
	for (long i = 0; i < n; i++) {
		if (!sent && avr->cycle >= at) { avr_raise_irq(uart_in, 'a'); sent = 1; }
		avr_run(avr);
		printf("%llu %x\n", (unsigned long long)avr->cycle, avr->pc);
	}
	return 0;
}
