/* SPDX-License-Identifier: MIT
 * A worked example of the auvsim C API (docs/library.md): a heading and
 * depth autopilot flies the NPS AUV II through a turn to 090 and a dive
 * from 5 m to 15 m in the sea world; half-way a snapshot is taken, and the
 * second half is flown again from it to show that a restart is exact. Bad
 * use is shown too: a NaN command is refused with a message.
 *
 * Build against an installed auvsim:
 *     cc fly.c $(pkg-config --cflags --libs auvsim) -lm -o fly
 * or with CMake: examples/c/CMakeLists.txt (find_package(auvsim)).
 * Exit status 0 when the vehicle reached both targets and the restart was
 * exact. */
#include <auvsim.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define PI 3.14159265358979323846
#define DEG (PI / 180.0)
#define RPM 1193.662 /* 1.5 m/s */

static double clamp(double v, double lim) { return v > lim ? lim : v < -lim ? -lim : v; }

/* The autopilot: PD on heading to the rudder; depth error to a pitch
 * demand, PD on pitch to the stern planes. + rudder turns to port, + stern
 * pitches the nose down (docs/vehicle-model.md). */
static void autopilot(const auv_state *s, double psi_ref, double z_ref, const double lim[5],
                      double cmd[AUV_COMMAND_LEN])
{
    const double theta = s->euler[1], psi = s->euler[2];
    const double e_psi = atan2(sin(psi_ref - psi), cos(psi_ref - psi));
    const double r = s->nu[5], q = s->nu[4];
    const double z_rate = s->nu[2] * cos(theta) - s->nu[0] * sin(theta);
    const double theta_ref = -clamp(0.3 * (z_ref - s->pos[2]) - 1.0 * z_rate, 20 * DEG);
    cmd[0] = -clamp(1.5 * e_psi - 4.0 * r, lim[0]);
    cmd[1] = -clamp(4.0 * (theta_ref - theta) - 2.0 * q, lim[1]);
    cmd[2] = cmd[3] = 0;
    cmd[4] = RPM;
}

/* Fly from the sim's time to t_end; print every 10 s when verbose. */
static int fly(auv_sim *sim, double t_end, const double lim[5], int verbose)
{
    auv_state s;
    double cmd[AUV_COMMAND_LEN];
    while (auv_sim_time(sim) < t_end - 1e-9) {
        const double t = auv_sim_time(sim);
        if (auv_sim_state(sim, 0, &s, sizeof s) != AUV_OK)
            return -1;
        autopilot(&s, t >= 10 ? 90 * DEG : 0, t >= 30 ? 15 : 5, lim, cmd);
        if (verbose && fmod(t + 1e-9, 10.0) < 1e-6)
            printf("%6.1f %8.2f %8.2f %7.2f %8.1f %8.2f %8.2f\n", t, s.pos[0], s.pos[1],
                   s.pos[2], fmod(s.euler[2] / DEG + 360, 360), cmd[0] / DEG, cmd[1] / DEG);
        if (auv_sim_set_command(sim, 0, cmd, AUV_COMMAND_LEN) != AUV_OK ||
            auv_sim_step(sim, 1) != AUV_OK) {
            fprintf(stderr, "fly: %s\n", auv_sim_error(sim));
            return -1;
        }
    }
    return 0;
}

int main(void)
{
    auv_config cfg;
    auv_config_init(&cfg, sizeof cfg);
    cfg.world = "sea";
    cfg.dt = 0.02;
    auv_sim *sim;
    auv_error err;
    if (auv_sim_create(&cfg, &sim, &err) != AUV_OK) {
        fprintf(stderr, "fly: %s (%s)\n", err.msg, auv_status_name(err.code));
        return 1;
    }
    printf("auvsim %s: %s in the %s world\n", auv_version(), auv_sim_vehicle_name(sim),
           auv_sim_world_name(sim));
    double lim[AUV_COMMAND_LEN];
    auv_sim_limits(sim, lim, AUV_COMMAND_LEN);

    /* Start at 5 m, 1.5 m/s, heading north, propeller at speed. */
    auv_state s;
    auv_sim_state(sim, 0, &s, sizeof s);
    s.pos[2] = 5;
    s.nu[0] = 1.5;
    s.act[4] = RPM;
    auv_sim_set_state(sim, 0, &s, sizeof s);

    /* Bad use is an error with a message, never a crash. */
    const double bad[AUV_COMMAND_LEN] = {0, NAN, 0, 0, RPM};
    const auv_status st = auv_sim_set_command(sim, 0, bad, AUV_COMMAND_LEN);
    printf("a NaN command: %s: %s\n", auv_status_name(st), auv_sim_error(sim));

    printf("%6s %8s %8s %7s %8s %8s %8s\n", "t s", "x m", "y m", "z m", "hdg deg", "rud deg",
           "stn deg");
    if (fly(sim, 40, lim, 1) != 0)
        return 1;
    const size_t size = auv_sim_snapshot_size(sim);
    unsigned char *snap = malloc(size), *end1 = malloc(size), *end2 = malloc(size);
    size_t written;
    if (!snap || !end1 || !end2 || auv_sim_snapshot_save(sim, snap, size, &written) != AUV_OK)
        return 1;
    if (fly(sim, 90, lim, 1) != 0)
        return 1;
    auv_sim_state(sim, 0, &s, sizeof s);
    auv_sim_snapshot_save(sim, end1, size, &written);

    /* The second half again, from the snapshot. */
    if (auv_sim_snapshot_load(sim, snap, size) != AUV_OK) {
        fprintf(stderr, "fly: %s\n", auv_sim_error(sim));
        return 1;
    }
    fly(sim, 90, lim, 0);
    auv_sim_snapshot_save(sim, end2, size, &written);
    const int exact = memcmp(end1, end2, size) == 0;

    auv_forces f;
    auv_sim_forces(sim, 0, &f, sizeof f);
    const double hdg_err = atan2(sin(s.euler[2] - 90 * DEG), cos(s.euler[2] - 90 * DEG)) / DEG;
    printf("final: heading %.1f deg (asked 90), depth %.2f m (asked 15), surge force %.2f N\n",
           fmod(s.euler[2] / DEG + 360, 360), s.pos[2], f.tau[0]);
    printf("restart from the snapshot at t = 40 s: %s\n",
           exact ? "byte-identical" : "DIFFERENT");
    const int ok = fabs(hdg_err) < 2 && fabs(s.pos[2] - 15) < 0.5 && exact;
    printf("%s\n", ok ? "targets reached" : "targets NOT reached");
    free(snap);
    free(end1);
    free(end2);
    auv_sim_destroy(sim);
    return ok ? 0 : 1;
}
