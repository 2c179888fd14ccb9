/* Minimal non-Python FMI 2.0 co-simulation host for the ANCF beam FMU.
 *
 * Build:  cc -I<fmi2 headers> -o c_host c_host.c -ldl
 * Run:    PYTHONPATH=<site-packages with numpy, scipy> \
 *         ./c_host <extracted FMU dir> <modelIdentifier> <steps> <step size [s]> <vr>
 *
 * Steps the FMU with default parameters and prints "status <s> t <t> value <y>" for the
 * Real with value reference <vr> (and <vr>+1).  The FMU's native binary loads the
 * libpython it was built with (or $ANCF_FMU_LIBPYTHON) when the host has no Python;
 * an FMU built with PythonFMU's binary (build_fmu --binary pythonfmu) needs
 * LD_PRELOAD=<libpython3.X.so.1.0> PYTHONHOME=<base prefix> instead (README, "From a
 * non-Python host").
 */
#include <dlfcn.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status,
                   fmi2String category, fmi2String message, ...)
{
    (void)env;
    (void)category;
    printf("log %s [%d] %s\n", name, status, message);
}

/* The guid attribute of <dir>/modelDescription.xml (fmi2Instantiate checks it). */
static int read_guid(const char *dir, char *guid, size_t size)
{
    char path[4096], head[8192];
    const char *start, *end;
    size_t n;
    FILE *f;
    snprintf(path, sizeof path, "%s/modelDescription.xml", dir);
    f = fopen(path, "rb");
    if (!f)
        return -1;
    n = fread(head, 1, sizeof head - 1, f);
    fclose(f);
    head[n] = '\0';
    start = strstr(head, "guid=\"");
    end = start ? strchr(start + 6, '"') : NULL;
    if (!end || (size_t)(end - start - 6) >= size)
        return -1;
    memcpy(guid, start + 6, (size_t)(end - start - 6));
    guid[end - start - 6] = '\0';
    return 0;
}

int main(int argc, char **argv)
{
    char guid[256];
    char lib[4096], res[4096];
    if (argc != 6) {
        fprintf(stderr, "usage: %s dir modelIdentifier steps dt vr\n", argv[0]);
        return 2;
    }
    snprintf(lib, sizeof lib, "%s/binaries/linux64/%s.so", argv[1], argv[2]);
    snprintf(res, sizeof res, "file://%s/resources", argv[1]);
    if (read_guid(argv[1], guid, sizeof guid) != 0) {
        printf("no guid in %s/modelDescription.xml\n", argv[1]);
        return 3;
    }
    void *h = dlopen(lib, RTLD_NOW | RTLD_LOCAL);
    if (!h) {
        printf("dlopen failed: %s\n", dlerror());
        return 3;
    }
#define SYM(n) n##TYPE *n = (n##TYPE *)dlsym(h, #n)
    SYM(fmi2Instantiate);
    SYM(fmi2SetupExperiment);
    SYM(fmi2EnterInitializationMode);
    SYM(fmi2ExitInitializationMode);
    SYM(fmi2DoStep);
    SYM(fmi2GetReal);
    SYM(fmi2Terminate);
    SYM(fmi2FreeInstance);
    fmi2CallbackFunctions cb = {logger, calloc, free, NULL, NULL};
    fmi2Component c = fmi2Instantiate("c_host", fmi2CoSimulation, guid, res, &cb,
                                      fmi2False, fmi2True);
    if (!c) {
        printf("fmi2Instantiate failed\n");
        return 4;
    }
    int status = fmi2SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0);
    status |= fmi2EnterInitializationMode(c);
    status |= fmi2ExitInitializationMode(c);
    int steps = atoi(argv[3]);
    double dt = atof(argv[4]), t = 0.0;
    for (int k = 0; k < steps && status == fmi2OK; k++) {
        status = fmi2DoStep(c, t, dt, fmi2True);
        t = (k + 1) * dt;
    }
    fmi2ValueReference vr[2] = {(fmi2ValueReference)atoi(argv[5]),
                                (fmi2ValueReference)atoi(argv[5]) + 1};
    double y[2] = {0.0, 0.0};
    status |= fmi2GetReal(c, vr, 2, y);
    printf("status %d t %.17g value %.17g %.17g\n", status, t, y[0], y[1]);
    fmi2Terminate(c);
    fmi2FreeInstance(c);
    return status;
}
