/* FMI 2.0 co-simulation binary of the ancf-fmu FMUs: a thin C layer over the Python
 * slave, compiled by build_fmu.py with the system C compiler (linux64).
 *
 * Every fmi2 call takes the GIL and calls one method of the bundled Python bridge
 * (resources/<package>/bridge.py), which drives the slave and returns the FMI status.
 * Buffers are passed as addresses; the bridge reads and writes them with ctypes.  Log
 * messages come back through ancf_log(), which calls the host's logger.
 *
 * libpython is not linked: its functions are looked up at run time, first in the process
 * (a Python host, or a C host that preloaded libpython), else in the library named by
 * $ANCF_FMU_LIBPYTHON or, failing that, by the build-time hint ANCF_LIBPYTHON.  When this
 * binary starts the interpreter itself it uses $PYTHONHOME or the build-time
 * ANCF_PYTHONHOME, and never finalizes it (extension modules cannot be unloaded).
 *
 * The binary has no threads, no static constructors or destructors and keeps no Python
 * object beyond an instance's lifetime (except the interpreter itself), so a host may
 * unload it at any time after fmi2FreeInstance.
 */
#include <dlfcn.h>
#include <fcntl.h>
#include <pthread.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>
#include <wchar.h>

#include "fmi2Functions.h"

#ifndef ANCF_LIBPYTHON
#define ANCF_LIBPYTHON ""
#endif
#ifndef ANCF_PYTHONHOME
#define ANCF_PYTHONHOME ""
#endif

/* ----------------------------------------------------------------- Python C API */
typedef struct _object PyObject;
typedef int PyGILState_STATE;
#define PY_FILE_INPUT 257

static struct {
    int loaded;
    int (*IsInitialized)(void);
    const char *(*GetVersion)(void);
    void (*InitializeEx)(int);
    void (*SetPythonHome)(const wchar_t *); /* deprecated since 3.11: may be absent */
    void *(*EvalSaveThread)(void);
    PyGILState_STATE (*GILEnsure)(void);
    void (*GILRelease)(PyGILState_STATE);
    void (*IncRef)(PyObject *);
    void (*DecRef)(PyObject *);
    PyObject *(*DictNew)(void);
    int (*DictSetItemString)(PyObject *, const char *, PyObject *);
    PyObject *(*DictGetItemString)(PyObject *, const char *);
    PyObject *(*ImportModule)(const char *);
    PyObject *(*RunString)(const char *, int, PyObject *, PyObject *, void *);
    PyObject *(*CallMethod)(PyObject *, const char *, const char *, ...);
    long long (*LongAsLongLong)(PyObject *);
    double (*FloatAsDouble)(PyObject *);
    PyObject *(*LongFromVoidPtr)(void *);
    PyObject *(*LongFromLong)(long);
    PyObject *(*UnicodeFromString)(const char *);
    const char *(*UnicodeAsUTF8)(PyObject *);
    PyObject *(*ErrOccurred)(void);
    void (*ErrClear)(void);
} py;

static void *find(void *lib, const char *name, int *missing)
{
    void *symbol = dlsym(lib, name);
    if (!symbol)
        *missing = 1;
    return symbol;
}

/* Resolve the API from handle `lib`; 0 on success. */
static int resolve(void *lib)
{
    int missing = 0;
#define GET(field, name) *(void **)(&py.field) = find(lib, name, &missing)
    GET(IsInitialized, "Py_IsInitialized");
    GET(GetVersion, "Py_GetVersion");
    GET(InitializeEx, "Py_InitializeEx");
    *(void **)(&py.SetPythonHome) = dlsym(lib, "Py_SetPythonHome"); /* optional */
    GET(EvalSaveThread, "PyEval_SaveThread");
    GET(GILEnsure, "PyGILState_Ensure");
    GET(GILRelease, "PyGILState_Release");
    GET(IncRef, "Py_IncRef");
    GET(DecRef, "Py_DecRef");
    GET(DictNew, "PyDict_New");
    GET(DictSetItemString, "PyDict_SetItemString");
    GET(DictGetItemString, "PyDict_GetItemString");
    GET(ImportModule, "PyImport_ImportModule");
    GET(RunString, "PyRun_StringFlags");
    GET(CallMethod, "PyObject_CallMethod");
    GET(LongAsLongLong, "PyLong_AsLongLong");
    GET(FloatAsDouble, "PyFloat_AsDouble");
    GET(LongFromVoidPtr, "PyLong_FromVoidPtr");
    GET(LongFromLong, "PyLong_FromLong");
    GET(UnicodeFromString, "PyUnicode_FromString");
    GET(UnicodeAsUTF8, "PyUnicode_AsUTF8");
    GET(ErrOccurred, "PyErr_Occurred");
    GET(ErrClear, "PyErr_Clear");
#undef GET
    return missing;
}

