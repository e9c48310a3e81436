/* SPDX-License-Identifier: MIT
 * Mosaics of cells (world "tiles:DIR", terrain/ter_mosaic.c): a mosaic cut
 * from a known grid gives that grid back post for post, seams included,
 * whatever the cells' formats; a cell in another projection is reprojected
 * onto the lattice; corrupt and missing cells are reported and become gaps
 * filled as voids. The cells are written here with GDAL. */
#include "harness.h"

#include "ter.h"
#include "wld.h"

#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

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

/* The k x k cells of the known grid (k = 4 or 2), sharing their edge
 * posts, in dir; cells (1, 2) and (3, 0) (k = 2: (1, 0)) as ESRI ASCII, the
 * rest GeoTIFF. `skip` (i * k + j, or -1) is left out. */
static int cut_k(const char *dir, int skip, int k)
{
    mkdir(dir, 0755);
    const int cs = (SC - 1) / k, rs = (SR - 1) / k; /* k = 4: 48 x 40 steps a cell */
    for (int i = 0; i < k; i++)
        for (int j = 0; j < k; j++) {
            if (i * k + j == skip)
                continue;
            GDALDatasetH ds = mem_grid(j * cs, i * rs, cs + 1, rs + 1);
            if (!ds)
                return -1;
            char path[512];
            const int asc = k == 4 ? (i == 1 && j == 2) || (i == 3 && j == 0) : i == 1 && j == 0;
            snprintf(path, sizeof path, "%s/cell_%d_%d.%s", dir, i, j, asc ? "asc" : "tif");
            int rc = write_as(ds, asc ? "AAIGrid" : "GTiff", path);
            GDALClose(ds);
            if (rc)
                return -1;
        }
    return 0;
}

static int cut(const char *dir, int skip) { return cut_k(dir, skip, 4); }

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

/* The 4 x 4 cells with cell (2, 1) replaced by a copy in EPSG:4326. */
static int cut_mixed(const char *dir)
{
    char path[600];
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
    return 0;
}

/* Cell (2, 1) in geographic coordinates (EPSG:4326): reprojected back onto
 * the UTM lattice, bilinear: within a few decimetres of the smooth field. */
