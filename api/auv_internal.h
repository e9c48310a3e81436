/* SPDX-License-Identifier: MIT
 * What the api/ sources share: the sim behind the opaque handle. Internal:
 * never installed. */
#ifndef AUVSIM_AUV_INTERNAL_H
#define AUVSIM_AUV_INTERNAL_H

#include "auvsim.h"

#include "dyn.h"
#include "eng.h"
#include "wld.h"

#include <stdbool.h>

#define AUV_MSG 512

struct auv_sim {
    dyn_vehicle vehicle;  /* the fleet reads its own copy */
    wld_world world;      /* env.floor_ctx points here: the sim never moves */
    dyn_env env;          /* the world's env with the current */
    eng_fleet_def def;    /* what the fleet was made from (remade after a blow-up) */
    eng_fleet *fleet;
    int count;
    double dt;
    dyn_integrator integ;
    uint64_t n;           /* steps taken: t = n dt, as `auvsim run` counts */
    dyn_faults *faults;   /* per vehicle, NULL until the first fault (auv_faults.c) */

    /* A blow-up stops the sim: steps are refused until a snapshot loads. */
    bool blown;
    char blown_msg[AUV_MSG];

    /* Pacing (time_scale > 0): step n is due at wall_ref + (n - n_ref) dt / scale. */
    double scale;
    double wall_ref;
    uint64_t n_ref;
    uint64_t late;
    double slipped;
    double last_call_wall;

    char err[AUV_MSG];
    char notes[AUV_MSG * 4];
    char world_label[256];
};

/* Record a failure in the sim's message (returns code, for `return fail(...)`). */
auv_status auv_fail(const auv_sim *sim, auv_status code, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
/* Clear the sim's message: the call succeeded. */
auv_status auv_ok(const auv_sim *sim);
/* Fill an auv_error (may be NULL); returns code. */
auv_status auv_error_set(auv_error *err, auv_status code, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

/* Make (or remake) the fleet from sim->def, states and commands copied from
 * `from` when it is not NULL. */
auv_status auv_fleet_make(auv_sim *sim, const dyn_state *states, const dyn_command *cmds,
                          auv_error *err);
/* Restart the pacing reference at the current step. */
void auv_pacing_reset(auv_sim *sim);

double auv_now_s(void);

/* auv_faults.c: the holds of the faults in force on the commands, before a
 * step (as eng_sim applies them after the tape and the controller); true
 * when any vehicle has a fault (a snapshot then carries them). */
void auv_faults_apply(auv_sim *sim);
bool auv_faults_any(const auv_sim *sim);

#endif
