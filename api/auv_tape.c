/* SPDX-License-Identifier: MIT
 * Tapes through the embedding API: the thesis's recorder format read by
 * dynamics/'s parser, so that a caller replays exactly the commands
 * `auvsim run` would (the same doubles, the same steps). */
#include "auv_internal.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

_Static_assert(AUV_SENSOR_FAULT_KINDS == DYN_SENSOR_FAULT_COUNT,
               "auvsim.h's sensor fault kinds are dyn_sensor_fault_name's");

struct auv_tape {
    dyn_tape tape;
};

auv_status auv_tape_load(const char *path, auv_tape **out, auv_error *err)
{
    if (out)
        *out = NULL;
    if (!path || !out)
        return auv_error_set(err, AUV_ERR_NULL, "auv_tape_load: %s is NULL",
                             !path ? "path" : "out");
    auv_tape *t = calloc(1, sizeof *t);
    if (!t)
        return auv_error_set(err, AUV_ERR_MEMORY, "out of memory");
    dyn_error derr;
    if (dyn_tape_load(path, &t->tape, &derr) != 0) {
        free(t);
        FILE *probe = fopen(path, "r");
        const auv_status code = probe ? AUV_ERR_PARSE : AUV_ERR_FILE;
        if (probe)
            fclose(probe);
        return auv_error_set(err, code, "%s", derr.msg);
    }
    *out = t;
    return AUV_OK;
}

void auv_tape_free(auv_tape *tape)
{
    if (!tape)
        return;
    dyn_tape_free(&tape->tape);
    free(tape);
}

auv_status auv_tape_init(const auv_tape *tape, auv_state *state, size_t size, double *cmd,
                         size_t n)
{
    if (!tape)
        return AUV_ERR_NULL;
    if ((state && size != sizeof *state) || (cmd && n != AUV_COMMAND_LEN))
        return AUV_ERR_SIZE;
    const dyn_state *s = &tape->tape.init;
    if (state) {
        memcpy(state->pos, s->pos, sizeof state->pos);
        memcpy(state->quat, s->quat, sizeof state->quat);
        memcpy(state->nu, s->nu, sizeof state->nu);
        memcpy(state->act, s->act, sizeof state->act);
        dyn_state_euler(s, &state->euler[0], &state->euler[1], &state->euler[2]);
    }
    if (cmd)
        memcpy(cmd, tape->tape.init_cmd.act, n * sizeof *cmd);
    return AUV_OK;
}

int auv_tape_event_count(const auv_tape *tape) { return tape ? tape->tape.event_count : 0; }

auv_status auv_tape_event(const auv_tape *tape, int i, double *t, int *actuator, double *value)
{
    if (!tape || !t || !actuator || !value)
        return AUV_ERR_NULL;
    if (i < 0 || i >= tape->tape.event_count)
        return AUV_ERR_ARGUMENT;
    const dyn_tape_event *e = &tape->tape.events[i];
    *t = e->t;
    *actuator = e->key;
    *value = e->value;
    return AUV_OK;
}

double auv_tape_duration(const auv_tape *tape) { return tape ? dyn_tape_duration(&tape->tape) : 0; }

int auv_tape_fault_count(const auv_tape *tape) { return tape ? tape->tape.fault_count : 0; }

auv_status auv_tape_fault(const auv_tape *tape, int i, double *t, int *kind, double *value)
{
    if (!tape || !t || !kind || !value)
        return AUV_ERR_NULL;
    if (i < 0 || i >= tape->tape.fault_count)
        return AUV_ERR_ARGUMENT;
    const dyn_tape_fault *f = &tape->tape.faults[i];
    *t = f->t;
    *kind = f->kind;
    *value = f->value;
    return AUV_OK;
}

const char *auv_sensor_fault_kind_name(int kind)
{
    return kind >= 0 && kind < AUV_SENSOR_FAULT_KINDS ? dyn_sensor_fault_name(kind) : NULL;
}

int auv_tape_sensor_fault_count(const auv_tape *tape)
{
    return tape ? tape->tape.sensor_fault_count : 0;
}

auv_status auv_tape_sensor_fault(const auv_tape *tape, int i, double *t, int *kind,
                                 double *value)
{
    if (!tape || !t || !kind || !value)
        return AUV_ERR_NULL;
    if (i < 0 || i >= tape->tape.sensor_fault_count)
        return AUV_ERR_ARGUMENT;
    const dyn_tape_sensor_fault *f = &tape->tape.sensor_faults[i];
    *t = f->t;
    *kind = f->kind;
    *value = f->value;
    return AUV_OK;
}
