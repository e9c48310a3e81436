/* SPDX-License-Identifier: MIT
 * The stress campaign's results (auvsim stress, docs/campaigns.md): what a
 * pass counts, the table it prints, and the machine-readable shard file
 * (`--out F.json`) that `auvsim stress merge` combines into the same table.
 * Everything here decomposes over vehicles: counts and times add up, worsts
 * are maxima, and the state digest is a sum over vehicles of a hash of each
 * vehicle's index and final state, so that shards merged in any order give
 * the digest of the unsharded run. Internal to app/. */
#ifndef AUVSIM_APP_STRESS_H
#define AUVSIM_APP_STRESS_H

#include "dyn.h"

#include <stdint.h>
#include <stdio.h>

enum { STRESS_V_FLOOR, STRESS_V_WALL, STRESS_V_SURFACE, STRESS_V_NONFINITE, STRESS_V_ENERGY,
       STRESS_V_COUNT };

/* Default tolerances of the checks (docs/constraints.md derives the contact
 * penetrations at the top speed they cover); --tolerance replaces them. */
#define TOL_WALL 0.05      /* m beyond a pool wall (the solver holds concrete within 1 cm) */
#define TOL_FLOOR 0.05     /* m below a sand, rock or concrete floor (slop 1-2 cm) */
#define TOL_FLOOR_SILT 0.5 /* m into silt, which is made to let the hull sink in */

/* The shard file's format; a file of another format is refused. */
#define STRESS_SHARD_FORMAT "auvsim-stress-shard/1"
/* Violations listed in the table (all of them are in the shard files). */
#define STRESS_LIST_MAX 20

/* What defines a campaign: two shards merge only when these are equal. */
typedef struct stress_campaign {
    char world[256];
    char vehicle_file[512]; /* "" for the built-in vehicle */
    uint64_t vehicle_hash;  /* of the vehicle's parameters and stations */
    long vehicles;
    double seconds;
    long seed;
    int passes;
    double dt[2];
    double tol_floor, tol_wall; /* m (silt: its own tolerance, scaled alike) */
    double freeboard;
    int missions; /* --missions: the vehicles fly seeded missions under their autopilots */
} stress_campaign;

/* One vehicle's violations of one kind in one pass. */
typedef struct stress_violation {
    int pass;     /* 1-based */
    int kind;     /* STRESS_V_* */
    long vehicle; /* index in the campaign, 0-based */
    double t_first;
    double worst;
    long samples;
} stress_violation;

typedef struct stress_viol_total {
    long count;    /* violating samples */
    long vehicles; /* vehicles with at least one */
    double worst;
} stress_viol_total;

typedef struct stress_pass {
    long contacts[DYN_MAT_COUNT];
    stress_viol_total v[STRESS_V_COUNT];
    double vehicle_s;
    long steps;
    double wall_s;
    long clipped;
    uint64_t digest;
    char mode[64];
    int threads;
} stress_pass;

/* A run's or a merge's results: the vehicles [first, first + count). */
typedef struct stress_result {
    stress_campaign c;
    int shard_k, shard_n; /* 1..N of N; 1 of 1 when not sharded */
    long first, count;
    stress_pass pass[2];
    stress_violation *list; /* sorted by (pass, vehicle, kind) */
    long list_count, list_cap;
} stress_result;

const char *stress_violation_name(int kind);
void stress_result_free(stress_result *r);
int stress_result_add_violation(stress_result *r, const stress_violation *v);

/* The vehicles of shard k (1..n) of a campaign of `vehicles`: contiguous,
 * sizes differing by at most one. */
void stress_shard_range(long vehicles, int k, int n, long *first, long *count);

/* A vehicle's contribution to the state digest. */
uint64_t stress_vehicle_digest(long index, const dyn_state *s);
uint64_t stress_vehicle_hash(const dyn_vehicle *v);

/* The table; timing columns (wall s, vehicle-steps/s, execution) are the
 * only lines that differ between runs of the same campaign. `only` >= 0: the
 * run was of that vehicle alone. */
void stress_print_table(FILE *f, const stress_result *r, long only);
/* The command that runs vehicle i alone (printed with each violation). */
void stress_reproduce_command(char *buf, size_t size, const stress_campaign *c, long vehicle);

/* The shard file, written through a temporary file and renamed. Return 0,
 * or -1 with "file: reason" in msg. */
int stress_write_json(const char *path, const stress_result *r, char *msg, size_t size);
int stress_read_json(const char *path, stress_result *r, char *msg, size_t size);
/* Shards into one result: every shard 1..N exactly once, all of the same
 * campaign and version. Returns 0, or -1 with "file: reason" in msg. */
int stress_merge(const char *const *paths, int npaths, stress_result *out, char *msg,
                 size_t size);

#endif
