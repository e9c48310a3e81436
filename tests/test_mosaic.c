/* SPDX-License-Identifier: MIT
 * Mosaics of cells (world "tiles:DIR", terrain/ter_mosaic.c): a mosaic cut
 * from a known grid gives that grid back post for post, seams included,
 * whatever the cells' formats; a cell in another projection is reprojected
 * onto the lattice; corrupt and missing cells are reported and become gaps
 * filled as voids. The cells are written here with GDAL. */
#include "harness.h"

#include "ter.h"

#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#ifdef AUVSIM_HAVE_GDAL
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpedantic"
#include <cpl_conv.h>
#include <gdal.h>
#include <gdalwarper.h>
#include <ogr_srs_api.h>
#pragma GCC diagnostic pop

/* The known grid: 193 x 161 posts, 50 m, UTM zone 10N near Monterey, north
 * row first; values on multiples of 1/8 m so that any format's decimal
 * printing carries them exactly. */
enum { SC = 193, SR = 161 };
static const double PX = 50, E0 = 590000, N_TOP = 4070000;

static double field(int col, int row) /* row 0 north */
{
    const double x = col * PX, y = row * PX;
    const double z = -400 + 150 * sin(x / 1900.0) * cos(y / 2300.0) + 0.02 * x - 0.03 * y;
    return floor(z * 8 + 0.5) / 8;
}

static GDALDatasetH mem_grid(int col0, int row0, int cols, int rows)
{
    GDALAllRegister();
    GDALDatasetH ds = GDALCreate(GDALGetDriverByName("MEM"), "", cols, rows, 1, GDT_Float32, NULL);
    double gt[6] = {E0 - PX / 2 + col0 * PX, PX, 0, N_TOP + PX / 2 - row0 * PX, 0, -PX};
    GDALSetGeoTransform(ds, gt);
    OGRSpatialReferenceH srs = OSRNewSpatialReference(NULL);
    OSRImportFromEPSG(srs, 32610);
    GDALSetSpatialRef(ds, srs);
    OSRDestroySpatialReference(srs);
    float *z = malloc((size_t)cols * rows * sizeof *z);
    for (int r = 0; r < rows; r++)
        for (int c = 0; c < cols; c++)
            z[(long)r * cols + c] = (float)field(col0 + c, row0 + r);
    if (GDALRasterIO(GDALGetRasterBand(ds, 1), GF_Write, 0, 0, cols, rows, z, cols, rows,
                     GDT_Float32, 0, 0) != CE_None) {
        GDALClose(ds);
        ds = NULL;
    }
    free(z);
    return ds;
}

static int write_as(GDALDatasetH ds, const char *driver, const char *path)
{
    GDALDatasetH out = GDALCreateCopy(GDALGetDriverByName(driver), path, ds, FALSE, NULL, NULL,
                                      NULL);
    if (!out)
        return -1;
    GDALClose(out);
    return 0;
}

/* The 4 x 4 cells of the known grid, sharing their edge posts, in dir;
 * cells (1, 2) and (3, 0) as ESRI ASCII, the rest GeoTIFF. `skip` (i * 4 +
 * j, or -1) is left out. */
static int cut(const char *dir, int skip)
{
    mkdir(dir, 0755);
    const int cs = (SC - 1) / 4, rs = (SR - 1) / 4; /* 48 x 40 steps a cell */
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) {
            if (i * 4 + j == skip)
                continue;
            GDALDatasetH ds = mem_grid(j * cs, i * rs, cs + 1, rs + 1);
            if (!ds)
                return -1;
            char path[512];
            const int asc = (i == 1 && j == 2) || (i == 3 && j == 0);
            snprintf(path, sizeof path, "%s/cell_%d_%d.%s", dir, i, j, asc ? "asc" : "tif");
            int rc = write_as(ds, asc ? "AAIGrid" : "GTiff", path);
            GDALClose(ds);
            if (rc)
                return -1;
        }
    return 0;
}

static int load_source(ter_grid *g)
{
    char path[512];
    snprintf(path, sizeof path, "%s/source.tif", test_tmp_dir());
    GDALDatasetH ds = mem_grid(0, 0, SC, SR);
    if (!ds || write_as(ds, "GTiff", path) != 0)
        return -1;
    GDALClose(ds);
    ter_error e;
    return ter_load(g, path, &e) == TER_OK ? 0 : -1;
}