/* Py_InitializeEx ends the process when it cannot find the standard library, so the
 * home is checked first: <prefix>/lib/pythonX.Y/encodings (or lib64/...) must exist (X.Y
 * of the loaded libpython).  NULL if it does, else the reason. */
static const char *check_home(const char *home)
{
    static char text[4400];
    char path[4200];
    int major = 0, minor = 0;
    size_t n = strcspn(home, ":");
    struct stat info;
    if (!*home)
        return "PYTHONHOME is not set and this FMU knows no Python home "
               "(set PYTHONHOME to the Python's sys.base_prefix)";
    if (sscanf(py.GetVersion(), "%d.%d", &major, &minor) != 2)
        return "cannot read the version of the loaded libpython";
    for (int k = 0; k < 2; k++) { /* sys.platlibdir: lib, or lib64 (Fedora) */
        snprintf(path, sizeof path, "%.*s/%s/python%d.%d/encodings", (int)n, home,
                 k ? "lib64" : "lib", major, minor);
        if (stat(path, &info) == 0 && S_ISDIR(info.st_mode))
            return NULL;
    }
    snprintf(text, sizeof text, "the Python home %.*s has no standard library for "
             "Python %d.%d (%s is missing); set PYTHONHOME to that Python's "
             "sys.base_prefix", (int)n, home, major, minor, path);
    return text;
}

/* Find (or load) libpython and make sure an interpreter runs; NULL or the reason.
 * Called under `ready_lock` (hosts may instantiate from several threads). */
static const char *python_ready_locked(void)
{
    if (!py.loaded) {
        if (resolve(RTLD_DEFAULT) != 0) {
            const char *name = getenv("ANCF_FMU_LIBPYTHON");
            void *lib;
            if (!name || !*name)
                name = ANCF_LIBPYTHON;
            if (!*name)
                return "no Python in this process and no libpython known "
                       "(set ANCF_FMU_LIBPYTHON)";
            lib = dlopen(name, RTLD_NOW | RTLD_GLOBAL);
            if (!lib)
                return "no Python in this process and libpython could not be loaded "
                       "(set ANCF_FMU_LIBPYTHON to a libpython3.X.so)";
            if (resolve(lib) != 0)
                return "the loaded libpython lacks functions this FMU needs";
        }
        py.loaded = 1;
    }
    if (!py.IsInitialized()) {
        static wchar_t home[4096];
        const char *env = getenv("PYTHONHOME");
        const char *prefix = (env && *env) ? env : ANCF_PYTHONHOME;
        const char *problem = check_home(prefix);
        if (problem)
            return problem;
        if (prefix != env && py.SetPythonHome &&
            mbstowcs(home, prefix, 4095) != (size_t)-1)
            py.SetPythonHome(home);
        py.InitializeEx(0);
        py.EvalSaveThread(); /* release the GIL: every call takes it */
    }
    return NULL;
}

static pthread_mutex_t ready_lock = PTHREAD_MUTEX_INITIALIZER;

/* The mutex serialises threads using this copy of the binary; the flock serialises
 * copies (every extraction of an FMU loads its own copy): flock conflicts between
 * separate open() calls, also within one process.  It is held for the start-up only. */
