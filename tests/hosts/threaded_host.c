/* Test host: N threads start together, each loads the FMU binary of its own extracted
 * directory (its own copy of the .so), instantiates, steps and frees.  No Python in the
 * process: the first instantiations race to start the interpreter.
 *
 * Usage: threaded_host <modelIdentifier> <steps> <dir> [<dir> ...]
 * Prints "ok <i> <tip value>" per thread; exit code 0 if every thread succeeded.
 */
#include <dlfcn.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"

typedef struct {
    const char *dir;
    const char *model;
    int steps, index, ok;
    double value;
} Job;

static pthread_barrier_t start;

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status,
                   fmi2String category, fmi2String message, ...)
{
    (void)env;
    (void)category;
    printf("log %s [%d] %s\n", name, status, message);
}

static int guid_of(const char *dir, char *guid, size_t size)
{
    char path[4096], head[8192];
    FILE *f;
    size_t n;
    char *start, *end;
    snprintf(path, sizeof path, "%s/modelDescription.xml", dir);
    if (!(f = fopen(path, "rb")))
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

static void *run(void *arg)
{
    Job *job = (Job *)arg;
    char lib[4096], res[4096], guid[256];
    fmi2CallbackFunctions cb = {logger, calloc, free, NULL, NULL};
    fmi2ValueReference vr = 0;
    pthread_barrier_wait(&start); /* every thread waits here exactly once */
    snprintf(lib, sizeof lib, "%s/binaries/linux64/%s.so", job->dir, job->model);
    snprintf(res, sizeof res, "file://%s/resources", job->dir);
    void *h = dlopen(lib, RTLD_NOW | RTLD_LOCAL);
    if (!h || guid_of(job->dir, guid, sizeof guid) != 0)
        return NULL;
#define SYM(n) n##TYPE *n = (n##TYPE *)dlsym(h, #n)
    SYM(fmi2Instantiate);
    SYM(fmi2EnterInitializationMode);
    SYM(fmi2ExitInitializationMode);
    SYM(fmi2DoStep);
    SYM(fmi2GetReal);
    SYM(fmi2FreeInstance);
    fmi2Component c = fmi2Instantiate("thread", fmi2CoSimulation, guid, res, &cb,
                                      fmi2False, fmi2False);
    if (!c)
        return NULL;
    int status = fmi2EnterInitializationMode(c) | fmi2ExitInitializationMode(c);
    for (int k = 0; k < job->steps && status == fmi2OK; k++)
        status = fmi2DoStep(c, k * 1e-3, 1e-3, fmi2True);
    status |= fmi2GetReal(c, &vr, 1, &job->value);
    fmi2FreeInstance(c);
    job->ok = status == fmi2OK;
    return NULL;
}

int main(int argc, char **argv)
{
    int n = argc - 3, failed = 0;
    pthread_t threads[64];
    Job jobs[64];
    if (argc < 4 || n > 64) {
        fprintf(stderr, "usage: %s model steps dir [dir ...]\n", argv[0]);
        return 2;
    }
    pthread_barrier_init(&start, NULL, (unsigned)n);
    for (int i = 0; i < n; i++) {
        jobs[i] = (Job){argv[3 + i], argv[1], atoi(argv[2]), i, 0, 0.0};
        pthread_create(&threads[i], NULL, run, &jobs[i]);
    }
    for (int i = 0; i < n; i++) {
        pthread_join(threads[i], NULL);
        if (jobs[i].ok)
            printf("ok %d %.17g\n", i, jobs[i].value);
        else
            failed = 1;
    }
    return failed;
}
