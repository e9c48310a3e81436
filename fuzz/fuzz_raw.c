/* SPDX-License-Identifier: MIT
 * libFuzzer harness: raw float32 grids with their FILE.hdr sidecar, through
 * ter_load's dispatch. The input up to its first NUL byte is the .hdr, the
 * rest the float32 data. */
#include "fuzz_grid_common.h"

int LLVMFuzzerInitialize(int *argc, char ***argv)
{
    (void)argc;
    (void)argv;
    fuzz_dir();
    return 0;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    size_t a, b;
    fuzz_split(data, size, &a, &b);
    char path[128], hdr[128];
    fuzz_write("in.f32.hdr", data, a, hdr, sizeof hdr);
    fuzz_write("in.f32", data + b, size - b, path, sizeof path);
    ter_grid g;
    ter_error e;
    ter_status s = ter_load(&g, path, &e);
    fuzz_check_load(s, &g, &e, path);
    return 0;
}
