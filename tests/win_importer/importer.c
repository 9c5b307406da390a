/* A small FMI 2.0 importer, the same source on every platform, for comparing one FMU's binaries:
 * compiled for Windows (x86_64-w64-mingw32-gcc, LoadLibrary/GetProcAddress) it runs a
 * binaries/win64/<id>.dll under wine64; compiled natively (dlopen/dlsym) it runs
 * binaries/linux64/<id>.so (and, cross-compiled for aarch64, binaries/aarch64-linux/ under
 * qemu-aarch64).  Both then run the identical algorithm on the identical inputs:
 *
 *   Co-Simulation:  t_n = start + n h; set the inputs at t_n; record; fmi2DoStep(t_n, h).
 *   Model Exchange: forward Euler at the fixed step h: record at t_n;
 *                   x_{n+1} = x_n + h f(t_n, x_n, u(t_n)); fmi2SetTime(t_{n+1}); inputs at t_{n+1};
 *                   fmi2SetContinuousStates; fmi2CompletedIntegratorStep.  An event it asks for, or
 *                   a time event it announced, is handled at the first grid point at or after it.
 *
 * Inputs are interpolated linearly in a table (held before its first and after its last row).
 *
 *     importer JOBS
 *
 * JOBS is a text file of jobs, so that one process (one slow wine start-up) runs them all.
 * Every real number in it is the 16 hex digits of its IEEE 754 bits, so nothing depends on the
 * platform's strtod:
 *
 *     job NAME                      starts a job
 *     library PATH                  the shared library (a Windows path under wine)
 *     identifier ID  guid GUID      the modelIdentifier and the GUID of modelDescription.xml
 *     interface cs|me
 *     states N                      numberOfContinuousStates (Model Exchange)
 *     start BITS  step BITS  steps N  every K     t_n = start + n step, n = 0..N, recorded every K
 *     real VR BITS                  a Real set after fmi2Instantiate (a parameter), repeatable
 *     inputs PATH ROWS COLS VR...   a table of little-endian doubles, ROWS rows of time and COLS
 *                                   values, for the Real inputs VR...
 *     output r|i|b VR NAME          a recorded variable (Real, Integer, Boolean), repeatable
 *     result PATH                   the CSV written: a header of quoted names, then time and the
 *                                   outputs, %.17g
 *     end                           runs the job
 *
 * Prints "ok NAME" or "FAILED NAME: why" per job; the exit status is the number of failures.
 */

#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#if defined(_WIN32)
#include <windows.h>
typedef HMODULE Library;
#else
#include <dlfcn.h>
typedef void *Library;
#endif

#include "fmi2Functions.h"

#define MAX_TOKEN 4096
#define MAX_VARIABLES 4096

typedef void (*Symbol)(void);

typedef struct {
    char name[MAX_TOKEN], library[MAX_TOKEN], identifier[MAX_TOKEN], guid[MAX_TOKEN];
    char result[MAX_TOKEN], inputFile[MAX_TOKEN];
    int coSimulation;
    size_t nStates, steps, every;
    double start, step;
    size_t nReals;
    fmi2ValueReference realVr[MAX_VARIABLES];
    double realValue[MAX_VARIABLES];
    size_t rows, cols;
    fmi2ValueReference inputVr[MAX_VARIABLES];
    size_t nOutputs;
    char outputType[MAX_VARIABLES];
    fmi2ValueReference outputVr[MAX_VARIABLES];
    char *outputName[MAX_VARIABLES];
} Job;

typedef struct {
    fmi2InstantiateTYPE *instantiate;
    fmi2FreeInstanceTYPE *freeInstance;
    fmi2SetupExperimentTYPE *setupExperiment;
    fmi2EnterInitializationModeTYPE *enterInitializationMode;
    fmi2ExitInitializationModeTYPE *exitInitializationMode;
    fmi2TerminateTYPE *terminate;
    fmi2GetRealTYPE *getReal;
    fmi2GetIntegerTYPE *getInteger;
    fmi2GetBooleanTYPE *getBoolean;
    fmi2SetRealTYPE *setReal;
    fmi2DoStepTYPE *doStep;
    fmi2EnterEventModeTYPE *enterEventMode;
    fmi2NewDiscreteStatesTYPE *newDiscreteStates;
    fmi2EnterContinuousTimeModeTYPE *enterContinuousTimeMode;
    fmi2CompletedIntegratorStepTYPE *completedIntegratorStep;
    fmi2SetTimeTYPE *setTime;
    fmi2SetContinuousStatesTYPE *setContinuousStates;
    fmi2GetContinuousStatesTYPE *getContinuousStates;
    fmi2GetDerivativesTYPE *getDerivatives;
} Api;