static int test_mosaic_reprojects_a_cell_in_another_crs(void)
{
    char dir[512];
    snprintf(dir, sizeof dir, "%s/mixed", test_tmp_dir());
    ENSURE(cut_mixed(dir) == 0);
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

/* The paged mosaic (ter_tiles_*): every cell read lazily from the files
 * equals the assembled mosaic post for post (depth, normal, flags), and the
 * index's report and header are the assembled one's. Cells of 65 posts, so
 * that the 4 x 4 files make 3 x 3 cells with partial last ones. */
static int same_cells(ter_tiles *t, const ter_grid *mos, int skip_filled)
{
    int north, east;
    const int n = ter_tiles_cells(t, &north, &east);
    ENSURE(north == (mos->rows - 2) / (n - 1) + 1 && east == (mos->cols - 2) / (n - 1) + 1);
    long compared = 0;
    for (int ci = 0; ci < north; ci++)
        for (int cj = 0; cj < east; cj++) {
            ter_grid cell;
            ter_error e;
            ENSURE(ter_tiles_load_cell(t, ci, cj, &cell, &e) == 0);
            ENSURE(cell.cols == n && cell.rows == n);
            for (int r = 0; r < n; r++)
                for (int c = 0; c < n; c++) {
                    const int mr = ci * (n - 1) + r, mc = cj * (n - 1) + c;
                    if (mr >= mos->rows || mc >= mos->cols)
                        continue;
                    const long k = ter_post_index(mos, mr, mc), o = (long)r * n + c;
                    if (skip_filled) { /* only posts with no fill in their 3 x 3 */
                        int near = 0;
                        for (int a = -1; a <= 1; a++)
                            for (int b = -1; b <= 1; b++) {
                                const int rr = mr + a, cc = mc + b;
                                if (rr >= 0 && cc >= 0 && rr < mos->rows && cc < mos->cols)
                                    near |= mos->flags[ter_post_index(mos, rr, cc)] &
                                            TER_POST_FILLED;
                            }
                        ENSURE(isfinite(cell.elev[o]));
                        if (near)
                            continue;
                    }
                    ENSURE(cell.elev[o] == mos->elev[k]);
                    ENSURE(cell.nrm[2 * o] == mos->nrm[2 * k] &&
                           cell.nrm[2 * o + 1] == mos->nrm[2 * k + 1]);
                    ENSURE(cell.flags[o] == mos->flags[k]);
                    compared++;
                }
            ter_grid_free(&cell);
        }
    ENSURE(compared > (long)mos->cols * mos->rows / 2);
    return 0;
}

static int same_header(const ter_grid *h, const ter_mosaic_report *hr, const ter_grid *mos,
                       const ter_mosaic_report *mr)
{
    ENSURE(h->cols == mos->cols && h->rows == mos->rows && h->dx == mos->dx && h->dy == mos->dy);
    ENSURE(h->x0 == mos->x0 && h->y0 == mos->y0 && !h->elev);
    ENSURE(h->geo.east0 == mos->geo.east0 && h->geo.north0 == mos->geo.north0);
    ENSURE(strcmp(h->geo.name, mos->geo.name) == 0);
    ENSURE(hr->cell_count == mr->cell_count && hr->failed_count == mr->failed_count);
    ENSURE(hr->reprojected_count == mr->reprojected_count);
    ENSURE(hr->overlap_posts == mr->overlap_posts && hr->overlap_pairs == mr->overlap_pairs);
    ENSURE(hr->overlap_max_diff == mr->overlap_max_diff && hr->gap_posts == mr->gap_posts);
    ENSURE(h->report.voids_filled == mos->report.voids_filled);
    for (int i = 0; i < hr->cell_count; i++)
        ENSURE(hr->cells[i].col0 == mr->cells[i].col0 && hr->cells[i].row0 == mr->cells[i].row0);
    return 0;
}

static int test_mosaic_lazy_cells_equal_the_assembled(void)
{
    char dir[512];
    snprintf(dir, sizeof dir, "%s/lazy", test_tmp_dir());
    ENSURE(cut(dir, -1) == 0);
    ter_grid mos, hdr;
    ter_mosaic_report mr, hr;
    ter_error e;
    ENSURE(ter_mosaic_load(&mos, dir, &mr, &e) == TER_OK);
    ter_tiles *t = NULL;
    ENSURE(ter_tiles_open(&t, dir, 65, &hdr, &hr, &e) == TER_OK);
    ENSURE(same_header(&hdr, &hr, &mos, &mr) == 0);
    ENSURE(hdr.emin == mos.emin && hdr.emax == mos.emax);
    ENSURE(same_cells(t, &mos, 0) == 0);
    ENSURE(ter_tiles_index_bytes(t) > 0 && ter_tiles_index_bytes(t) < 64 * 1024);
    /* The broad phase: conservative against every post of the boxes. */
    for (int k = 0; k < 200; k++) {
        const double x = mos.x0 + (k % 20) / 19.0 * (mos.rows - 1) * mos.dy;
        const double y = mos.y0 + (k / 20) / 9.0 * (mos.cols - 1) * mos.dx;
        const double half = (k % 7) * 40.0;
        const double b = ter_tiles_shallow_box(t, x - half, y - half, x + half, y + half);
        for (int q = 0; q < 25; q++) {
            const double px = x - half + (q % 5) * half / 2, py = y - half + (q / 5) * half / 2;
            ENSURE(ter_depth_normal(&mos, px, py, NULL) >= b);
        }
    }
    ter_tiles_close(t);
    ter_mosaic_report_free(&hr);
    /* A reprojected file (cell 2,1 in EPSG:4326): read through its warped
     * VRT, lazily, it gives the assembled mosaic's posts too. */
    snprintf(dir, sizeof dir, "%s/lazy_mixed", test_tmp_dir());
    ENSURE(cut_mixed(dir) == 0);
    ter_grid mix;
    ter_mosaic_report mxr;
    ENSURE(ter_mosaic_load(&mix, dir, &mxr, &e) == TER_OK);
    ENSURE(ter_tiles_open(&t, dir, 65, &hdr, &hr, &e) == TER_OK);
    ENSURE(hr.reprojected_count == 1 && same_header(&hdr, &hr, &mix, &mxr) == 0);
    ENSURE(same_cells(t, &mix, 1) == 0);
    ter_tiles_close(t);
    ter_mosaic_report_free(&hr);
    ter_mosaic_report_free(&mxr);
    ter_grid_free(&mix);
    ter_mosaic_report_free(&mr);
    ter_grid_free(&mos);
    return 0;
}

/* A missing file's gap (47 x 39 posts, up to 20 posts from data, beyond
 * the fill's reach of 16): filled, finite, the rest exactly the assembled
 * mosaic's; the gap count is the assembled one's. */
static int test_mosaic_lazy_gap_beyond_the_fill_reach(void)
{
    char dir[512];
    snprintf(dir, sizeof dir, "%s/lazy_gap", test_tmp_dir());
    ENSURE(cut(dir, 1 * 4 + 1) == 0);
    ter_grid mos, hdr;
    ter_mosaic_report mr, hr;
    ter_error e;
    ENSURE(ter_mosaic_load(&mos, dir, &mr, &e) == TER_OK);
    ter_tiles *t = NULL;
    ENSURE(ter_tiles_open(&t, dir, 65, &hdr, &hr, &e) == TER_OK);
    ENSURE(same_header(&hdr, &hr, &mos, &mr) == 0 && hr.gap_posts == 47L * 39);
    ENSURE(hdr.report.void_passes == TER_TILES_FILL_REACH + 1); /* the coarse summary was used */
    ENSURE(same_cells(t, &mos, 1) == 0);
    ter_tiles_close(t);
    ter_mosaic_report_free(&hr);
    ter_mosaic_report_free(&mr);
    ter_grid_free(&mos);
    return 0;
}

/* A file that opens but whose data are cut short: the streaming pass
 * leaves it out and reports it (its area a gap), as the index does for a
 * file that does not open. */
static int test_mosaic_lazy_truncated_file_is_a_gap(void)
{
    char dir[512], path[700];
    snprintf(dir, sizeof dir, "%s/lazy_truncated", test_tmp_dir());
    ENSURE(cut(dir, -1) == 0);
    snprintf(path, sizeof path, "%s/cell_2_2.tif", dir);
    ENSURE(truncate(path, 1200) == 0);
    ter_grid hdr;
    ter_mosaic_report hr;
    ter_error e;
    ter_tiles *t = NULL;
    ENSURE(ter_tiles_open(&t, dir, 65, &hdr, &hr, &e) == TER_OK);
    int named = 0;
    for (int i = 0; i < hr.cell_count; i++)
        if (hr.cells[i].failed)
            named = strcmp(hr.cells[i].file, "cell_2_2.tif") == 0 && hr.cells[i].error[0];
    ENSURE(hr.failed_count == 1 && named);
    ENSURE(hr.gap_posts == 47L * 39 && hdr.report.voids_filled == hr.gap_posts);
    ter_tiles_close(t);
    ter_mosaic_report_free(&hr);
    return 0;
}

/* The paged mosaic as the dynamics reads it: a lawnmower flight across the
 * 6 x 5 cells (2 x 2 files) with at most 18 resident, every floor read equal to the
 * assembled mosaic's bit for bit (seams included), the pager's bytes within
 * its stated budget throughout and independent of the mosaic's size. */
static int test_mosaic_paging_flight_within_budget(void)
{
    char dir[512];
    snprintf(dir, sizeof dir, "%s/paged2x2", test_tmp_dir());
    ENSURE(cut_k(dir, -1, 2) == 0);
    ter_grid mos, hdr;
    ter_error e;
    ENSURE(ter_mosaic_load(&mos, dir, NULL, &e) == TER_OK);
    ter_tiles *t = NULL;
    ENSURE(ter_tiles_open(&t, dir, 33, &hdr, NULL, &e) == TER_OK);
    int north, east;
    ter_tiles_cells(t, &north, &east);
    ter_pager_desc d = {33, north, east, hdr.dx, hdr.dy, hdr.x0, hdr.y0, ter_tiles_load_cell, t,
                        18, 250.0, 8 * hdr.dx, hdr.rows, hdr.cols};
    ter_pager *p = ter_pager_create(&d, &e);
    ENSURE(p);
    const size_t budget = ter_pager_get_stats(p).budget_bytes;
    ENSURE(budget == ((size_t)(18 + 4) * 33 * 33 + 2 * 97 * 97 + 33 * 33) * 9);
    /* the windows are made at the first update, not before: floor reads
     * alone (a batch run) hold cells and the flat cell only */
    ENSURE(!ter_pager_get_stats(p).windows_allocated);
    ENSURE(ter_pager_get_stats(p).resident_bytes == (size_t)33 * 33 * 9);
    float n0[3];
    ENSURE(ter_pager_depth_normal(p, mos.x0, mos.y0, n0) == ter_depth_normal(&mos, mos.x0, mos.y0, n0));
    ENSURE(!ter_pager_get_stats(p).windows_allocated);
    ENSURE(ter_pager_get_stats(p).resident_bytes == (size_t)2 * 33 * 33 * 9);
    size_t worst = 0;
    for (int leg = 0; leg < 3; leg++)
        for (int s = 0; s <= 20; s++) {
            const double x = mos.x0 + (leg * 2 + 0.5) / 5.0 * (mos.rows - 1) * mos.dy;
            const double f = (leg & 1 ? 20 - s : s) / 20.0;
            const double y = mos.y0 + f * (mos.cols - 1) * mos.dx;
            ter_pager_update(p, x, y, 2.0);
            ENSURE(ter_pager_get_stats(p).windows_allocated);
            for (int q = 0; q < 9; q++) {
                const double px = x + (q % 3 - 1) * 0.5 * mos.dy, py = y + (q / 3 - 1) * mos.dx;
                float a[3], b[3];
                ENSURE(ter_pager_depth_normal(p, px, py, a) == ter_depth_normal(&mos, px, py, b));
                ENSURE(a[0] == b[0] && a[1] == b[1] && a[2] == b[2]);
            }
            const ter_pager_stats st = ter_pager_get_stats(p);
            ENSURE(st.resident <= 18 && st.resident_bytes <= budget);
            worst = st.resident_bytes > worst ? st.resident_bytes : worst;
        }
    ter_pager_wait(p);
    const ter_pager_stats st = ter_pager_get_stats(p);
    ENSURE(st.evictions > 0 && st.loads_failed == 0 && st.loads_done > north * east);
    /* with no reader inside, dropped cells are freed at once: at most the
     * resident cells, the windows and the flat one */
    ENSURE(worst <= ((size_t)18 * 33 * 33 + 2 * 97 * 97 + 33 * 33) * 9);
    ter_pager_destroy(p);
    ter_tiles_close(t);
    ter_grid_free(&mos);
    return 0;
}

/* One VTRA mesh of the paged mosaic (`terrain mesh --terrain tiles:DIR`):
 * built on the region ter_tiles_mesh_region makes from the cells, it equals
 * the mesh of the assembled mosaic, vertex for vertex (post, depths,
 * gradients, normal, morph: bit for bit; x, y from the mesh's origin within
 * a float's rounding) and triangle for triangle, at observers inside, on
 * posts and halfway between them (lround's ties), near and beyond the
 * edges; with morph on and off, a clipped mesh too. */
static int same_mesh(const ter_grid *mos, ter_tiles *t, const ter_vtra_params *p, double x,
                     double y, ter_mesh *a, ter_mesh *b, int *inner)
{
    ter_tiles_region reg;
    ter_error e;
    ENSURE(ter_tiles_mesh_region(t, p, x, y, TER_MOSAIC_MAX_POSTS, &reg, &e) == TER_OK);
    ENSURE(reg.depth == ter_depth_normal(mos, x, y, NULL));
    *inner = reg.row0 > 0 && reg.col0 > 0;
    ENSURE(ter_vtra_build(mos, p, x, y, a) == TER_OK);
    ENSURE(ter_vtra_build(&reg.grid, p, reg.x, reg.y, b) == TER_OK);
    ENSURE(a->vert_count == b->vert_count && a->tri_count == b->tri_count);
    ENSURE(a->block_count == b->block_count && a->clipped == b->clipped && a->r0 == b->r0);
    ENSURE(a->pr == b->pr + reg.row0 && a->pc == b->pc + reg.col0);
    for (size_t i = 0; i < a->vert_count; i++) {
        const ter_vertex *u = a->verts + i, *v = b->verts + i;
        ENSURE(u->row == v->row + reg.row0 && u->col == v->col + reg.col0);
        ENSURE(u->z == v->z && u->z0 == v->z0 && u->z1 == v->z1 && u->morph == v->morph);
        ENSURE(u->g0[0] == v->g0[0] && u->g0[1] == v->g0[1] && u->g1[0] == v->g1[0] &&
               u->g1[1] == v->g1[1]);
        ENSURE(u->nx == v->nx && u->ny == v->ny && u->nz == v->nz);
        ENSURE(u->level == v->level && u->flags == v->flags);
        ENSURE(u->x == v->x || nextafterf(u->x, v->x) == v->x);
        ENSURE(u->y == v->y || nextafterf(u->y, v->y) == v->y);
    }
    ENSURE(memcmp(a->index, b->index, 3 * a->tri_count * sizeof *a->index) == 0);
    for (size_t i = 0; i < a->block_count; i++) {
        const ter_block *u = a->blocks + i, *v = b->blocks + i;
        const int empty = u->tri_count == 0; /* bounds at their initial extremes */
        ENSURE(u->first_tri == v->first_tri && u->tri_count == v->tri_count);
        ENSURE(u->zmin == v->zmin && u->zmax == v->zmax);
        ENSURE(u->rmin == v->rmin + (empty ? 0 : reg.row0) &&
               u->rmax == v->rmax + (empty ? 0 : reg.row0));
        ENSURE(u->cmin == v->cmin + (empty ? 0 : reg.col0) &&
               u->cmax == v->cmax + (empty ? 0 : reg.col0));
    }
    /* the region is what the mesh reads, not the mosaic (unless clipped) */
    if (!a->clipped)
        ENSURE(reg.grid.rows < mos->rows || reg.grid.cols < mos->cols);
    ter_grid_free(&reg.grid);
    return 0;
}

static int test_mosaic_mesh_of_the_paged_equals_the_assembled(void)
{
    char dir[512];
    snprintf(dir, sizeof dir, "%s/mesh", test_tmp_dir());
    ENSURE(cut(dir, -1) == 0);
    ter_grid mos, hdr;
    ter_error e;
    ENSURE(ter_mosaic_load(&mos, dir, NULL, &e) == TER_OK);
    ter_tiles *t = NULL;
    ENSURE(ter_tiles_open(&t, dir, 65, &hdr, NULL, &e) == TER_OK);
    ter_vtra_params ps[4] = {ter_vtra_default(), ter_vtra_default(), ter_vtra_default(),
                             ter_vtra_default()};
    ps[0].horizon = 16, ps[0].levels = 2, ps[0].max_res = 1;
    ps[1].horizon = 32, ps[1].levels = 3, ps[1].max_res = 2, ps[1].morph = true;
    ps[2].horizon = 16, ps[2].levels = 3, ps[2].max_res = 1, ps[2].morph = true;
    ps[3].horizon = 128, ps[3].levels = 2, ps[3].max_res = 1; /* wider than the mosaic */
    size_t nv = 0, nt = 0, nb = 0;
    for (int k = 0; k < 4; k++) {
        size_t v, tr, bl;
        ENSURE(ter_vtra_capacity(&ps[k], &v, &tr, &bl) == TER_OK);
        nv = v > nv ? v : nv, nt = tr > nt ? tr : nt, nb = bl > nb ? bl : nb;
    }
    ter_mesh a, b;
    memset(&a, 0, sizeof a);
    memset(&b, 0, sizeof b);
    a.verts = malloc(nv * sizeof *a.verts), b.verts = malloc(nv * sizeof *b.verts);
    a.index = malloc(3 * nt * sizeof *a.index), b.index = malloc(3 * nt * sizeof *b.index);
    a.blocks = malloc(nb * sizeof *a.blocks), b.blocks = malloc(nb * sizeof *b.blocks);
    ENSURE(a.verts && b.verts && a.index && b.index && a.blocks && b.blocks);
    a.vert_cap = b.vert_cap = nv, a.tri_cap = b.tri_cap = nt, a.block_cap = b.block_cap = nb;
    int compared = 0;
    for (int k = 0; k < 4; k++)
        for (int q = 0; q < 8; q++) {
            /* post coordinates: on posts and halfway (lround's ties at
             * every level's step: odd posts, 4 x odd, halves), anywhere,
             * at an edge, beyond the edges */
            static const double at[8][2] = {{53.5, 97},     {60, 100},     {81, 44.5},
                                            {77.31, 101.77}, {131.9, 23.2}, {0, 96},
                                            {100, 12.5},    {-40, 218}};
            const double fr = at[q][0], fc = at[q][1];
            const double x = mos.x0 + fr * mos.dy, y = mos.y0 + fc * mos.dx;
            int inner = 0;
            ENSURE(same_mesh(&mos, t, &ps[k], x, y, &a, &b, &inner) == 0);
            compared += inner;
        }
    ENSURE(compared >= 8); /* regions inside the mosaic on both axes, in their own frame */
    /* a region over the limit is refused, with the numbers */
    ter_tiles_region reg;
    ENSURE(ter_tiles_mesh_region(t, &ps[0], 0, 0, 100, &reg, &e) == TER_ERR_CAPACITY);
    ENSURE(strstr(e.msg, "beyond the limit of 100 posts") != NULL && !reg.grid.elev);
    free(a.verts), free(b.verts), free(a.index), free(b.index), free(a.blocks), free(b.blocks);
    ter_tiles_close(t);
    ter_grid_free(&mos);
    return 0;
}

/* A file removed after the world was opened: its cell reads as a flat floor
 * at once (no stall), with the pager's message naming the file; the other
 * cells are still the files'. Through the world, as `run` flies it. */
static int test_mosaic_paging_file_removed_after_open(void)
{
    char dir[512], name[600], path[700];
    snprintf(dir, sizeof dir, "%s/removed", test_tmp_dir());
    ENSURE(cut_k(dir, -1, 2) == 0);
    static dyn_vehicle v;
    dyn_error de;
    ENSURE(dyn_vehicle_load_or_default(NULL, &v, &de) == 0);
    wld_world *w = malloc(sizeof *w);
    ENSURE(w);
    snprintf(name, sizeof name, "tiles:%s", dir);
    char msg[512];
    ENSURE(wld_open(w, name, &v, NULL, msg, sizeof msg) == 0);
    ENSURE(w->tiles && w->pager && !w->grid.elev && w->warning[0] == '\0');
    ter_grid mos;
    ter_error e;
    ENSURE(ter_mosaic_load(&mos, dir, NULL, &e) == TER_OK);
    snprintf(path, sizeof path, "%s/cell_0_0.tif", dir);
    ENSURE(unlink(path) == 0);
    /* the whole test mosaic is one 513-post cell: it fails */
    double dd, n[3];
    int mat;
    ENSURE(wld_floor(w, 0, 0, &dd, n, &mat) == 1);
    ENSURE(dd == -(double)w->grid.emax && n[2] == -1);
    char err[256];
    ter_pager_error(w->pager, err, sizeof err);
    ENSURE(strstr(err, "cell 0,0: cell_0_0.tif: ") == err && strstr(err, "flat floor") != NULL);
    ENSURE(ter_pager_get_stats(w->pager).loads_failed == 1);
    char rep[1024];
    ENSURE(wld_pager_report(w, rep, sizeof rep) == 1 && strstr(rep, "budget") && strstr(rep, "cell_0_0.tif"));
    ENSURE(wld_depth(w, 0, 0) == dd && isnan(wld_depth(w, 1e7, 0)));
    wld_close(w);
    /* opened again without it: a gap, reported; the floor elsewhere is the
     * files' (the assembled mosaic without that file) */
    ENSURE(wld_open(w, name, &v, NULL, msg, sizeof msg) == 0);
    ter_grid_free(&mos);
    ENSURE(ter_mosaic_load(&mos, dir, NULL, &e) == TER_OK);
    float fn[3];
    /* the render thread's read never waits: NAN while the cell is absent */
    const ter_pager_stats st0 = ter_pager_get_stats(w->pager);
    ENSURE(st0.resident == 0 && st0.loads_done == 0 && isnan(wld_depth_now(w, 0, 0)));
    ENSURE(wld_floor(w, 0, 0, &dd, n, &mat) == 1 && dd == ter_depth_normal(&mos, 0, 0, fn));
    ENSURE(ter_pager_get_stats(w->pager).loads_failed == 0);
    /* once resident, the same number as the waiting read */
    ENSURE(wld_depth_now(w, 0, 0) == dd && wld_depth_now(w, 0, 0) == wld_depth(w, 0, 0));
    ENSURE(isnan(wld_depth_now(w, 1e7, 0)));
    /* a world read as a batch run reads it never makes the pager's windows */
    ENSURE(!ter_pager_get_stats(w->pager).windows_allocated);
    wld_close(w);
    free(w);
    ter_grid_free(&mos);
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
    {"mosaic_lazy_cells_equal_the_assembled", test_mosaic_lazy_cells_equal_the_assembled},
    {"mosaic_lazy_gap_beyond_the_fill_reach", test_mosaic_lazy_gap_beyond_the_fill_reach},
    {"mosaic_lazy_truncated_file_is_a_gap", test_mosaic_lazy_truncated_file_is_a_gap},
    {"mosaic_paging_flight_within_budget", test_mosaic_paging_flight_within_budget},
    {"mosaic_paging_file_removed_after_open", test_mosaic_paging_file_removed_after_open},
    {"mosaic_mesh_of_the_paged_equals_the_assembled",
     test_mosaic_mesh_of_the_paged_equals_the_assembled},
#endif
    {NULL, NULL},
};
