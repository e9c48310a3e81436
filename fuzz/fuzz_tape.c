/* SPDX-License-Identifier: MIT
 * libFuzzer harness: tapes (dyn_tape_parse). A tape that parses must be
 * within the bounds of dyn.h, play to its end, and survive the recorder:
 * written back (init, every event, end) it parses again with the same
 * end and the same final commands. */
#include "dyn.h"
#include "fuzz_common.h"

#include <math.h>

int LLVMFuzzerInitialize(int *argc, char ***argv)
{
    (void)argc;
    (void)argv;
    fuzz_dir();
    return 0;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    dyn_tape tape, back;
    dyn_error err;
    if (dyn_tape_parse((const char *)data, size, "in.tape", &tape, &err) != 0) {
        FUZZ_CHECK(strchr(err.msg, '\n') == NULL);
        FUZZ_CHECK(strncmp(err.msg, "in.tape", 7) == 0);
        return 0;
    }
    const double end = dyn_tape_duration(&tape);
    FUZZ_CHECK(isfinite(end) && end >= 0 && end <= DYN_TAPE_MAX_TIME + 10);
    for (int i = 0; i < tape.event_count; i++) {
        FUZZ_CHECK(isfinite(tape.events[i].t) && isfinite(tape.events[i].value));
        FUZZ_CHECK(i == 0 || tape.events[i].t >= tape.events[i - 1].t);
    }
    /* Play it: every event is applied by the end. */
    dyn_tape_player p;
    dyn_tape_player_init(&p, &tape);
    dyn_command cmd = tape.init_cmd, rec = tape.init_cmd;
    int applied = dyn_tape_player_advance(&p, end, 0.01, &cmd);
    FUZZ_CHECK(applied == tape.event_count);
    /* Record it again and read it back. */
    char path[128];
    snprintf(path, sizeof path, "%s/out.tape", fuzz_dir());
    dyn_tape_writer w;
    FUZZ_CHECK(dyn_tape_writer_open(&w, path, "fuzz", &tape.init, &err) == 0);
    for (int i = 0; i < tape.event_count; i++) {
        rec.act[tape.events[i].key] = tape.events[i].value;
        if (i + 1 == tape.event_count || tape.events[i + 1].t != tape.events[i].t)
            FUZZ_CHECK(dyn_tape_writer_command(&w, tape.events[i].t, &rec) == 0);
    }
    FUZZ_CHECK(dyn_tape_writer_close(&w, end) == 0);
    if (dyn_tape_load(path, &back, &err) != 0) {
        fprintf(stderr, "the recorded tape does not read back: %s\n", err.msg);
        abort();
    }
    FUZZ_CHECK(back.has_end && back.end == end);
    dyn_tape_player_init(&p, &back);
    dyn_command cmd2 = back.init_cmd;
    dyn_tape_player_advance(&p, end, 0.01, &cmd2);
    for (int a = 0; a < DYN_ACT_COUNT; a++)
        FUZZ_CHECK(cmd2.act[a] == cmd.act[a]);
    dyn_tape_free(&back);
    dyn_tape_free(&tape);
    return 0;
}