static char failure[MAX_TOKEN];

static int fail(const char *fmt, ...) {
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(failure, sizeof failure, fmt, ap);
    va_end(ap);
    return 0;
}

static void logger(fmi2ComponentEnvironment env, fmi2String instance, fmi2Status status,
                   fmi2String category, fmi2String message, ...) {
    va_list ap;
    (void)env;
    fprintf(stderr, "[%s] %s (status %d): ", category ? category : "", instance ? instance : "", (int)status);
    va_start(ap, message);
    vfprintf(stderr, message, ap);
    va_end(ap);
    fputc('\n', stderr);
}

static Library openLibrary(const char *path) {
#if defined(_WIN32)
    return LoadLibraryA(path);
#else
    return dlopen(path, RTLD_NOW | RTLD_LOCAL);
#endif
}

static void closeLibrary(Library library) {
#if defined(_WIN32)
    FreeLibrary(library);
#else
    dlclose(library);
#endif
}

static Symbol findSymbol(Library library, const char *name) {
    Symbol symbol = NULL;
#if defined(_WIN32)
    FARPROC address = GetProcAddress(library, name);
    memcpy(&symbol, &address, sizeof symbol);
#else
    void *address = dlsym(library, name);
    memcpy(&symbol, &address, sizeof symbol);
#endif
    return symbol;
}

#define LOAD(field, name)                                                  \
    do {                                                                   \
        Symbol s = findSymbol(library, name);                              \
        if (!s) return fail("%s: no symbol %s", job->library, name);       \
        memcpy(&api->field, &s, sizeof s);                                 \
    } while (0)

static int loadApi(Library library, const Job *job, Api *api) {
    LOAD(instantiate, "fmi2Instantiate");
    LOAD(freeInstance, "fmi2FreeInstance");
    LOAD(setupExperiment, "fmi2SetupExperiment");
    LOAD(enterInitializationMode, "fmi2EnterInitializationMode");
    LOAD(exitInitializationMode, "fmi2ExitInitializationMode");
    LOAD(terminate, "fmi2Terminate");
    LOAD(getReal, "fmi2GetReal");
    LOAD(getInteger, "fmi2GetInteger");
    LOAD(getBoolean, "fmi2GetBoolean");
    LOAD(setReal, "fmi2SetReal");
    LOAD(doStep, "fmi2DoStep");
    LOAD(enterEventMode, "fmi2EnterEventMode");
    LOAD(newDiscreteStates, "fmi2NewDiscreteStates");
    LOAD(enterContinuousTimeMode, "fmi2EnterContinuousTimeMode");
    LOAD(completedIntegratorStep, "fmi2CompletedIntegratorStep");
    LOAD(setTime, "fmi2SetTime");
    LOAD(setContinuousStates, "fmi2SetContinuousStates");
    LOAD(getContinuousStates, "fmi2GetContinuousStates");
    LOAD(getDerivatives, "fmi2GetDerivatives");
    return 1;
}

/* ---- the job file ---- */

static int token(FILE *f, char *buf) {
    return fscanf(f, "%4095s", buf) == 1;
}

static int bits(const char *text, double *value) {
    uint64_t u = 0;
    size_t k;
    if (strlen(text) != 16) return 0;
    for (k = 0; k < 16; k++) {
        char c = text[k];
        int d = c >= '0' && c <= '9' ? c - '0' : c >= 'a' && c <= 'f' ? c - 'a' + 10 : -1;
        if (d < 0) return 0;
        u = (u << 4) | (uint64_t)d;
    }
    memcpy(value, &u, sizeof u);
    return 1;
}

static int number(FILE *f, size_t *value) {
    char buf[MAX_TOKEN];
    char *end;
    unsigned long v;
    if (!token(f, buf)) return 0;
    v = strtoul(buf, &end, 10);
    if (*end) return 0;
    *value = (size_t)v;
    return 1;
}

static int real(FILE *f, double *value) {
    char buf[MAX_TOKEN];
    return token(f, buf) && bits(buf, value);
}

