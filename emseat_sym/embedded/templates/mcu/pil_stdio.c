/*
 * pil_stdio.c - the host's I/O of the processor-in-the-loop program (see pil.h): the
 * files in the working folder through stdio; no clock.
 */
#include <stdio.h>

#include "pil.h"

static FILE *pil_in, *pil_out;

int pil_open(void)
{
    pil_in = fopen("states.bin", "rb");
    pil_out = fopen("currents.bin", "wb");
    return (pil_in != NULL && pil_out != NULL) ? 0 : 1;
}

int pil_read(void *buf, uint32_t bytes)
{
    return fread(buf, 1, bytes, pil_in) == bytes ? 0 : 1;
}

int pil_write(const void *buf, uint32_t bytes)
{
    return fwrite(buf, 1, bytes, pil_out) == bytes ? 0 : 1;
}

void pil_close(void)
{
    if (pil_in != NULL) {
        fclose(pil_in);
        pil_in = NULL;
    }
    if (pil_out != NULL) {
        fclose(pil_out);
        pil_out = NULL;
    }
}

void pil_say(const char *text)
{
    fputs(text, stdout);
}

uint32_t pil_clock(void)
{
    return 0;
}

uint32_t pil_elapsed(uint32_t start, uint32_t end)
{
    return end - start;
}
