/* The reflectance spectrum of a linear sRGB colour by the paper's construction, under D65 and
 * the CIE 1931 observer, with how it was made.
 *
 * Usage: upsample R G B   (linear sRGB, e.g. 0.6 0.25 0.1)
 *
 * Prints "status S, dE2000 D", then one "WAVELENGTH VALUE" line per sample (380-780 nm by
 * 5 nm). Exit status: 0, or 1 with a message on standard error. */
#include <stdio.h>
#include <stdlib.h>

#include "tetraspec.h"

static const char *status_name(TetraspecStatus status) {
    switch (status) {
    case TETRASPEC_STATUS_EXACT: return "exact";
    case TETRASPEC_STATUS_FALLBACK: return "fallback";
    case TETRASPEC_STATUS_FITTED: return "fitted";
    case TETRASPEC_STATUS_MAPPED: return "mapped";
    }
    return "?";
}

int main(int argc, char **argv) {
    if (argc != 4) {
        fprintf(stderr, "usage: %s R G B   (linear sRGB)\n", argv[0]);
        return 2;
    }
    const double rgb[3] = {strtod(argv[1], NULL), strtod(argv[2], NULL), strtod(argv[3], NULL)};

    TetraspecUpsamplerOptions options;
    tetraspec_upsampler_options_default(&options); /* tetra, D65, cie1931, embedded base */
    TetraspecError *error = NULL;
    TetraspecUpsampler *up = tetraspec_upsampler_new(&options, &error);
    if (up == NULL) {
        fprintf(stderr, "upsample: %s\n", tetraspec_error_message(error));
        tetraspec_error_free(error);
        return 1;
    }

    double spectrum[TETRASPEC_SAMPLES];
    double wavelengths[TETRASPEC_SAMPLES];
    TetraspecInfo info;
    if (tetraspec_upsample_rgb(up, "srgb", rgb, spectrum, &info, &error) != TETRASPEC_CODE_OK) {
        fprintf(stderr, "upsample: %s\n", tetraspec_error_message(error));
        tetraspec_error_free(error);
        tetraspec_upsampler_free(up);
        return 1;
    }
    tetraspec_wavelengths(wavelengths);
    printf("status %s, dE2000 %.3g\n", status_name(info.status), info.delta_e2000);
    for (int i = 0; i < TETRASPEC_SAMPLES; i++) {
        /* %.17g prints every double exactly. */
        printf("%g %.17g\n", wavelengths[i], spectrum[i]);
    }
    tetraspec_upsampler_free(up);
    return 0;
}