static void freeJob(Job *job) {
    size_t k;
    for (k = 0; k < job->nOutputs; k++) free(job->outputName[k]);
    job->nOutputs = 0;
}

/* Reads one job up to its "end"; 0 at the end of the file or on a malformed line (failure set). */
static int readJob(FILE *f, Job *job) {
    char key[MAX_TOKEN];
    size_t v;
    memset(job, 0, sizeof *job);
    job->every = 1;
    failure[0] = 0;
    if (!token(f, key)) return 0;
    if (strcmp(key, "job") || !token(f, job->name)) return fail("expected 'job NAME', got %s", key);
    while (token(f, key)) {
        if (!strcmp(key, "end")) return 1;
        if (!strcmp(key, "library")) { if (!token(f, job->library)) break; }
        else if (!strcmp(key, "identifier")) { if (!token(f, job->identifier)) break; }
        else if (!strcmp(key, "guid")) { if (!token(f, job->guid)) break; }
        else if (!strcmp(key, "result")) { if (!token(f, job->result)) break; }
        else if (!strcmp(key, "interface")) {
            char mode[MAX_TOKEN];
            if (!token(f, mode) || (strcmp(mode, "cs") && strcmp(mode, "me"))) break;
            job->coSimulation = !strcmp(mode, "cs");
        }
        else if (!strcmp(key, "states")) { if (!number(f, &job->nStates)) break; }
        else if (!strcmp(key, "steps")) { if (!number(f, &job->steps)) break; }
        else if (!strcmp(key, "every")) { if (!number(f, &job->every) || job->every == 0) break; }
        else if (!strcmp(key, "start")) { if (!real(f, &job->start)) break; }
        else if (!strcmp(key, "step")) { if (!real(f, &job->step)) break; }
        else if (!strcmp(key, "real")) {
            if (job->nReals == MAX_VARIABLES || !number(f, &v) || !real(f, &job->realValue[job->nReals])) break;
            job->realVr[job->nReals++] = (fmi2ValueReference)v;
        }
        else if (!strcmp(key, "inputs")) {
            size_t k;
            if (!token(f, job->inputFile) || !number(f, &job->rows) || !number(f, &job->cols)
                || job->cols > MAX_VARIABLES) break;
            for (k = 0; k < job->cols; k++) {
                if (!number(f, &v)) return fail("%s: inputs: expected %zu value references", job->name, job->cols);
                job->inputVr[k] = (fmi2ValueReference)v;
            }
        }
        else if (!strcmp(key, "output")) {
            char type[MAX_TOKEN], name[MAX_TOKEN];
            if (job->nOutputs == MAX_VARIABLES || !token(f, type) || !number(f, &v) || !token(f, name)
                || strlen(type) != 1 || !strchr("rib", type[0])) break;
            job->outputType[job->nOutputs] = type[0];
            job->outputVr[job->nOutputs] = (fmi2ValueReference)v;
            job->outputName[job->nOutputs] = malloc(strlen(name) + 1);
            if (!job->outputName[job->nOutputs]) return fail("out of memory");
            strcpy(job->outputName[job->nOutputs++], name);
        }
        else return fail("%s: unknown key %s", job->name, key);
    }
    return fail("%s: malformed or unfinished at '%s'", job->name, key);
}

/* ---- the simulation ---- */

static double *readTable(const Job *job) {
    size_t n = job->rows * (job->cols + 1);
    double *table;
    FILE *f = fopen(job->inputFile, "rb");
    if (!f) { fail("%s: cannot open %s", job->name, job->inputFile); return NULL; }
    table = malloc((n ? n : 1) * sizeof *table);
    if (table && fread(table, sizeof *table, n, f) != n) {
        free(table);
        table = NULL;
        fail("%s: %s holds fewer than %zu doubles", job->name, job->inputFile, n);
    }
    fclose(f);
    return table;
}

