/* SPDX-License-Identifier: MIT
 * ter_internal.h: helpers shared by the terrain sources; not public. */
#ifndef AUVSIM_TER_INTERNAL_H
#define AUVSIM_TER_INTERNAL_H

#include "ter.h"

#include <math.h>
#include <stdio.h>


void ter__compute_normals(ter_grid *g, int r_lo, int r_hi);
void ter__finish_range(ter_grid *g);
/* The hygiene steps of ter_grid_finish, for the mosaic's cell loader
 * (ter_tiles.c): the void fill's breadth-first diffusion stopped after
 * max_passes passes (INT_MAX: all; posts beyond stay NaN, flagged and
 * counted; a grid with no data at all is left NaN when bounded), and the
 * spike passes. */
void ter__fill_voids(ter_grid *g, int max_passes);
void ter__fix_spikes(ter_grid *g);
/* The bilinear depth (and normal, when n) in the quad whose south-west post
 * is (r, c), at fractions (tr, tc) of it: the one formula of ter_depth and
 * ter_depth_normal, so that the pager's cell reads give the same bits. */
double ter__bilinear_at(const ter_grid *g, int r, int c, double tr, double tc, float *n);
/* The quad (south-west post index along one axis) that ter_depth_normal()
 * uses for the fractional post coordinate f on an axis of `posts` posts:
 * f clamped to the axis, its last quad for its last post. The broad
 * phases (ter_shallow.c, ter_tiles.c) bound the same quads. */
static inline int ter__quad_of(double f, int posts)
{
    if (!(f >= 0))
        f = 0;
    if (f > posts - 1)
        f = posts - 1;
    int c = (int)floor(f);
    return c > posts - 2 ? posts - 2 : c;
}
/* Fill err (may be NULL) with a printf-style message; returns status. */
ter_status ter__err(ter_error *err, ter_status s, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;
/* Metres per degree of latitude / longitude at latitude lat (degrees, WGS 84). */
double ter__m_per_deg_lat(double lat);
double ter__m_per_deg_lon(double lat);

/* ter_load.c: a grid from an open GDALDatasetH (GDAL builds only); the
 * caller has pushed an error handler and closes the dataset. */
ter_status ter__grid_from_gdal(void *dataset, const char *path, ter_grid *g, ter_error *err);
/* ter_load.c: GDALOpenEx read-only (a GDALDatasetH, NULL on failure), an
 * ESRI ASCII grid as Float64 (GDAL would wrap an all-integer one's big
 * posts as Int32). GDAL builds only. */
void *ter__gdal_open(const char *path);
/* Its georeference step alone (spacing in metres, geo, x0/y0) for a C x R
 * raster with geotransform gt in dataset's CRS; reads no data. */
ter_status ter__georef_from_gdal(void *dataset, const double gt[6], int C, int R,
                                 const char *path, ter_grid *g, ter_error *err);

#endif
