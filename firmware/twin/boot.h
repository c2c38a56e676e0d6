/*
 * boot.h - the emulated UNO's real bootloader: Debian's optiboot in the top of the flash.
 *
 * With --bootloader HEX the harness loads an Intel HEX bootloader (optiboot_atmega328.hex of
 * arduino-core-avr, at 0x7E00) into the emulated flash and starts there (the UNO's BOOTRST
 * fuse); the application below it is the firmware ELF (kept) or erased flash (--flash-empty,
 * all 0xFF, as a new chip). A reset the harness means as "DTR" or the reset button (a client
 * opening the pty, the "reset" command) sets MCUSR = EXTRF, so optiboot stays in the
 * bootloader and answers avrdude's STK500 (-c arduino) for about a second; optiboot writes
 * the flash with SPM (simavr implements it) and ends with a watchdog reset into the
 * application.
 *
 * Two things the harness does for the hardware (each only where the emulation differs):
 *  - simavr 1.6 keeps WDE set after a watchdog reset (real hardware clears it once software
 *    clears WDRF, which optiboot does first), so the board would reset every 16 ms: at the
 *    bootloader's entry with WDRF set, the harness clears MCUSR and WDE/WDIE of WDTCSR itself;
 *  - this optiboot build is 532 B: its appStart (watchdog off, jump to 0) lies at 0x8004-0x8013,
 *    beyond the 32 KiB flash, where a chip has no memory (simavr wraps the call to 0x0004, as
 *    the chip's 14-bit PC would). When the PC leaves the bootloader the harness does what
 *    appStart does (watchdog off, PC = 0); with an erased application it holds the MCU until
 *    the next reset instead of executing 0xFFFF words.
 */
#ifndef TWIN_BOOT_H
#define TWIN_BOOT_H

#include <stddef.h>
#include <stdint.h>
#include <simavr/sim_avr.h>

extern int boot_active;			/* a bootloader is loaded */
extern uint32_t boot_base;		/* its lowest address (0x7E00 for optiboot) */
extern uint32_t boot_spilled;		/* bytes of the HEX beyond the flash (not loaded) */
extern uint64_t boot_app_starts, boot_wdt_fixes, boot_dtr_resets;

/* load HEX into the flash; erase the application area first unless keep_app. 0 or -1 (err) */
int boot_load(avr_t *avr, const char *hex, int keep_app, char *err, size_t n);
/* after avr_reset() for an external reset (DTR, reset button): MCUSR = EXTRF, PC = boot_base */
void boot_external_reset(avr_t *avr);
/* after every instruction (the PC is that of the next one): the two fixes above. Returns 1 when the application starts now
 * (PC = 0), 2 when it would start but the application flash is erased (hold the MCU), else 0 */
int boot_step(avr_t *avr);
/* 1 if the application flash (below boot_base) is erased */
int boot_app_empty(const avr_t *avr);

#endif