static const char *python_ready(void)
{
    const char *problem;
    int fd;
    pthread_mutex_lock(&ready_lock);
    fd = open("/proc/self/exe", O_RDONLY | O_CLOEXEC);
    if (fd >= 0)
        flock(fd, LOCK_EX);
    problem = python_ready_locked();
    if (fd >= 0) {
        flock(fd, LOCK_UN);
        close(fd);
    }
    pthread_mutex_unlock(&ready_lock);
    return problem;
}

/* ------------------------------------------------------------------- instances */
typedef struct {
    PyObject *bridge; /* bridge.Instance */
    char *name;
    fmi2CallbackFunctions functions;
} Component;

/* Pass `message` to the logger as its format string, every '%' doubled: hosts that
 * format print it as it is, hosts that do not (fmpy) get it without a stray "%s". */
static void log_plain(fmi2CallbackLogger logger, fmi2ComponentEnvironment env,
                      fmi2String name, fmi2Status status, const char *category,
                      const char *message)
{
    size_t n = 0, k = 0;
    char *text;
    if (!logger)
        return;
    for (const char *p = message; *p; p++)
        n += (*p == '%') ? 2 : 1;
    text = (char *)malloc(n + 1);
    if (!text)
        return;
    for (const char *p = message; *p; p++) {
        text[k++] = *p;
        if (*p == '%')
            text[k++] = '%';
    }
    text[k] = '\0';
    logger(env, name ? name : "", status, category, text);
    free(text);
}

/* Called by the bridge (through ctypes) for every message it forwards. */
FMI2_Export void ancf_log(void *c, int status, const char *category, const char *message)
{
    Component *comp = (Component *)c;
    if (comp)
        log_plain(comp->functions.logger, comp->functions.componentEnvironment,
                  comp->name, (fmi2Status)status, category, message);
}

/* Status from a bridge call result (a new reference, or NULL after an exception). */
static fmi2Status status_of(Component *comp, PyObject *result, const char *where)
{
    long long status = fmi2Error;
    if (result) {
        status = py.LongAsLongLong(result);
        py.DecRef(result);
    }
    if (!result || py.ErrOccurred()) {
        char text[256];
        py.ErrClear();
        snprintf(text, sizeof text, "%s: internal error in the Python bridge", where);
        ancf_log(comp, fmi2Error, "logStatusError", text);
        status = fmi2Error;
    }
    return (fmi2Status)status;
}

#define ADDR(p) ((unsigned long long)(uintptr_t)(p))
#define BEGIN(where)                                                                  \
    Component *comp = (Component *)c;                                                 \
    PyGILState_STATE gil;                                                             \
    fmi2Status status;                                                                \
    if (!comp)                                                                        \
        return fmi2Error;                                                             \
    gil = py.GILEnsure();
#define END(call, where)                                                              \
    status = status_of(comp, call, where);                                            \
    py.GILRelease(gil);                                                               \
    return status;
/* Call a bridge method with a Py_BuildValue format and return its status. */
#define BRIDGE(where, method, ...)                                                    \
    BEGIN(where) END(py.CallMethod(comp->bridge, method, __VA_ARGS__), where)

/* Imports once per process under one lock shared by every copy of this binary (hosts
 * instantiate from several threads; a module half imported by another thread must not be
 * seen). */
