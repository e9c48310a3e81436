/* SPDX-License-Identifier: MIT
 * ter_internal.h: helpers shared by the terrain sources; not public. */
#ifndef AUVSIM_TER_INTERNAL_H
#define AUVSIM_TER_INTERNAL_H

#include "ter.h"

#include <stdio.h>


void ter__compute_normals(ter_grid *g, int r_lo, int r_hi);
void ter__finish_range(ter_grid *g);
/* The bilinear depth (and normal, when n) in the quad whose south-west post
 * is (r, c), at fractions (tr, tc) of it: the one formula of ter_depth and
 * ter_depth_normal, so that the pager's cell reads give the same bits. */
double ter__bilinear_at(const ter_grid *g, int r, int c, double tr, double tc, float *n);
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

#endif
