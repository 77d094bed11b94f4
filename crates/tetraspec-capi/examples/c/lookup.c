/* Looks up reflectances in a tetraspec table file the way a renderer does: one wavelength,
 * a path's four hero wavelengths, and a whole spectrum on the 380-780 nm / 5 nm grid.
 *
 * Usage: lookup TABLE_FILE   (a table from `tetraspec bake`)
 *
 * Prints the table's description, then for each colour (linear RGB of the table's space)
 * one line per lookup: "value R G B : V", "values R G B : V V V V", "spectrum R G B : V ...".
 * Exit status: 0, or 1 with a message on standard error when the table cannot be used. */
#include <stdio.h>

#include "tetraspec.h"

int main(int argc, char **argv) {
    if (argc != 2) {
        fprintf(stderr, "usage: %s TABLE_FILE\n", argv[0]);
        return 2;
    }
    TetraspecError *error = NULL;
    TetraspecTable *table = tetraspec_table_load(argv[1], &error);
    if (table == NULL) {
        fprintf(stderr, "lookup: %s\n", tetraspec_error_message(error));
        tetraspec_error_free(error);
        return 1;
    }
    printf("table %s, space %s, illuminant %s, observer %s, resolution %zu\n",
           tetraspec_table_method(table), tetraspec_table_space(table),
           tetraspec_table_illuminant(table), tetraspec_table_observer(table),
           tetraspec_table_resolution(table));

    static const float colours[][3] = {
        {0.8f, 0.3f, 0.1f}, {0.2f, 0.5f, 0.3f}, {0.05f, 0.05f, 0.9f}, {1.2f, -0.1f, 0.5f},
    };
    const float hero[4] = {430.0f, 530.0f, 630.0f, 730.0f};
    for (size_t c = 0; c < sizeof colours / sizeof colours[0]; c++) {
        const float *rgb = colours[c];
        /* %.9g prints every float exactly: a reader gets back the same bits. */
        printf("value %.9g %.9g %.9g : %.9g\n", rgb[0], rgb[1], rgb[2],
               tetraspec_table_value(table, rgb, 550.0f));

        float r[4];
        TetraspecCode code = tetraspec_table_values(table, rgb, hero, 4, r);
        if (code != TETRASPEC_CODE_OK) {
            fprintf(stderr, "lookup: tetraspec_table_values failed with code %d\n", (int)code);
            tetraspec_table_free(table);
            return 1;
        }
        printf("values %.9g %.9g %.9g :", rgb[0], rgb[1], rgb[2]);
        for (int k = 0; k < 4; k++) {
            printf(" %.9g", r[k]);
        }
        printf("\n");

        float spectrum[TETRASPEC_SAMPLES];
        code = tetraspec_table_spectrum(table, rgb, spectrum);
        if (code != TETRASPEC_CODE_OK) {
            fprintf(stderr, "lookup: tetraspec_table_spectrum failed with code %d\n", (int)code);
            tetraspec_table_free(table);
            return 1;
        }
        printf("spectrum %.9g %.9g %.9g :", rgb[0], rgb[1], rgb[2]);
        for (int i = 0; i < TETRASPEC_SAMPLES; i++) {
            printf(" %.9g", spectrum[i]);
        }
        printf("\n");
    }
    tetraspec_table_free(table);
    return 0;
}
