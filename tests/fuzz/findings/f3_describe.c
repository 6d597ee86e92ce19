/* Finding F3 (findings/README.md): describing an R assumption whose
 * parameters fail ava_rke_check reads outside them.
 *
 *   cc -fsanitize=address,undefined -g -Iinclude tests/fuzz/findings/f3_describe.c \
 *      src/core/*.c -lgsl -lgslcblas -lm -o f3 && ./f3 table && ./f3 null
 *
 * "table": a table of n = 0 nodes: table_describe reads z[n - 1] = z[-1]
 *          (heap-buffer-overflow, src/core/rke.c, table_describe);
 * "null":  an assumption without parameters: the describe functions
 *          dereference NULL (rke.c constant/exponential/linear/table/
 *          callback, rke_balance.c, rke_diffusive.c), while
 *          ava_rheology_describe prints "no rheology" in that case. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "avashear/avashear.h"

int main(int argc, char **argv)
{
    char buf[256];
    ava_error err;
    if (argc > 1 && strcmp(argv[1], "table") == 0) {
        double *z = malloc(sizeof(double)), *v = malloc(sizeof(double));
        z[0] = 0;
        v[0] = 0;
        ava_rke_table_params t = { 0, z, v };
        ava_rke r = { &ava_rke_table_type, &t };
        printf("check: %d (%s)\n", ava_rke_check(&r, &err), err.message);
        ava_rke_describe(&r, buf, sizeof buf);
        printf("describe: %s\n", buf);
        free(z);
        free(v);
    } else {
        ava_rke r = { &ava_rke_constant_type, NULL };
        printf("check: %d (%s)\n", ava_rke_check(&r, &err), err.message);
        ava_rke_describe(&r, buf, sizeof buf);
        printf("describe: %s\n", buf);
    }
    return 0;
}
