/* SPDX-License-Identifier: MIT
 * Set-ups that several test sources share, written once: the default
 * vehicle, a VTRA mesh's
 * buffers and the bit-for-bit comparison of two meshes (terrain, paging),
 * and the headless mission fleet that `mission run` flies (the window's
 * mission and fault tests compare the window against it). */
#ifndef AUVSIM_TEST_HARNESS_SIM_H
#define AUVSIM_TEST_HARNESS_SIM_H

#include "eng.h"
#include "gnc.h"
#include "ter.h"

/* The default vehicle (dyn_vehicle_load_or_default with no file), loaded
 * on the first call, which the main thread makes; exits when it cannot be
 * loaded. Read-only: every test source shares it. */
const dyn_vehicle *test_vehicle(void);

/* Buffers of the capacity ter_vtra_capacity gives for p; 0 on success, 1
 * (all freed, *m zeroed) when the capacity or an allocation fails. */
int test_mesh_alloc(ter_mesh *m, const ter_vtra_params *p);
void test_mesh_free(ter_mesh *m);

/* 0 when a and b are the same mesh: every vertex, triangle and block bit
 * for bit, bounds included (vertex x, y relative to each one's origin, to
 * 2 cm: an incremental update keeps its origin); 1 with the first
 * difference on stderr otherwise. */
int test_same_mesh(const ter_mesh *a, const ter_mesh *b);

/* `mission run`'s set-up (app/cmd_mission.c): the pilot p initialised for
 * mission m (dt 0.01 s, 10 Hz autopilot) and one serial fleet of vehicle v
 * in env whose control hook is that pilot, at the mission's start state and
 * commands. NULL, with the reason on stderr, when either refuses. The
 * caller destroys the fleet, then frees the pilot (gnc_pilot_free). */
eng_fleet *test_mission_fleet(gnc_pilot *p, const gnc_mission *m, const dyn_vehicle *v,
                              const dyn_env *env);

#endif
