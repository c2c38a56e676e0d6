/* boot.c - see boot.h */
#include <stdio.h>
#include <string.h>
#include <simavr/sim_hex.h>
#include "boot.h"

#define MCUSR_ADDR 0x54			/* data-space addresses (ATmega328P datasheet) */
#define WDTCSR_ADDR 0x60
#define EXTRF 0x02
#define WDRF 0x08
#define WDE 0x08
#define WDIE 0x40
#define WDCE 0x10

int boot_active;
uint32_t boot_base;
uint32_t boot_spilled;
uint64_t boot_app_starts, boot_wdt_fixes, boot_dtr_resets;

/* a write as the CPU's store would do it: through the I/O module's handler (the watchdog's
 * timer follows WDTCSR only through it) */
static void io_write(avr_t *avr, uint16_t addr, uint8_t v)
{
	int io = addr - 32;
	if (avr->io[io].w.c) avr->io[io].w.c(avr, addr, v, avr->io[io].w.param);
	else avr->data[addr] = v;
}

/* optiboot's watchdogConfig(WATCHDOG_OFF): the timed sequence WDCE|WDE, then 0 */
static void watchdog_off(avr_t *avr)
{
	io_write(avr, WDTCSR_ADDR, WDCE | WDE);
	io_write(avr, WDTCSR_ADDR, 0);
	avr->data[WDTCSR_ADDR] &= (uint8_t)~(WDE | WDIE);
}

int boot_load(avr_t *avr, const char *hex, int keep_app, char *err, size_t n)
{
	ihex_chunk_p chunks = NULL;
	int nc = read_ihex_chunks(hex, &chunks);
	if (nc <= 0) {
		snprintf(err, n, "cannot read bootloader '%s' (Intel HEX)", hex);
		return -1;
	}
	uint32_t lo = UINT32_MAX, size = avr->flashend + 1;
	for (int i = 0; i < nc; i++)
		if (chunks[i].size && chunks[i].baseaddr < lo) lo = chunks[i].baseaddr;
	if (lo == UINT32_MAX || lo >= size || lo < size / 2) {
		snprintf(err, n, "bootloader '%s' starts at 0x%X: not in the upper half of the %u B flash",
			 hex, lo, size);
		free_ihex_chunks(chunks);
		return -1;
	}
	if (!keep_app) memset(avr->flash, 0xFF, lo);	/* erased flash, as a new chip */
	boot_spilled = 0;
	for (int i = 0; i < nc; i++)
		for (uint32_t k = 0; k < chunks[i].size; k++) {
			uint32_t a = chunks[i].baseaddr + k;
			if (a < size) avr->flash[a] = chunks[i].data[k];
			else boot_spilled++;
		}
	free_ihex_chunks(chunks);
	boot_base = lo;
	boot_active = 1;
	avr->reset_pc = lo;			/* BOOTRST: the reset vector is the bootloader */
	avr->pc = lo;
	avr->codeend = avr->flashend;		/* the application may be written anywhere below */
	return 0;
}

void boot_external_reset(avr_t *avr)
{
	if (!boot_active) return;
	avr->data[MCUSR_ADDR] = EXTRF;
	avr->pc = boot_base;
	boot_dtr_resets++;
}

int boot_app_empty(const avr_t *avr)
{
	for (uint32_t a = 0; a < boot_base; a++)
		if (avr->flash[a] != 0xFF) return 0;
	return 1;
}

int boot_step(avr_t *avr)
{
	static int in_boot = 1;
	uint32_t pc = avr->pc;
	if (pc >= boot_base) {
		in_boot = 1;
		/* entry: the first instruction(s), before optiboot reads MCUSR */
		if (pc <= boot_base + 2 && (avr->data[MCUSR_ADDR] & WDRF)) {
			io_write(avr, MCUSR_ADDR, 0);
			avr->data[MCUSR_ADDR] = 0;
			watchdog_off(avr);
			boot_wdt_fixes++;
		}
		return 0;
	}
	if (!in_boot) return 0;
	/* the PC left the bootloader: optiboot's appStart (watchdog off, jump to 0). This build's
	 * appStart lies at 0x8004, beyond the flash: simavr wraps the rcall to 0x0004 (as the
	 * chip's 14-bit PC would); the harness does what appStart does */
	in_boot = 0;
	watchdog_off(avr);
	avr->pc = 0;
	if (boot_app_empty(avr)) return 2;
	boot_app_starts++;
	return 1;
}
