/* The C API's error paths and direct construction, as a C program sees them. Prints "ok" and
 * exits 0, or names the first failed check and exits 1.
 *
 * Usage: api TABLE_FILE MISSING_FILE */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "tetraspec.h"

static int failures = 0;

#define CHECK(cond)                                                       \
    do {                                                                  \
        if (!(cond)) {                                                    \
            fprintf(stderr, "%s:%d: failed: %s\n", __FILE__, __LINE__, #cond); \
            failures++;                                                   \
        }                                                                 \
    } while (0)

int main(int argc, char **argv) {
    if (argc != 3) {
        fprintf(stderr, "usage: %s TABLE_FILE MISSING_FILE\n", argv[0]);
        return 2;
    }
    CHECK(tetraspec_samples() == TETRASPEC_SAMPLES);
    double wavelengths[TETRASPEC_SAMPLES];
    CHECK(tetraspec_wavelengths(wavelengths) == TETRASPEC_CODE_OK);
    CHECK(wavelengths[0] == TETRASPEC_LAMBDA_MIN && wavelengths[TETRASPEC_SAMPLES - 1] == 780.0);

    /* A missing file: NULL, and an error object naming the file. */
    TetraspecError *error = NULL;
    CHECK(tetraspec_table_load(argv[2], &error) == NULL);
    CHECK(error != NULL && tetraspec_error_code(error) == TETRASPEC_CODE_IO);
    CHECK(error != NULL && strstr(tetraspec_error_message(error), argv[2]) != NULL);
    tetraspec_error_free(error);
    error = NULL;
    /* NULL pointers are refused, never read. */
    CHECK(tetraspec_table_load(NULL, &error) == NULL);
    CHECK(tetraspec_error_code(error) == TETRASPEC_CODE_NULL_POINTER);
    tetraspec_error_free(error);
    error = NULL;
    CHECK(tetraspec_table_load(argv[2], NULL) == NULL); /* no error object asked for */
    tetraspec_error_free(NULL);
    CHECK(tetraspec_error_code(NULL) == TETRASPEC_CODE_NULL_POINTER);

    const float rgb[3] = {0.4f, 0.5f, 0.3f};
    const float hero[2] = {450.0f, 650.0f};
    float out[TETRASPEC_SAMPLES];
    CHECK(isnan(tetraspec_table_value(NULL, rgb, 550.0f)));
    CHECK(tetraspec_table_values(NULL, rgb, hero, 2, out) == TETRASPEC_CODE_NULL_POINTER);
    CHECK(tetraspec_table_spectrum(NULL, rgb, out) == TETRASPEC_CODE_NULL_POINTER);
    CHECK(tetraspec_table_method(NULL) == NULL && tetraspec_table_resolution(NULL) == 0);
    tetraspec_table_free(NULL);

    TetraspecTable *table = tetraspec_table_load(argv[1], &error);
    CHECK(table != NULL && error == NULL);
    if (table != NULL) {
        const float nan_rgb[3] = {NAN, 0.5f, 0.5f};
        CHECK(isnan(tetraspec_table_value(table, nan_rgb, 550.0f)));
        CHECK(tetraspec_table_values(table, nan_rgb, hero, 2, out) == TETRASPEC_CODE_INVALID_COLOR);
        CHECK(tetraspec_table_values(table, rgb, hero, 2, NULL) == TETRASPEC_CODE_NULL_POINTER);
        float v = tetraspec_table_value(table, rgb, 550.0f);
        CHECK(v >= 0.0f && v <= 1.0f);
        tetraspec_table_free(table);
    }

    /* Direct construction: an unknown method is refused with a message naming it. */
    TetraspecUpsamplerOptions options;
    CHECK(tetraspec_upsampler_options_default(&options) == TETRASPEC_CODE_OK);
    options.method = "lut";
    CHECK(tetraspec_upsampler_new(&options, &error) == NULL);
    CHECK(tetraspec_error_code(error) == TETRASPEC_CODE_INVALID_ARGUMENT);
    CHECK(strstr(tetraspec_error_message(error), "'lut'") != NULL);
    tetraspec_error_free(error);
    error = NULL;
    CHECK(tetraspec_upsampler_new(NULL, NULL) == NULL);

    options.method = NULL; /* the default, tetra */
    TetraspecUpsampler *up = tetraspec_upsampler_new(&options, &error);
    CHECK(up != NULL && error == NULL);
    if (up != NULL) {
        const double grey[3] = {0.2, 0.2, 0.2};
        double spectrum[TETRASPEC_SAMPLES];
        TetraspecInfo info;
        CHECK(tetraspec_upsample_xyz(up, grey, spectrum, &info, &error) == TETRASPEC_CODE_OK);
        CHECK(info.status == TETRASPEC_STATUS_EXACT && info.delta_e2000 < 1e-6);
        CHECK(fabs(info.xyz[1] - 0.2) < 1e-9);
        const double nan_xyz[3] = {0.2, NAN, 0.2};
        CHECK(tetraspec_upsample_xyz(up, nan_xyz, spectrum, &info, &error) == TETRASPEC_CODE_INVALID_COLOR);
        CHECK(error != NULL && strstr(tetraspec_error_message(error), "non-finite") != NULL);
        tetraspec_error_free(error);
        error = NULL;
        const double red[3] = {0.7, 0.1, 0.1};
        CHECK(tetraspec_upsample_rgb(up, "srgb", red, spectrum, NULL, NULL) == TETRASPEC_CODE_OK);
        CHECK(spectrum[TETRASPEC_SAMPLES - 1] > spectrum[0]);
        CHECK(tetraspec_upsample_rgb(up, "no-such-space", red, spectrum, NULL, NULL) ==
              TETRASPEC_CODE_INVALID_ARGUMENT);
        tetraspec_upsampler_free(up);
    }
    tetraspec_upsampler_free(NULL);

    if (failures == 0) {
        printf("ok\n");
    }
    return failures == 0 ? 0 : 1;
}