static int test_mosaic_cut_from_a_grid_is_that_grid(void)
{
    char dir[512];
    snprintf(dir, sizeof dir, "%s/mosaic", test_tmp_dir());
    ENSURE(cut(dir, -1) == 0);
    ter_grid src, mos;
    ENSURE(load_source(&src) == 0);
    ter_mosaic_report rep;
    ter_error e;
    ENSURE(ter_mosaic_load(&mos, dir, &rep, &e) == TER_OK);
    ENSURE(rep.cell_count == 16 && rep.failed_count == 0 && rep.reprojected_count == 0);
    ENSURE(rep.skipped_files == 2); /* the .prj files of the ESRI ASCII cells */
    ENSURE(rep.gap_posts == 0);
    ENSURE(rep.overlap_posts > 0 && rep.overlap_max_diff == 0);
    ENSURE(mos.cols == src.cols && mos.rows == src.rows);
    ENSURE(mos.dx == src.dx && mos.dy == src.dy && mos.x0 == src.x0 && mos.y0 == src.y0);
    ENSURE(memcmp(mos.elev, src.elev, (size_t)src.cols * src.rows * sizeof *src.elev) == 0);
    ENSURE(mos.geo.east0 == src.geo.east0 && mos.geo.north0 == src.geo.north0);
    /* Depth and normal queries agree everywhere, on the seams too. */
    for (int k = 0; k < 4000; k++) {
        const double x = src.x0 + (k % 63) / 62.0 * (src.rows - 1) * src.dy;
        const double y = src.y0 + (k / 63) / 63.0 * (src.cols - 1) * src.dx;
        float n1[3], n2[3];
        ENSURE(ter_depth_normal(&mos, x, y, n1) == ter_depth_normal(&src, x, y, n2));
        ENSURE(n1[0] == n2[0] && n1[1] == n2[1] && n1[2] == n2[2]);
    }
    const double seam_x = src.x0 + 40 * src.dy, seam_y = src.y0 + 48 * src.dx;
    ENSURE(ter_depth(&mos, seam_x, seam_y) == ter_depth(&src, seam_x, seam_y));
    ter_mosaic_report_free(&rep);
    ter_grid_free(&mos);
    ter_grid_free(&src);
    return 0;
}

/* Cell (2, 1) in geographic coordinates (EPSG:4326): reprojected back onto
 * the UTM lattice, bilinear: within a few decimetres of the smooth field. */
static int test_mosaic_reprojects_a_cell_in_another_crs(void)
{
    char dir[512], path[600];
    snprintf(dir, sizeof dir, "%s/mixed", test_tmp_dir());
    ENSURE(cut(dir, 2 * 4 + 1) == 0);
    const int cs = (SC - 1) / 4, rs = (SR - 1) / 4;
    GDALDatasetH utm = mem_grid(1 * cs, 2 * rs, cs + 1, rs + 1);
    ENSURE(utm);
    OGRSpatialReferenceH geo = OSRNewSpatialReference(NULL);
    OSRImportFromEPSG(geo, 4326);
    OSRSetAxisMappingStrategy(geo, OAMS_TRADITIONAL_GIS_ORDER);
    char *wkt = NULL;
    OSRExportToWkt(geo, &wkt);
    GDALDatasetH warped = GDALAutoCreateWarpedVRT(utm, NULL, wkt, GRA_Bilinear, 0.01, NULL);
    ENSURE(warped);
    snprintf(path, sizeof path, "%s/cell_2_1_geographic.tif", dir);
    ENSURE(write_as(warped, "GTiff", path) == 0);
    GDALClose(warped);
    GDALClose(utm);
    CPLFree(wkt);
    OSRDestroySpatialReference(geo);

    ter_grid src, mos;
    ENSURE(load_source(&src) == 0);
    ter_mosaic_report rep;
    ter_error e;
    ENSURE(ter_mosaic_load(&mos, dir, &rep, &e) == TER_OK);
    ENSURE(rep.cell_count == 16 && rep.reprojected_count == 1 && rep.failed_count == 0);
    int found = 0;
    for (int i = 0; i < rep.cell_count; i++)
        if (strcmp(rep.cells[i].file, "cell_2_1_geographic.tif") == 0)
            found = rep.cells[i].reprojected && strstr(rep.cells[i].crs, "4326") != NULL;
    ENSURE(found);
    ENSURE(mos.cols == src.cols && mos.rows == src.rows && mos.dx == src.dx);
    /* Inside the warped cell (rows 40..80 from the north, cols 48..96). */
    double worst = 0;
    for (int r = 44; r <= 76; r++)
        for (int c = 52; c <= 92; c++) {
            const int row_s = src.rows - 1 - r; /* ter_grid row 0 is south */
            const long k = ter_post_index(&src, row_s, c);
            const double d = fabs((double)mos.elev[k] - (double)src.elev[k]);
            if (d > worst)
                worst = d;
        }
    ENSURE(worst < 0.5);
    ter_mosaic_report_free(&rep);
    ter_grid_free(&mos);
    ter_grid_free(&src);
    return 0;
}

