/*
 * pil_semihost.c - the bare-metal side of the processor-in-the-loop program (see pil.h)
 * for the Cortex-M4F of QEMU's mps2-an386 board: the vector table and reset handler
 * (copy .data, clear .bss, enable the FPU, run main, exit), the files through ARM
 * semihosting (BKPT 0xAB) and the SysTick as the clock.
 *
 * The SysTick counts the processor clock, which QEMU's mps2 boards run at 25 MHz; under
 * `-icount shift=0` QEMU executes one instruction per nanosecond of virtual time, so one
 * tick is 40 instructions.
 */
#include <stddef.h>
#include <stdint.h>

#include "pil.h"

int main(void);

extern uint32_t _stack_top, _data_load, _data_start, _data_end, _bss_start, _bss_end;

#define SYST_CSR (*(volatile uint32_t *)0xE000E010u)
#define SYST_RVR (*(volatile uint32_t *)0xE000E014u)
#define SYST_CVR (*(volatile uint32_t *)0xE000E018u)
#define SCB_CPACR (*(volatile uint32_t *)0xE000ED88u)
#define SYST_MASK 0x00FFFFFFu

enum {
    SYS_OPEN = 0x01, SYS_CLOSE = 0x02, SYS_WRITE0 = 0x04, SYS_WRITE = 0x05,
    SYS_READ = 0x06, SYS_EXIT = 0x18
};
#define ADP_STOPPED_APPLICATION_EXIT 0x20026u
#define ADP_STOPPED_RUNTIME_ERROR 0x20023u

static int32_t pil_semihost(uint32_t op, const void *arg)
{
    register uint32_t r0 __asm__("r0") = op;
    register const void *r1 __asm__("r1") = arg;
    __asm__ volatile("bkpt 0xab" : "+r"(r0) : "r"(r1) : "memory");
    return (int32_t)r0;
}

static void pil_exit(uint32_t reason)
{
    for (;;) {
        (void)pil_semihost(SYS_EXIT, (const void *)reason);
    }
}

void pil_reset_handler(void);
static void pil_fault_handler(void);

/* The vector table: initial stack pointer, then the handlers (mps2_an386.ld keeps it at
 * address 0). */
typedef struct pil_vectors {
    const void *stack_top;
    void (*handlers[15])(void);
} pil_vectors_t;

__attribute__((section(".vectors"), used))
static const pil_vectors_t pil_vectors = {
    &_stack_top,
    {pil_reset_handler, pil_fault_handler, pil_fault_handler, pil_fault_handler,
     pil_fault_handler, pil_fault_handler, NULL, NULL, NULL, NULL, pil_fault_handler,
     pil_fault_handler, NULL, pil_fault_handler, pil_fault_handler}
};

static void pil_fault_handler(void)
{
    pil_say("pil: processor fault\n");
    pil_exit(ADP_STOPPED_RUNTIME_ERROR);
}

void pil_reset_handler(void)
{
    const uint32_t *src = &_data_load;
    uint32_t *dst;
    for (dst = &_data_start; dst < &_data_end;) {
        *dst++ = *src++;
    }
    for (dst = &_bss_start; dst < &_bss_end;) {
        *dst++ = 0u;
    }
    SCB_CPACR |= 0xFu << 20;              /* full access to coprocessors 10, 11: the FPU */
    __asm__ volatile("dsb\n\tisb" ::: "memory");
    SYST_RVR = SYST_MASK;
    SYST_CVR = 0u;
    SYST_CSR = 0x5u;                      /* enabled, processor clock, no interrupt */
    pil_exit(main() == 0 ? ADP_STOPPED_APPLICATION_EXIT : ADP_STOPPED_RUNTIME_ERROR);
}

static int32_t pil_in = -1, pil_out = -1;

static int32_t pil_file(const char *name, uint32_t mode)
{
    uint32_t len = 0;
    uint32_t block[3];
    while (name[len] != '\0') {
        ++len;
    }
    block[0] = (uint32_t)name;
    block[1] = mode;
    block[2] = len;
    return pil_semihost(SYS_OPEN, block);
}

int pil_open(void)
{
    pil_in = pil_file("states.bin", 1u);  /* "rb" */
    pil_out = pil_file("currents.bin", 5u); /* "wb" */
    return (pil_in >= 0 && pil_out >= 0) ? 0 : 1;
}

int pil_read(void *buf, uint32_t bytes)
{
    uint32_t block[3];
    block[0] = (uint32_t)pil_in;
    block[1] = (uint32_t)buf;
    block[2] = bytes;
    return pil_semihost(SYS_READ, block) == 0 ? 0 : 1;   /* the bytes not read */
}

int pil_write(const void *buf, uint32_t bytes)
{
    uint32_t block[3];
    block[0] = (uint32_t)pil_out;
    block[1] = (uint32_t)buf;
    block[2] = bytes;
    return pil_semihost(SYS_WRITE, block) == 0 ? 0 : 1;  /* the bytes not written */
}

void pil_close(void)
{
    if (pil_in >= 0) {
        (void)pil_semihost(SYS_CLOSE, &pil_in);
        pil_in = -1;
    }
    if (pil_out >= 0) {
        (void)pil_semihost(SYS_CLOSE, &pil_out);
        pil_out = -1;
    }
}

void pil_say(const char *text)
{
    (void)pil_semihost(SYS_WRITE0, text);
}

uint32_t pil_clock(void)
{
    return SYST_CVR;
}

uint32_t pil_elapsed(uint32_t start, uint32_t end)
{
    return (start - end) & SYST_MASK;     /* SysTick counts down */
}
