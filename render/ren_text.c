/* SPDX-License-Identifier: MIT
 * Text: a font found through fontconfig, rasterised by SDL2_ttf (FreeType)
 * once at start-up into a 512 x 512 coverage atlas (ASCII 32..126), so a
 * frame of panels costs no FreeType work and no allocation. SDL2_ttf's
 * surfaces are the only SDL type used in render/; the window and events
 * stay in ui/'s platform file. */
#include "ren_internal.h"

#include <SDL_ttf.h>
#include <fontconfig/fontconfig.h>
#include <stdio.h>
#include <string.h>

static int find_font(const char *pattern, char *path, size_t size)
{
    if (!FcInit())
        return -1;
    FcPattern *pat = FcNameParse((const FcChar8 *)pattern);
    if (!pat)
        return -1;
    FcConfigSubstitute(NULL, pat, FcMatchPattern);
    FcDefaultSubstitute(pat);
    FcResult res;
    FcPattern *match = FcFontMatch(NULL, pat, &res);
    FcPatternDestroy(pat);
    if (!match)
        return -1;
    FcChar8 *file = NULL;
    int rc = -1;
    if (FcPatternGetString(match, FC_FILE, 0, &file) == FcResultMatch && file) {
        snprintf(path, size, "%s", (const char *)file);
        rc = 0;
    }
    FcPatternDestroy(match);
    return rc;
}

int ren_text_init(ren_ctx *r, uint8_t *atlas, ren_error *err)
{
    /* The white texel for solid fills: the atlas's top-left 2x2. */
    atlas[0] = atlas[1] = atlas[REN_ATLAS] = atlas[REN_ATLAS + 1] = 255;
    r->white_u = 1.0f / REN_ATLAS;
    r->white_v = 1.0f / REN_ATLAS;
    r->line_h = r->def.font_px + 4;
    if (!r->def.text)
        return 0;
    char path[1024];
    const char *pattern = r->def.font ? r->def.font : "DejaVu Sans:style=Book";
    if (find_font(pattern, path, sizeof path) != 0) {
        snprintf(err->msg, sizeof err->msg, "text: fontconfig found no font for '%s'", pattern);
        return -1;
    }
    if (!TTF_WasInit() && TTF_Init() != 0) {
        snprintf(err->msg, sizeof err->msg, "text: TTF_Init: %s", TTF_GetError());
        return -1;
    }
    TTF_Font *font = TTF_OpenFont(path, r->def.font_px);
    if (!font) {
        snprintf(err->msg, sizeof err->msg, "text: %.300s: %.150s", path, TTF_GetError());
        return -1;
    }
    r->line_h = TTF_FontLineSkip(font);
    int pen_x = 4, pen_y = 0, row_h = 0;
    SDL_Color white = {255, 255, 255, 255};
    for (int c = 32; c < 127; c++) {
        ren_glyph *g = &r->glyph[c - 32];
        int minx, maxx, miny, maxy, adv;
        if (TTF_GlyphMetrics(font, (Uint16)c, &minx, &maxx, &miny, &maxy, &adv) != 0)
            adv = r->def.font_px / 2;
        g->advance = adv;
        if (c == ' ')
            continue;
        SDL_Surface *s = TTF_RenderGlyph_Blended(font, (Uint16)c, white);
        if (!s)
            continue;
        SDL_Surface *conv = SDL_ConvertSurfaceFormat(s, SDL_PIXELFORMAT_ARGB8888, 0);
        SDL_FreeSurface(s);
        if (!conv)
            continue;
        if (pen_x + conv->w + 1 > REN_ATLAS) {
            pen_x = 0;
            pen_y += row_h + 1;
            row_h = 0;
        }
        if (pen_y + conv->h > REN_ATLAS) {
            SDL_FreeSurface(conv);
            break;
        }
        if (pen_y == 0 && pen_x < 4)
            pen_x = 4;
        SDL_LockSurface(conv);
        for (int y = 0; y < conv->h; y++) {
            const uint32_t *src = (const uint32_t *)((const uint8_t *)conv->pixels + y * conv->pitch);
            for (int x = 0; x < conv->w; x++)
                atlas[(pen_y + y) * REN_ATLAS + pen_x + x] = (uint8_t)(src[x] >> 24);
        }
        SDL_UnlockSurface(conv);
        g->w = conv->w;
        g->h = conv->h;
        g->u0 = (float)pen_x / REN_ATLAS;
        g->v0 = (float)pen_y / REN_ATLAS;
        g->u1 = (float)(pen_x + conv->w) / REN_ATLAS;
        g->v1 = (float)(pen_y + conv->h) / REN_ATLAS;
        pen_x += conv->w + 1;
        if (conv->h > row_h)
            row_h = conv->h;
        SDL_FreeSurface(conv);
    }
    TTF_CloseFont(font);
    r->have_font = true;
    return 0;
}

float ren_text_width(const ren_ctx *r, const char *text)
{
    if (!r->have_font)
        return 0;
    float w = 0;
    for (const unsigned char *p = (const unsigned char *)text; *p; p++) {
        int c = (*p >= 32 && *p < 127) ? *p : '?';
        w += (float)r->glyph[c - 32].advance;
    }
    return w;
}

int ren_text_height(const ren_ctx *r) { return r->line_h; }
