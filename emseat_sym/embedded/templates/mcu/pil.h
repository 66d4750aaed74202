/*
 * pil.h - the I/O of the processor-in-the-loop program (pil.c), written by
 * `emseat export mcu`. Two implementations: pil_semihost.c on the Cortex-M4F (QEMU's
 * mps2-an386: semihosting files, SysTick), pil_stdio.c on the host (stdio, no clock).
 */
#ifndef EMSEAT_PIL_H
#define EMSEAT_PIL_H

#include <stdint.h>

/* Open states.bin for reading and currents.bin for writing; 0 on success. */
int pil_open(void);

/* Read exactly `bytes` bytes of states.bin; 0 on success. */
int pil_read(void *buf, uint32_t bytes);

/* Append exactly `bytes` bytes to currents.bin; 0 on success. */
int pil_write(const void *buf, uint32_t bytes);

/* Close both files. */
void pil_close(void);

/* Print a line of text (no newline added). */
void pil_say(const char *text);

/* The clock's reading and the ticks from `start` to `end` (0 where there is no clock). */
uint32_t pil_clock(void);
uint32_t pil_elapsed(uint32_t start, uint32_t end);

#endif /* EMSEAT_PIL_H */
