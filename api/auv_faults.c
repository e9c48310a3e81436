/* SPDX-License-Identifier: MIT
 * Actuator faults through the embedding API: dynamics' own faults
 * (dyn_faults.c), struck per vehicle and applied to the commands before
 * every step, as eng_sim applies a tape's fault lines for `auvsim run`, so
 * that a tape replayed through the library gives the same bits. They are
 * the plant's: the caller's later commands do not lift them. */
#include "auv_internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

_Static_assert(AUV_FAULT_RUDDER_JAM == (int)DYN_FAULT_RUDDER_JAM &&
                   AUV_FAULT_STERN_JAM == (int)DYN_FAULT_STERN_JAM &&
                   AUV_FAULT_BOW_JAM == (int)DYN_FAULT_BOW_JAM &&
                   AUV_FAULT_RUDDER_LOST == (int)DYN_FAULT_RUDDER_LOST &&
                   AUV_FAULT_STERN_LOST == (int)DYN_FAULT_STERN_LOST &&
                   AUV_FAULT_BOW_LOST == (int)DYN_FAULT_BOW_LOST &&
                   AUV_FAULT_PROP_LOST == (int)DYN_FAULT_PROP_LOST &&
                   AUV_FAULT_PROP_LIMIT == (int)DYN_FAULT_PROP_LIMIT &&
                   AUV_FAULT_KINDS == (int)DYN_FAULT_KIND_COUNT,
               "auvsim.h's fault kinds are dyn_fault_kind's");

const char *auv_fault_kind_name(int kind)
{
    return kind >= 0 && kind < AUV_FAULT_KINDS ? dyn_fault_kind_name(kind) : NULL;
}

bool auv_faults_any(const auv_sim *sim)
{
    if (!sim->faults)
        return false;
    for (int i = 0; i < sim->count; i++)
        if (sim->faults[i].struck)
            return true;
    return false;
}

void auv_faults_apply(auv_sim *sim)
{
    if (!sim->faults)
        return;
    dyn_command *c = eng_fleet_commands(sim->fleet);
    for (int i = 0; i < sim->count; i++)
        if (sim->faults[i].struck)
            dyn_faults_apply(&sim->faults[i], &sim->vehicle, &c[i]);
}

static auv_status check(const auv_sim *sim, int vehicle, const char *fn)
{
    if (!sim)
        return AUV_ERR_NULL;
    if (vehicle < 0 || vehicle >= sim->count)
        return auv_fail(sim, AUV_ERR_ARGUMENT, "%s: vehicle %d: this sim has vehicles 0 to %d",
                        fn, vehicle, sim->count - 1);
    return AUV_OK;
}

/* The faults of every vehicle, made on the first fault. */
static dyn_faults *faults_of(auv_sim *sim)
{
    if (!sim->faults) {
        sim->faults = malloc((size_t)sim->count * sizeof *sim->faults);
        if (!sim->faults)
            return NULL;
        for (int i = 0; i < sim->count; i++)
            dyn_faults_init(&sim->faults[i]);
    }
    return sim->faults;
}

auv_status auv_sim_fault(auv_sim *sim, int vehicle, int kind, double value)
{
    auv_status st = check(sim, vehicle, "auv_sim_fault");
    if (st != AUV_OK)
        return st;
    if (kind < 0 || kind >= AUV_FAULT_KINDS)
        return auv_fail(sim, AUV_ERR_ARGUMENT,
                        "auv_sim_fault: kind %d: the kinds are 0 (rudder_jam) to %d (prop_limit)",
                        kind, AUV_FAULT_KINDS - 1);
    const int takes = dyn_fault_kind_takes(kind);
    const char *name = dyn_fault_kind_name(kind);
    if (takes != DYN_FAULT_TAKES_NOTHING && !isfinite(value))
        return auv_fail(sim, AUV_ERR_NONFINITE, "auv_sim_fault: %s: value is %g", name, value);
    if (takes == DYN_FAULT_TAKES_ANGLE && !(fabs(value) <= 90 * DYN_DEG))
        return auv_fail(sim, AUV_ERR_ARGUMENT,
                        "auv_sim_fault: %s: angle %g rad: -pi/2 to pi/2 (the fin's limit clips "
                        "it)",
                        name, value);
    if (takes == DYN_FAULT_TAKES_FRACTION && !(value >= 0 && value < 1))
        return auv_fail(sim, AUV_ERR_ARGUMENT,
                        "auv_sim_fault: %s: fraction %g: 0 to below 1 of the rpm limit", name,
                        value);
    dyn_faults *f = faults_of(sim);
    if (!f)
        return auv_fail(sim, AUV_ERR_MEMORY, "auv_sim_fault: out of memory");
    dyn_faults_strike(&f[vehicle], kind, takes == DYN_FAULT_TAKES_NOTHING ? 0 : value);
    /* In force at once: auv_sim_command and the forces see the hold. */
    dyn_faults_apply(&f[vehicle], &sim->vehicle, &eng_fleet_commands(sim->fleet)[vehicle]);
    return auv_ok(sim);
}

auv_status auv_sim_faults(const auv_sim *sim, int vehicle, auv_faults *out, size_t size)
{
    auv_status st = check(sim, vehicle, "auv_sim_faults");
    if (st != AUV_OK)
        return st;
    if (!out)
        return auv_fail(sim, AUV_ERR_NULL, "auv_sim_faults: out is NULL");
    if (size != sizeof *out)
        return auv_fail(sim, AUV_ERR_SIZE, "auv_sim_faults: size %zu, auv_faults is %zu", size,
                        sizeof *out);
    dyn_faults none;
    dyn_faults_init(&none);
    const dyn_faults *f = sim->faults ? &sim->faults[vehicle] : &none;
    memset(out, 0, sizeof *out);
    out->struck = f->struck;
    out->count = f->count;
    out->held = f->held;
    for (int a = 0; a < AUV_COMMAND_LEN; a++)
        out->hold[a] = f->hold[a];
    out->rpm_fraction = f->rpm_fraction;
    return auv_ok(sim);
}

auv_status auv_sim_clear_faults(auv_sim *sim, int vehicle)
{
    auv_status st = check(sim, vehicle, "auv_sim_clear_faults");
    if (st != AUV_OK)
        return st;
    if (sim->faults)
        dyn_faults_init(&sim->faults[vehicle]);
    return auv_ok(sim);
}
