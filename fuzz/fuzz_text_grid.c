/* SPDX-License-Identifier: MIT
 * libFuzzer harness: the auvsim text grid (ter_load_text). */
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
    char path[128];
    fuzz_write("in.grid", data, size, path, sizeof path);
    ter_grid g;
    ter_error e;
    ter_status s = ter_load_text(&g, path, &e);
    fuzz_check_load(s, &g, &e, path);
    return 0;
}
