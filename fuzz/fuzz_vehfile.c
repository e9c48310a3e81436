/* SPDX-License-Identifier: MIT
 * libFuzzer harness: vehicle files (dyn_vehicle_parse). A file that loads
 * must save through its document and load again to the same parameters. */
#include "dyn.h"
#include "fuzz_common.h"

int LLVMFuzzerInitialize(int *argc, char ***argv)
{
    (void)argc;
    (void)argv;
    fuzz_dir();
    return 0;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static dyn_vehicle v, w; /* large: off the stack */
    dyn_vehicle_doc *doc = NULL;
    dyn_error err;
    if (dyn_vehicle_parse((const char *)data, size, "in.h", &v, &doc, &err) != 0) {
        FUZZ_CHECK(doc == NULL);
        FUZZ_CHECK(strchr(err.msg, '\n') == NULL);
        return 0;
    }
    char out[128];
    snprintf(out, sizeof out, "%s/out.h", fuzz_dir());
    FUZZ_CHECK(dyn_vehicle_save(doc, &v, out, &err) == 0);
    dyn_vehicle_doc_free(doc);
    doc = NULL;
    if (dyn_vehicle_load(out, &w, &doc, &err) != 0) {
        fprintf(stderr, "the saved vehicle does not load: %s\n", err.msg);
        abort();
    }
    dyn_vehicle_doc_free(doc);
    FUZZ_CHECK(w.station_count == v.station_count);
    for (int i = 0; i < DYN_PARAM_COUNT; i++)
        FUZZ_CHECK(w.p[i] == v.p[i] || (w.p[i] != w.p[i] && v.p[i] != v.p[i]));
    for (int i = 0; i < v.station_count; i++)
        FUZZ_CHECK(w.station_x[i] == v.station_x[i]);
    return 0;
}
