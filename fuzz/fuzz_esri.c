/* SPDX-License-Identifier: MIT
 * libFuzzer harness: ESRI ASCII grids, the built-in reader
 * (ter_load_esri_ascii). The input up to its first NUL byte is the .asc,
 * the rest (when there is a NUL) its .prj. */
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
    char path[128], prj[128];
    fuzz_write("in.asc", data, a, path, sizeof path);
    if (b < size || a < size)
        fuzz_write("in.prj", data + b, size - b, prj, sizeof prj);
    else {
        snprintf(prj, sizeof prj, "%s/in.prj", fuzz_dir());
        unlink(prj);
    }
    ter_grid g;
    ter_error e;
    ter_status s = ter_load_esri_ascii(&g, path, &e);
    fuzz_check_load(s, &g, &e, path);
    return 0;
}