/* The inputs at t, interpolated linearly between the rows around t. */
static int setInputs(const Api *api, fmi2Component c, const Job *job, const double *table, double t,
                     double *u) {
    size_t width = job->cols + 1, k = 0, j;
    if (job->cols == 0) return 1;
    while (k + 1 < job->rows && table[(k + 1) * width] <= t) k++;
    for (j = 0; j < job->cols; j++) {
        const double *row = table + k * width;
        if (t <= row[0] || k + 1 == job->rows) {
            u[j] = row[1 + j];
        } else {
            const double *next = row + width;
            u[j] = row[1 + j] + (next[1 + j] - row[1 + j]) * ((t - row[0]) / (next[0] - row[0]));
        }
    }
    if (api->setReal(c, job->inputVr, job->cols, u) > fmi2Warning) return fail("%s: fmi2SetReal(inputs) at t = %.17g", job->name, t);
    return 1;
}

static int record(const Api *api, fmi2Component c, const Job *job, FILE *out, double t) {
    size_t k;
    fprintf(out, "%.17g", t);
    for (k = 0; k < job->nOutputs; k++) {
        fmi2Status s;
        if (job->outputType[k] == 'r') {
            fmi2Real v;
            s = api->getReal(c, &job->outputVr[k], 1, &v);
            fprintf(out, ",%.17g", v);
        } else if (job->outputType[k] == 'i') {
            fmi2Integer v;
            s = api->getInteger(c, &job->outputVr[k], 1, &v);
            fprintf(out, ",%d", (int)v);
        } else {
            fmi2Boolean v;
            s = api->getBoolean(c, &job->outputVr[k], 1, &v);
            fprintf(out, ",%d", v ? 1 : 0);
        }
        if (s > fmi2Warning) return fail("%s: getting %s at t = %.17g", job->name, job->outputName[k], t);
    }
    fputc('\n', out);
    return 1;
}

/* The event iteration of ME: new discrete states until none are needed, then back to continuous
 * time with the states the event left (a reinit() changes them). */
static int eventIteration(const Api *api, fmi2Component c, const Job *job, double t, double *x, double *nextEvent) {
    fmi2EventInfo info;
    memset(&info, 0, sizeof info);
    info.newDiscreteStatesNeeded = fmi2True;
    while (info.newDiscreteStatesNeeded) {
        if (api->newDiscreteStates(c, &info) > fmi2Warning) return fail("%s: fmi2NewDiscreteStates at t = %.17g", job->name, t);
        if (info.terminateSimulation) return fail("%s: the FMU asks to terminate at t = %.17g", job->name, t);
    }
    *nextEvent = info.nextEventTimeDefined ? info.nextEventTime : HUGE_VAL;
    if (api->enterContinuousTimeMode(c) > fmi2Warning) return fail("%s: fmi2EnterContinuousTimeMode at t = %.17g", job->name, t);
    if (api->getContinuousStates(c, x, job->nStates) > fmi2Warning) return fail("%s: fmi2GetContinuousStates at t = %.17g", job->name, t);
    return 1;
}