static const char *BOOT =
    "def _boot(uri, guid, name, visible, logging_on, log_address, component):\n"
    "    import sys, threading, types\n"
    "    shared = sys.modules.setdefault('_ancf_fmu_boot', types.ModuleType('_ancf_fmu_boot'))\n"
    "    with shared.__dict__.setdefault('lock', threading.RLock()):\n"
    "        return _instance(uri, guid, name, visible, logging_on, log_address, component)\n"
    "def _instance(uri, guid, name, visible, logging_on, log_address, component):\n"
    "    import importlib, importlib.util, json, sys\n"
    "    from pathlib import Path\n"
    "    from urllib.parse import unquote, urlparse\n"
    "    parts = urlparse(uri)\n"
    "    if parts.scheme != 'file':\n"
    "        raise ValueError(f'fmuResourceLocation {uri!r} is not a file URI')\n"
    "    path = Path(unquote(parts.path))\n"
    "    config = json.loads((path / 'ancf_fmu.json').read_text('utf-8'))\n"
    "    package = config['package']\n"
    "    if package not in sys.modules:\n"
    "        spec = importlib.util.spec_from_file_location(package,\n"
    "            path / package / '__init__.py',\n"
    "            submodule_search_locations=[str(path / package)])\n"
    "        module = importlib.util.module_from_spec(spec)\n"
    "        sys.modules[package] = module\n"
    "        try:\n"
    "            spec.loader.exec_module(module)\n"
    "        except BaseException:\n"
    "            del sys.modules[package]\n"
    "            raise\n"
    "    bridge = importlib.import_module(package + '.bridge')\n"
    "    return bridge.Instance(path, config, guid, name, visible, logging_on,\n"
    "                           log_address, component)\n"
    "try:\n"
    "    instance = _boot(uri, guid, name, visible, logging_on, log_address, component)\n"
    "except BaseException as exc:\n"
    "    import traceback\n"
    "    error = ''.join(traceback.format_exception_only(type(exc), exc)).strip()\n";

static int put(PyObject *dict, const char *key, PyObject *value)
{
    int failed = !value || py.DictSetItemString(dict, key, value) != 0;
    if (value)
        py.DecRef(value);
    return failed;
}

/* Run BOOT; the bridge instance (new reference) or NULL with `error` filled. */
static PyObject *boot(Component *comp, fmi2String uri, fmi2String guid,
                      fmi2Boolean visible, fmi2Boolean logging_on, char *error,
                      size_t size)
{
    PyObject *globals = py.DictNew(), *result, *instance = NULL, *text;
    int failed = !globals;
    if (!failed) {
        failed |= put(globals, "__builtins__", py.ImportModule("builtins"));
        failed |= put(globals, "uri", py.UnicodeFromString(uri));
        failed |= put(globals, "guid", py.UnicodeFromString(guid));
        failed |= put(globals, "name", py.UnicodeFromString(comp->name));
        failed |= put(globals, "visible", py.LongFromLong(visible));
        failed |= put(globals, "logging_on", py.LongFromLong(logging_on));
        failed |= put(globals, "log_address", py.LongFromVoidPtr((void *)&ancf_log));
        failed |= put(globals, "component", py.LongFromVoidPtr(comp));
    }
    result = failed ? NULL : py.RunString(BOOT, PY_FILE_INPUT, globals, globals, NULL);
    if (result) {
        py.DecRef(result);
        instance = py.DictGetItemString(globals, "instance"); /* borrowed */
        text = py.DictGetItemString(globals, "error");
        if (text)
            snprintf(error, size, "%s", py.UnicodeAsUTF8(text));
    } else {
        snprintf(error, size, "the Python bridge could not be started");
    }
    if (instance)
        py.IncRef(instance); /* outlives the globals */
    if (globals)
        py.DecRef(globals);
    py.ErrClear();
    return instance;
}

/* ------------------------------------------------------------ FMI 2.0 functions */
FMI2_Export const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
FMI2_Export const char *fmi2GetVersion(void) { return fmi2Version; }

