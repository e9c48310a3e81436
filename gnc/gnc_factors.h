/* SPDX-License-Identifier: MIT
 * Internal to gnc/: the hooks by which the pilot (gnc_pilot.c) runs the
 * mission factors of issue 12 (gnc_factors.c: faults; gnc_sonar.c: the
 * sonar; gnc_replan.c: detours and emergency plans). */
#ifndef AUVSIM_GNC_FACTORS_H
#define AUVSIM_GNC_FACTORS_H

#include "gnc.h"

/* An event on the pilot's queue (gnc_pilot.c). */
void gnc_pilot_event(gnc_pilot *p, double t, const char *kind, int leg, const char *fmt, ...)
    __attribute__((format(printf, 5, 6)));

/* At gnc_pilot_init. */
void gnc_fx_init(gnc_pilot *p);
/* After the sensors are read at an update: strike the faults whose time or
 * condition has come (events), apply the sensor faults to p->meas, scan
 * the sonar when due. */
void gnc_fx_sense(gnc_pilot *p, const dyn_state *s, double t, double h);
/* After the guidance, before the autopilot: the replanner (a detour round
 * what the sonar sees on the leg; the emergency plan on a fault the vehicle
 * cannot fly through) and the limits a fault puts on the references. */
void gnc_fx_guide(gnc_pilot *p, double t, double h);
/* After the autopilot (and in manual or done): the jammed fins and the
 * propeller's limit hold whatever was commanded. */
void gnc_fx_actuate(gnc_pilot *p, dyn_command *cmd);
/* The detour or return leg being flown instead of the mission's step, or
 * NULL. */
const gnc_step *gnc_fx_current(const gnc_pilot *p);
/* A detour or return leg was reached: 1 when it was one of those (the
 * replanner moves on), 0 for a mission step (the pilot moves on). */
int gnc_fx_leg_reached(gnc_pilot *p, double t);

/* The replanner (gnc_replan.c). */
void gnc_replan_obstacles(gnc_pilot *p, double t);
void gnc_replan_emergency(gnc_pilot *p, double t, const char *reason);

#endif
