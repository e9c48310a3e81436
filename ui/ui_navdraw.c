/* SPDX-License-Identifier: MIT
 * The navigator's uncertainty in the window (issue 12): its position
 * covariance drawn as the ellipse that holds the true position with
 * probability UI_NAV_CONFIDENCE (95 %) when the error is Gaussian, from
 * the full 2x2 covariance (the Kalman filter's P, or the TAN particle
 * cloud's, which replaces it), and the TAN particles themselves. The
 * numbers come from the mission's report (the dynamics thread copied them
 * into the snapshot): render/ draws lines and dots and knows nothing of
 * the navigator. */
#include "ui_internal.h"

#include <math.h>

bool ui_nav_ellipse(double pxx, double pxy, double pyy, double conf, double *major,
                    double *minor, double *angle)
{
    const double a = pxx, b = pxy, c = pyy;
    if (!(isfinite(a) && isfinite(b) && isfinite(c)) || a < 0 || c < 0 ||
        !(conf > 0 && conf < 1))
        return false;
    /* The eigenvalues of [[a b] [b c]]: m +- d. */
    const double m = 0.5 * (a + c), d = hypot(0.5 * (a - c), b);
    const double l1 = m + d;
    double l2 = m - d;
    if (l2 < 0) {
        if (l2 < -1e-9 * (l1 > 1 ? l1 : 1))
            return false; /* not positive semi-definite */
        l2 = 0;
    }
    /* |e|^2 / l of a 2-D Gaussian is chi-square with 2 degrees of
     * freedom: P(r <= k) = 1 - exp(-k^2 / 2). */
    const double k = sqrt(-2.0 * log(1.0 - conf));
    *major = k * sqrt(l1);
    *minor = k * sqrt(l2);
    *angle = d > 0 ? 0.5 * atan2(2.0 * b, a - c) : 0.0;
    return true;
}

/* The horizontal position covariance the navigator states is the
 * filter's (dvl, tan: P's position block, the particle cloud's for tan),
 * else dead reckoning's isotropic variance; the truth has none. */
bool ui_nav_cov_ellipse(const gnc_nav *n, double *major, double *minor, double *angle)
{
    double xx = n->var_xy, xy = 0, yy = n->var_xy;
    if (n->mode == GNC_NAV_DVL || n->mode == GNC_NAV_TAN) {
        xx = n->P[0][0];
        xy = 0.5 * (n->P[0][1] + n->P[1][0]);
        yy = n->P[1][1];
    }
    return (xx > 0 || yy > 0) &&
           ui_nav_ellipse(xx, xy, yy, UI_NAV_CONFIDENCE, major, minor, angle);
}

void ui_nav_draw(ui_app *a, const ren_camera *c, const ui_mission_report *rep)
{
    ren_ctx *r = a->ren;
    const gnc_nav *n = &rep->pilot.nav;
    const ren_rgba est = {0.30f, 0.85f, 1.0f, 1.0f}, cloud = {0.55f, 0.80f, 1.0f, 0.75f};
    const ren_pos tru = {a->snap.state.pos[0], a->snap.state.pos[1], a->snap.state.pos[2]};
    const ren_pos e = {n->pos[0], n->pos[1], n->pos[2]};
    /* The particles first, under the estimate's cross and its ellipse. */
    const int np = rep->particle_count < UI_MISSION_PARTICLES ? rep->particle_count
                                                              : UI_MISSION_PARTICLES;
    for (int i = 0; i < np; i++) {
        const ren_pos q = {e.x + rep->particle_dxy[i][0], e.y + rep->particle_dxy[i][1], e.z};
        ren_2d_marker_world(r, c, q, REN_MARK_DOT, 3.0f, 0, cloud);
    }
    const ren_pos link[2] = {e, tru};
    ren_2d_polyline_world(r, c, link, 2, 1.5f, est);
    ren_2d_marker_world(r, c, e, REN_MARK_CROSS, 14.0f, 0, est);
    double maj, min, ang;
    if (!ui_nav_cov_ellipse(n, &maj, &min, &ang))
        return;
    enum { K = 64 };
    ren_pos pts[K + 1];
    const double ca = cos(ang), sa = sin(ang);
    for (int k = 0; k <= K; k++) {
        const double t = 2 * DYN_PI * k / K, u = maj * cos(t), v = min * sin(t);
        pts[k] = (ren_pos){e.x + u * ca - v * sa, e.y + u * sa + v * ca, e.z};
    }
    ren_2d_polyline_world(r, c, pts, K + 1, 2.0f, est);
}
