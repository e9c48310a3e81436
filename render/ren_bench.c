/* SPDX-License-Identifier: MIT
 * Benchmark support (issue 7): what `auvsim bench frames` needs from the
 * renderer beyond the frame functions the window uses. The benchmark draws
 * with ren_frame_begin / ren_draw_scene / ren_frame_end like the window;
 * these only let it wait for the GPU and switch between two headless
 * contexts (the VTRA frames and the static-mesh ceiling, interleaved frame
 * by frame so that both see the same machine). */
#include "ren_internal.h"

#include <epoxy/egl.h>

void ren_finish(ren_ctx *r)
{
    if (r->backend != REN_BACKEND_NULL)
        glFinish();
}

int ren_make_current(ren_ctx *r)
{
    if (r->backend != REN_BACKEND_HEADLESS)
        return 0;
    return eglMakeCurrent(r->egl_display, EGL_NO_SURFACE, EGL_NO_SURFACE, r->egl_context) ? 0
                                                                                          : -1;
}
