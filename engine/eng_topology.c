/* SPDX-License-Identifier: MIT
 * Machine topology and thread placement through hwloc. */
#define _GNU_SOURCE
#include "eng.h"

#include <hwloc.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

struct eng_topo {
    hwloc_topology_t topo; /* NULL when hwloc could not load one */
    eng_topology info;
};

eng_topo *eng_topo_create(void)
{
    eng_topo *t = calloc(1, sizeof *t);
    if (!t)
        abort();
    long n = sysconf(_SC_NPROCESSORS_ONLN);
    t->info.cores = t->info.pus = n > 0 ? (int)n : 1;
    t->info.numa = 1;
    if (hwloc_topology_init(&t->topo) == 0 && hwloc_topology_load(t->topo) == 0) {
        int cores = hwloc_get_nbobjs_by_type(t->topo, HWLOC_OBJ_CORE);
        int pus = hwloc_get_nbobjs_by_type(t->topo, HWLOC_OBJ_PU);
        int numa = hwloc_get_nbobjs_by_type(t->topo, HWLOC_OBJ_NUMANODE);
        if (cores > 0)
            t->info.cores = cores;
        if (pus > 0)
            t->info.pus = pus;
        if (numa > 0)
            t->info.numa = numa;
        snprintf(t->info.desc, sizeof t->info.desc, "hwloc: %d cores, %d PUs, %d NUMA node%s",
                 t->info.cores, t->info.pus, t->info.numa, t->info.numa == 1 ? "" : "s");
    } else {
        if (t->topo)
            hwloc_topology_destroy(t->topo);
        t->topo = NULL;
        snprintf(t->info.desc, sizeof t->info.desc,
                 "hwloc could not load the topology; %d CPUs from sysconf", t->info.cores);
    }
    return t;
}

void eng_topo_destroy(eng_topo *t)
{
    if (!t)
        return;
    if (t->topo)
        hwloc_topology_destroy(t->topo);
    free(t);
}

eng_topology eng_topo_info(const eng_topo *t) { return t->info; }

int eng_topo_pin_self(eng_topo *t, eng_role role, int index, char *why, size_t why_size)
{
    if (!t->topo) {
        snprintf(why, why_size, "no hwloc topology: not pinned");
        return -1;
    }
    int cores = t->info.cores;
    int core;
    switch (role) {
    case ENG_ROLE_DYNAMICS: core = 0; break;
    case ENG_ROLE_WORKER: core = index % cores; break;
    case ENG_ROLE_RENDER: core = cores - 1; break;
    default: core = cores > 2 ? cores - 2 : cores - 1; break;
    }
    hwloc_obj_t obj = hwloc_get_obj_by_type(t->topo, HWLOC_OBJ_CORE, (unsigned)core);
    if (!obj)
        obj = hwloc_get_obj_by_type(t->topo, HWLOC_OBJ_PU, (unsigned)core);
    if (!obj || !obj->cpuset) {
        snprintf(why, why_size, "core %d not found: not pinned", core);
        return -1;
    }
    hwloc_bitmap_t set = hwloc_bitmap_dup(obj->cpuset);
    hwloc_bitmap_singlify(set); /* one PU of the core, so the thread does not migrate */
    int rc = hwloc_set_cpubind(t->topo, set, HWLOC_CPUBIND_THREAD);
    hwloc_bitmap_free(set);
    if (rc != 0) {
        snprintf(why, why_size, "binding to core %d refused (%s): running unpinned", core,
                 "hwloc_set_cpubind failed");
        return -1;
    }
    snprintf(why, why_size, "core %d", core);
    return core;
}