FMI2_Export fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType,
                                          fmi2String fmuGUID,
                                          fmi2String fmuResourceLocation,
                                          const fmi2CallbackFunctions *functions,
                                          fmi2Boolean visible, fmi2Boolean loggingOn)
{
    fmi2CallbackLogger logger = functions ? functions->logger : NULL;
    fmi2ComponentEnvironment env = functions ? functions->componentEnvironment : NULL;
    const char *problem = NULL;
    char error[1024] = "";
    Component *comp;
    PyGILState_STATE gil;
    if (fmuType != fmi2CoSimulation)
        problem = "fmi2Instantiate: this FMU supports co-simulation only";
    else if (!fmuResourceLocation)
        problem = "fmi2Instantiate: fmuResourceLocation is NULL";
    else if (!fmuGUID)
        problem = "fmi2Instantiate: fmuGUID is NULL";
    else
        problem = python_ready();
    if (problem) {
        log_plain(logger, env, instanceName, fmi2Error, "logStatusError", problem);
        return NULL;
    }
    comp = (Component *)calloc(1, sizeof *comp);
    if (!comp)
        return NULL;
    comp->name = strdup(instanceName ? instanceName : "");
    if (functions)
        comp->functions = *functions;
    gil = py.GILEnsure();
    comp->bridge = boot(comp, fmuResourceLocation, fmuGUID, visible, loggingOn, error,
                        sizeof error);
    py.GILRelease(gil);
    if (!comp->bridge) {
        char text[1200];
        snprintf(text, sizeof text, "fmi2Instantiate failed: %s", error);
        log_plain(logger, env, instanceName, fmi2Error, "logStatusError", text);
        free(comp->name);
        free(comp);
        return NULL;
    }
    return comp;
}

FMI2_Export void fmi2FreeInstance(fmi2Component c)
{
    Component *comp = (Component *)c;
    PyGILState_STATE gil;
    if (!comp)
        return;
    gil = py.GILEnsure();
    status_of(comp, py.CallMethod(comp->bridge, "free", NULL), "fmi2FreeInstance");
    py.DecRef(comp->bridge);
    py.GILRelease(gil);
    free(comp->name);
    free(comp);
}

FMI2_Export fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn,
                                           size_t nCategories,
                                           const fmi2String categories[])
{
    BRIDGE("fmi2SetDebugLogging", "set_debug_logging", "iKK", (int)loggingOn,
           (unsigned long long)nCategories, ADDR(categories))
}

FMI2_Export fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined,
                                           fmi2Real tolerance, fmi2Real startTime,
                                           fmi2Boolean stopTimeDefined, fmi2Real stopTime)
{
    BRIDGE("fmi2SetupExperiment", "setup_experiment", "iddid", (int)toleranceDefined,
           tolerance, startTime, (int)stopTimeDefined, stopTime)
}

FMI2_Export fmi2Status fmi2EnterInitializationMode(fmi2Component c)
{
    BRIDGE("fmi2EnterInitializationMode", "enter_initialization_mode", NULL)
}

FMI2_Export fmi2Status fmi2ExitInitializationMode(fmi2Component c)
{
    BRIDGE("fmi2ExitInitializationMode", "exit_initialization_mode", NULL)
}

FMI2_Export fmi2Status fmi2Terminate(fmi2Component c)
{
    BRIDGE("fmi2Terminate", "terminate", NULL)
}

FMI2_Export fmi2Status fmi2Reset(fmi2Component c)
{
    BRIDGE("fmi2Reset", "reset", NULL)
}

/* Variable access: kind is "Real", "Integer", "Boolean" or "String". */
#define ACCESS(fname, method, kind, type)                                             \
    FMI2_Export fmi2Status fname(fmi2Component c, const fmi2ValueReference vr[],      \
                                 size_t nvr, type value[])                            \
    {                                                                                 \
        BRIDGE(#fname, method, "sKKK", kind, ADDR(vr), (unsigned long long)nvr,       \
               ADDR(value))                                                           \
    }
ACCESS(fmi2GetReal, "get", "Real", fmi2Real)
ACCESS(fmi2GetInteger, "get", "Integer", fmi2Integer)
ACCESS(fmi2GetBoolean, "get", "Boolean", fmi2Boolean)
ACCESS(fmi2GetString, "get", "String", fmi2String)
ACCESS(fmi2SetReal, "set", "Real", const fmi2Real)
ACCESS(fmi2SetInteger, "set", "Integer", const fmi2Integer)
ACCESS(fmi2SetBoolean, "set", "Boolean", const fmi2Boolean)
ACCESS(fmi2SetString, "set", "String", const fmi2String)

/* ---------------------------------------------------------------- FMU state */
FMI2_Export fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *FMUstate)
{
    BRIDGE("fmi2GetFMUstate", "get_state", "K", ADDR(FMUstate))
}

