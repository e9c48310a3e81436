#!/bin/bash
# bench/mk_tiles.sh DIR K [SPACING]: K x K GeoTIFF files of 512 x 512 posts
# (SPACING m, default 30; UTM zone 10N, a rough floor 250-700 m deep) in DIR,
# the tiles:DIR worlds that docs/terrain.md's paging figures were measured
# on, e.g.
#   bash bench/mk_tiles.sh /tmp/t8 8
#   /usr/bin/time -f %M build/auvsim run --tape tests/reference/tapes/zigzag.tape \
#       --world tiles:/tmp/t8 --quiet
# It compiles a small GDAL program (libgdal-dev, in scripts/setup.sh) into a
# temporary directory and runs it.
set -euo pipefail
if [ $# -lt 2 ]; then
    echo "usage: bash bench/mk_tiles.sh DIR K [SPACING]" >&2
    exit 2
fi
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cat > "$tmp/gen.c" <<'C'
#include <gdal.h>
#include <math.h>
#include <ogr_srs_api.h>
#include <stdio.h>
#include <stdlib.h>
#include <sys/stat.h>
int main(int argc, char **argv)
{
    const char *dir = argv[1];
    const int K = atoi(argv[2]), N = 512;
    const double S = argc > 3 ? atof(argv[3]) : 30;
    if (K < 1 || K > 64 || !(S > 0)) {
        fprintf(stderr, "mk_tiles: K from 1 to 64 and a positive spacing\n");
        return 2;
    }
    mkdir(dir, 0755);
    GDALAllRegister();
    OGRSpatialReferenceH srs = OSRNewSpatialReference(NULL);
    OSRImportFromEPSG(srs, 32610);
    float *z = malloc(sizeof *z * N * N);
    for (int i = 0; i < K; i++)
        for (int j = 0; j < K; j++) {
            char path[4096];
            snprintf(path, sizeof path, "%s/tile_%02d_%02d.tif", dir, i, j);
            GDALDatasetH ds =
                GDALCreate(GDALGetDriverByName("GTiff"), path, N, N, 1, GDT_Float32, NULL);
            if (!ds) {
                fprintf(stderr, "mk_tiles: cannot write %s\n", path);
                return 1;
            }
            double gt[6] = {590000 + j * N * S, S, 0, 4070000 - i * N * S, 0, -S};
            GDALSetGeoTransform(ds, gt);
            GDALSetSpatialRef(ds, srs);
            for (int r = 0; r < N; r++)
                for (int c = 0; c < N; c++) {
                    const double x = (j * N + c) * S * 10, y = (i * N + r) * S * 10;
                    z[r * N + c] = (float)(-400 - 0.01 * x + 150 * sin(x / 1900.0) * cos(y / 2300.0) +
                                           10 * sin(x / 97.0 + y / 131.0));
                }
            if (GDALRasterIO(GDALGetRasterBand(ds, 1), GF_Write, 0, 0, N, N, z, N, N,
                             GDT_Float32, 0, 0) != CE_None) {
                fprintf(stderr, "mk_tiles: cannot write %s\n", path);
                return 1;
            }
            GDALClose(ds);
        }
    free(z);
    OSRDestroySpatialReference(srs);
    return 0;
}
C
cc -O2 -o "$tmp/gen" "$tmp/gen.c" $(pkg-config --cflags --libs gdal) -lm
"$tmp/gen" "$@"
