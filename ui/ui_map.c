/* SPDX-License-Identifier: MIT
 * The satellite view as a map (issue 14): render/ draws the floor as a
 * shaded bathymetry map with depth contours under an orthographic camera;
 * over it, in the 2-D batch and in world coordinates, go the track, the
 * vehicle's arrow, a scale bar, north, and the colour legend. Missions add
 * their path and waypoints here through ren_2d_polyline_world and
 * ren_2d_marker_world. Render thread, panel lock held. */
#include "ui_internal.h"

#include <math.h>
#include <stdio.h>

void ui_map_draw(ui_app *a, const ren_scene *sc)
{
    ren_ctx *r = a->ren;
    const ren_camera *c = &sc->cam;
    const float W = (float)a->width, H = (float)a->height, lh = (float)a->line_h;
    if (sc->trail)
        ren_2d_trail(r, c, 2.5f, (ren_rgba){1.0f, 0.45f, 0.10f, 0.95f});
    const ren_pos veh = {sc->H[12], sc->H[13], sc->H[14]};
    const double heading = atan2(sc->H[1], sc->H[0]);
    ren_2d_marker_world(r, c, veh, REN_MARK_ARROW, 18.0f, heading, (ren_rgba){1, 1, 1, 1});
    /* Scale bar bottom-left, above the status line; north top-centre. */
    const ren_rgba fg = {0.92f, 0.94f, 0.96f, 1};
    ren_2d_scale_bar(r, c, 16, H - lh - 16, 220, fg);
    ren_2d_rect(r, W / 2 - 14, 4, 28, lh + 18, (ren_rgba){0, 0, 0, 0.45f});
    ren_2d_line(r, W / 2, 8, W / 2 - 6, 20, 2, fg);
    ren_2d_line(r, W / 2, 8, W / 2 + 6, 20, 2, fg);
    ren_2d_text(r, W / 2 - ren_text_width(r, "N") / 2, 20, "N", fg);
    if (!sc->terrain)
        return; /* the pool: no bathymetry, no legend */
    /* The legend bottom-right: depth in metres. */
    const float lw = 280, lx = W - lw - 50, ly = H - lh - 52;
    ren_2d_rect(r, lx - 8, ly - lh - 6, lw + 56, 2 * lh + 36, (ren_rgba){0, 0, 0, 0.55f});
    char buf[64];
    snprintf(buf, sizeof buf, "depth, m (contours every %.0f m)", ren_contour_interval(r, c));
    ren_2d_text(r, lx, ly - lh - 2, buf, fg);
    ren_2d_legend(r, lx, ly, lw, 12, sc->ramp_min, sc->ramp_max, fg);
}