FMI2_Export fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate FMUstate)
{
    BRIDGE("fmi2SetFMUstate", "set_state", "K", ADDR(FMUstate))
}

FMI2_Export fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *FMUstate)
{
    BRIDGE("fmi2FreeFMUstate", "free_state", "K", ADDR(FMUstate))
}

FMI2_Export fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate FMUstate,
                                                  size_t *size)
{
    BRIDGE("fmi2SerializedFMUstateSize", "serialized_size", "KK", ADDR(FMUstate),
           ADDR(size))
}

FMI2_Export fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate FMUstate,
                                             fmi2Byte serializedState[], size_t size)
{
    BRIDGE("fmi2SerializeFMUstate", "serialize", "KKK", ADDR(FMUstate),
           ADDR(serializedState), (unsigned long long)size)
}

FMI2_Export fmi2Status fmi2DeSerializeFMUstate(fmi2Component c,
                                               const fmi2Byte serializedState[],
                                               size_t size, fmi2FMUstate *FMUstate)
{
    BRIDGE("fmi2DeSerializeFMUstate", "deserialize", "KKK", ADDR(serializedState),
           (unsigned long long)size, ADDR(FMUstate))
}

/* ------------------------------------------------------------- co-simulation */
FMI2_Export fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint,
                                  fmi2Real communicationStepSize,
                                  fmi2Boolean noSetFMUStatePriorToCurrentPoint)
{
    BRIDGE("fmi2DoStep", "do_step", "ddi", currentCommunicationPoint,
           communicationStepSize, (int)noSetFMUStatePriorToCurrentPoint)
}

FMI2_Export fmi2Status fmi2CancelStep(fmi2Component c)
{
    BRIDGE("fmi2CancelStep", "unsupported", "s", "fmi2CancelStep")
}

/* Status queries: kind is the fmi2StatusKind, value the address to write. */
#define STATUS(fname, type)                                                           \
    FMI2_Export fmi2Status fname(fmi2Component c, const fmi2StatusKind s, type *value) \
    {                                                                                 \
        BRIDGE(#fname, "status", "ssiK", #fname, #type, (int)s, ADDR(value))          \
    }
STATUS(fmi2GetStatus, fmi2Status)
STATUS(fmi2GetRealStatus, fmi2Real)
STATUS(fmi2GetIntegerStatus, fmi2Integer)
STATUS(fmi2GetBooleanStatus, fmi2Boolean)
STATUS(fmi2GetStringStatus, fmi2String)

/* Capabilities this FMU does not declare (modelDescription: false / absent). */
FMI2_Export fmi2Status fmi2GetDirectionalDerivative(fmi2Component c,
                                                    const fmi2ValueReference vUnknown[],
                                                    size_t nUnknown,
                                                    const fmi2ValueReference vKnown[],
                                                    size_t nKnown, const fmi2Real dv[],
                                                    fmi2Real dz[])
{
    (void)vUnknown; (void)nUnknown; (void)vKnown; (void)nKnown; (void)dv; (void)dz;
    BRIDGE("fmi2GetDirectionalDerivative", "unsupported", "s",
           "fmi2GetDirectionalDerivative")
}

FMI2_Export fmi2Status fmi2SetRealInputDerivatives(fmi2Component c,
                                                   const fmi2ValueReference vr[],
                                                   size_t nvr, const fmi2Integer order[],
                                                   const fmi2Real value[])
{
    (void)vr; (void)nvr; (void)order; (void)value;
    BRIDGE("fmi2SetRealInputDerivatives", "unsupported", "s",
           "fmi2SetRealInputDerivatives")
}

FMI2_Export fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c,
                                                    const fmi2ValueReference vr[],
                                                    size_t nvr, const fmi2Integer order[],
                                                    fmi2Real value[])
{
    (void)vr; (void)nvr; (void)order; (void)value;
    BRIDGE("fmi2GetRealOutputDerivatives", "unsupported", "s",
           "fmi2GetRealOutputDerivatives")
}
