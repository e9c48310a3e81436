/* SPDX-License-Identifier: MIT
 * ter_mosaic_internal.h: the pieces of ter_mosaic.c that the paged mosaic
 * (ter_tiles.c) shares, so that both place every file alike. GDAL builds
 * only; not public. */
#ifndef AUVSIM_TER_MOSAIC_INTERNAL_H
#define AUVSIM_TER_MOSAIC_INTERNAL_H

#include "ter.h"

#include <gdal.h>
#include <ogr_srs_api.h>

/* One opened cell (file) of a mosaic. */
typedef struct ter__mosaic_src {
    GDALDatasetH ds;
    OGRSpatialReferenceH srs; /* owned by ds, may be NULL */
    double gt[6];
    double w, s, e, n; /* extent in the mosaic CRS */
    int direct;        /* on the mosaic's lattice in its CRS: copied post for post */
    int col0, row0;    /* direct: its top-left pixel in the mosaic (row 0 north) */
} ter__mosaic_src;

typedef struct ter__mosaic_job {
    const char *dir;
    char **names;
    int n;
    ter__mosaic_src *srcs;
    ter_mosaic_report *rep;
    ter_error *err;
} ter__mosaic_job;

/* The regular files of dir that may be cells, sorted by name. */
int ter__mosaic_list(const char *dir, char ***names, int *count, int *skipped, ter_error *err);
/* Closes every opened cell and frees srcs (may be NULL), names and each
 * name: the clean-up of both the assembled and the paged mosaic. */
void ter__mosaic_close_all(char **names, ter__mosaic_src *srcs, int n);
/* Opens every cell (rep->cells[i].file set from names), picks the reference
 * (the first readable by name), each cell's extent and direct/reprojected. */
ter_status ter__mosaic_open_all(ter__mosaic_job *j, int *ref);
/* The mosaic's lattice (geotransform, north row first) and size in posts,
 * at most max_posts (the assembled mosaic's TER_MOSAIC_MAX_POSTS, the paged
 * one's TER_MAX_POSTS) and TER_MAX_SIDE a side. */
ter_status ter__mosaic_lattice(ter__mosaic_job *j, int ref, double gt[6], int *C, int *R,
                               long max_posts);
/* A cell's footprint on the lattice (north row first), clipped to it. */
void ter__mosaic_footprint(const ter__mosaic_src *sc, const ter_mosaic_cell *c,
                           const double mgt[6], int C, int R, int *col0, int *row0, int *w,
                           int *h);
/* Posts (x, y) .. (x + ww - 1, y + hh - 1) of the footprint, NaN for voids:
 * a direct cell read post for post, a reprojected one through a warped VRT
 * on its footprint (so a post's value does not depend on the window). */
int ter__mosaic_read_direct(const ter__mosaic_src *sc, const ter_mosaic_cell *c, int x, int y,
                            int ww, int hh, float *buf);
int ter__mosaic_read_warped(const ter__mosaic_src *sc, const double mgt[6],
                            OGRSpatialReferenceH msrs, int col0, int row0, int w, int h, int x,
                            int y, int ww, int hh, float *buf);

#endif