static int simulate(const Api *api, fmi2Component c, const Job *job, const double *table, FILE *out) {
    double *u = malloc((job->cols + 1) * sizeof *u);
    double *x = malloc((job->nStates + 1) * sizeof *x), *dx = malloc((job->nStates + 1) * sizeof *dx);
    size_t n, i;
    int ok = 0;
    double nextEvent = HUGE_VAL;   /* the next time event the FMU announced */
    if (!u || !x || !dx) { fail("out of memory"); goto done; }
    if (api->setupExperiment(c, fmi2False, 0.0, job->start, fmi2False, 0.0) > fmi2Warning) {
        fail("%s: fmi2SetupExperiment", job->name); goto done;
    }
    if (job->nReals && api->setReal(c, job->realVr, job->nReals, job->realValue) > fmi2Warning) {
        fail("%s: fmi2SetReal(parameters)", job->name); goto done;
    }
    if (api->enterInitializationMode(c) > fmi2Warning) { fail("%s: fmi2EnterInitializationMode", job->name); goto done; }
    if (!setInputs(api, c, job, table, job->start, u)) goto done;
    if (api->exitInitializationMode(c) > fmi2Warning) { fail("%s: fmi2ExitInitializationMode", job->name); goto done; }
    if (!job->coSimulation) {
        if (!eventIteration(api, c, job, job->start, x, &nextEvent)) goto done;
    }
    for (n = 0;; n++) {
        double t = job->start + (double)n * job->step, next = job->start + (double)(n + 1) * job->step;
        if (job->coSimulation && !setInputs(api, c, job, table, t, u)) goto done;
        if (n % job->every == 0 && !record(api, c, job, out, t)) goto done;
        if (n == job->steps) break;
        if (job->coSimulation) {
            if (api->doStep(c, t, job->step, fmi2True) > fmi2Warning) {
                fail("%s: fmi2DoStep(%.17g, %.17g)", job->name, t, job->step); goto done;
            }
        } else {
            fmi2Boolean enterEventMode = fmi2False, terminate = fmi2False;
            if (api->getDerivatives(c, dx, job->nStates) > fmi2Warning) {
                fail("%s: fmi2GetDerivatives at t = %.17g", job->name, t); goto done;
            }
            for (i = 0; i < job->nStates; i++) x[i] += job->step * dx[i];
            if (api->setTime(c, next) > fmi2Warning) { fail("%s: fmi2SetTime(%.17g)", job->name, next); goto done; }
            if (!setInputs(api, c, job, table, next, u)) goto done;
            if (api->setContinuousStates(c, x, job->nStates) > fmi2Warning) {
                fail("%s: fmi2SetContinuousStates at t = %.17g", job->name, next); goto done;
            }
            if (api->completedIntegratorStep(c, fmi2True, &enterEventMode, &terminate) > fmi2Warning) {
                fail("%s: fmi2CompletedIntegratorStep at t = %.17g", job->name, next); goto done;
            }
            if (terminate) { fail("%s: the FMU asks to terminate at t = %.17g", job->name, next); goto done; }
            /* a time event is taken at the first grid point at or after it: the same on every platform */
            if (enterEventMode || next >= nextEvent) {
                if (api->enterEventMode(c) > fmi2Warning) { fail("%s: fmi2EnterEventMode at t = %.17g", job->name, next); goto done; }
                if (!eventIteration(api, c, job, next, x, &nextEvent)) goto done;
            }
        }
    }
    ok = api->terminate(c) <= fmi2Warning || fail("%s: fmi2Terminate", job->name);
done:
    free(u);
    free(x);
    free(dx);
    return ok;
}

static int runJob(const Job *job) {
    fmi2CallbackFunctions callbacks = {logger, calloc, free, NULL, NULL};
    Api api;
    Library library;
    fmi2Component c;
    double *table = NULL;
    FILE *out;
    size_t k;
    int ok;
    if (job->cols && !(table = readTable(job))) return 0;
    library = openLibrary(job->library);
    if (!library) { free(table); return fail("%s: cannot load %s", job->name, job->library); }
    if (!loadApi(library, job, &api)) { closeLibrary(library); free(table); return 0; }
    c = api.instantiate(job->name, job->coSimulation ? fmi2CoSimulation : fmi2ModelExchange, job->guid,
                        "file:///", &callbacks, fmi2False, fmi2False);
    if (!c) { closeLibrary(library); free(table); return fail("%s: fmi2Instantiate returned NULL", job->name); }
    out = fopen(job->result, "w");
    if (!out) {
        ok = fail("%s: cannot write %s", job->name, job->result);
    } else {
        fprintf(out, "\"time\"");   /* quoted: names such as K[1,2] hold commas */
        for (k = 0; k < job->nOutputs; k++) fprintf(out, ",\"%s\"", job->outputName[k]);
        fputc('\n', out);
        ok = simulate(&api, c, job, table, out);
        if (fclose(out) != 0) ok = ok && fail("%s: writing %s", job->name, job->result);
    }
    api.freeInstance(c);
    closeLibrary(library);
    free(table);
    return ok;
}

int main(int argc, char **argv) {
    FILE *jobs;
    Job *job;
    int failures = 0;
    if (argc != 2) {
        fprintf(stderr, "usage: %s JOBS\n", argv[0]);
        return 2;
    }
    jobs = fopen(argv[1], "r");
    if (!jobs) {
        fprintf(stderr, "cannot open %s\n", argv[1]);
        return 2;
    }
    job = malloc(sizeof *job);
    if (!job) return 2;
    for (;;) {
        if (!readJob(jobs, job)) {
            if (failure[0]) { printf("FAILED %s\n", failure); failures++; }
            freeJob(job);
            break;
        }
        if (runJob(job)) printf("ok %s\n", job->name);
        else { printf("FAILED %s\n", failure); failures++; }
        fflush(stdout);
        freeJob(job);
    }
    fclose(jobs);
    free(job);
    return failures > 125 ? 125 : failures;
}