/* A corrupt cell and a missing one: reported, left out, their area a gap
 * filled as voids; the rest of the mosaic is the source grid. */
static int test_mosaic_corrupt_and_missing_cells_are_gaps(void)
{
    char dir[512], path[600];
    snprintf(dir, sizeof dir, "%s/broken", test_tmp_dir());
    ENSURE(cut(dir, 1 * 4 + 1) == 0);
    snprintf(path, sizeof path, "%s/cell_2_2.tif", dir); /* overwrite one with garbage */
    FILE *f = fopen(path, "wb");
    ENSURE(f);
    fputs("II*\nthis is not a GeoTIFF", f);
    fclose(f);
    ter_grid src, mos;
    ENSURE(load_source(&src) == 0);
    ter_mosaic_report rep;
    ter_error e;
    ENSURE(ter_mosaic_load(&mos, dir, &rep, &e) == TER_OK);
    ENSURE(rep.cell_count == 15 && rep.failed_count == 1);
    int named = 0;
    for (int i = 0; i < rep.cell_count; i++)
        if (rep.cells[i].failed)
            named = strcmp(rep.cells[i].file, "cell_2_2.tif") == 0 && rep.cells[i].error[0] &&
                    strchr(rep.cells[i].error, '\n') == NULL;
    ENSURE(named);
    /* Two interior cells' posts less their shared edges: 47 x 39 each. */
    ENSURE(rep.gap_posts == 2L * 47 * 39);
    ENSURE(mos.report.voids_filled >= rep.gap_posts);
    ENSURE(mos.cols == src.cols && mos.rows == src.rows);
    /* Filled, finite; elsewhere exactly the source. */
    for (long k = 0; k < (long)mos.cols * mos.rows; k++)
        ENSURE(isfinite(mos.elev[k]));
    const int row_s = src.rows - 1 - 5, col = 5; /* cell (0, 0) */
    ENSURE(mos.elev[ter_post_index(&mos, row_s, col)] == src.elev[ter_post_index(&src, row_s, col)]);
    ter_mosaic_report_free(&rep);
    ter_grid_free(&mos);
    ter_grid_free(&src);
    return 0;
}

static int test_mosaic_refuses_empty_and_unreadable_directories(void)
{
    char dir[512], path[600];
    ter_grid g;
    ter_error e;
    snprintf(dir, sizeof dir, "%s/empty", test_tmp_dir());
    mkdir(dir, 0755);
    ENSURE(ter_mosaic_load(&g, dir, NULL, &e) != TER_OK);
    ENSURE(strstr(e.msg, "no grid files") != NULL);
    snprintf(path, sizeof path, "%s/junk.tif", dir);
    FILE *f = fopen(path, "wb");
    ENSURE(f);
    fputs("junk", f);
    fclose(f);
    ENSURE(ter_mosaic_load(&g, dir, NULL, &e) != TER_OK);
    ENSURE(strstr(e.msg, "no cell could be read") != NULL && strstr(e.msg, "junk.tif") != NULL);
    ENSURE(ter_mosaic_load(&g, "/nonexistent/dir", NULL, &e) != TER_OK);
    ENSURE(strstr(e.msg, "not a readable directory") != NULL);
    /* The world names reach it: tiles:DIR and a bare directory. */
    snprintf(path, sizeof path, "tiles:%s/mosaic", test_tmp_dir());
    ENSURE(cut(path + 6, -1) == 0);
    ENSURE(ter_world(&g, path, &e) == TER_OK);
    ENSURE(strcmp(g.report.format, "mosaic") == 0);
    ter_grid_free(&g);
    ENSURE(ter_world(&g, path + 6, &e) == TER_OK);
    ter_grid_free(&g);
    return 0;
}
#endif

const test_case test_mosaic_cases[] = {
#ifdef AUVSIM_HAVE_GDAL
    {"mosaic_cut_from_a_grid_is_that_grid", test_mosaic_cut_from_a_grid_is_that_grid},
    {"mosaic_reprojects_a_cell_in_another_crs", test_mosaic_reprojects_a_cell_in_another_crs},
    {"mosaic_corrupt_and_missing_cells_are_gaps", test_mosaic_corrupt_and_missing_cells_are_gaps},
    {"mosaic_refuses_empty_and_unreadable_directories",
     test_mosaic_refuses_empty_and_unreadable_directories},
#endif
    {NULL, NULL},
};
