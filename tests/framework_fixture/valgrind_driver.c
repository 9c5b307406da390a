/* valgrind_driver.c -- loads the fixture FMU binary and exercises ME, CS,
 * misuse, FMU states and serialization, so that valgrind can check for
 * leaks and invalid accesses.  Usage: valgrind ./driver VanDerPolFixture.so
 * (compile with -DGUID="\"{...}\"").  Prints "driver ok" on success. */
#include <dlfcn.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>

#include "fmi2FunctionTypes.h"

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status,
                   fmi2String category, fmi2String message, ...) {
    char buf[4096];
    va_list ap;
    (void)env;
    va_start(ap, message);
    vsnprintf(buf, sizeof buf, message, ap);
    va_end(ap);
    if (getenv("DRIVER_VERBOSE")) printf("[%s %d %s] %s\n", name, (int)status, category, buf);
}

static void *lib;
#define F(name) ((name##TYPE *)sym(#name))
static void *sym(const char *name) {
    void *p = dlsym(lib, name);
    if (!p) { fprintf(stderr, "missing %s\n", name); exit(2); }
    return p;
}

static int failures;
#define EXPECT(cond) do { if (!(cond)) { fprintf(stderr, "%s:%d: %s\n", __FILE__, __LINE__, #cond); failures++; } } while (0)

int main(int argc, char **argv) {
    fmi2CallbackFunctions cb = { logger, calloc, free, NULL, NULL };
    fmi2CallbackFunctions nolog = { NULL, calloc, free, NULL, NULL };
    fmi2Component cs, cs2, me;
    fmi2ValueReference vrs[2] = { 0, 2 }, vmu = 4, vu = 6, vbad = 1000;
    fmi2Real x[2], dx[2], v, nan = 0.0 / 0.0;
    fmi2FMUstate st = NULL, st2 = NULL;
    fmi2EventInfo ei;
    fmi2Boolean enter, term;
    size_t size;
    fmi2Byte *blob;
    int k;

    if (argc < 2 || !(lib = dlopen(argv[1], RTLD_NOW))) { fprintf(stderr, "cannot load\n"); return 2; }

    /* Co-Simulation with misuse */
    EXPECT(F(fmi2Instantiate)("x", fmi2CoSimulation, "{bad}", "", &cb, 0, 0) == NULL);
    cs = F(fmi2Instantiate)("cs", fmi2CoSimulation, GUID, "", &cb, 0, 1);
    EXPECT(cs != NULL);
    EXPECT(F(fmi2DoStep)(cs, 0, 0.1, 1) == fmi2Error);
    EXPECT(F(fmi2GetReal)(cs, vrs, 2, x) == fmi2Error);
    v = -1;
    EXPECT(F(fmi2SetReal)(cs, &vmu, 1, &v) == fmi2Error);
    EXPECT(F(fmi2SetReal)(cs, &vu, 1, &nan) == fmi2Error);
    EXPECT(F(fmi2SetReal)(cs, &vbad, 1, &v) == fmi2Error);
    EXPECT(F(fmi2SetReal)(cs, NULL, 1, NULL) == fmi2Error);
    EXPECT(F(fmi2SetupExperiment)(cs, 0, 0, 0.0, 1, 10.0) == fmi2OK);
    EXPECT(F(fmi2EnterInitializationMode)(cs) == fmi2OK);
    EXPECT(F(fmi2ExitInitializationMode)(cs) == fmi2OK);
    for (k = 0; k < 20; k++) EXPECT(F(fmi2DoStep)(cs, k * 0.1, 0.1, 1) == fmi2OK);
    EXPECT(F(fmi2DoStep)(cs, 0.0, 0.1, 1) == fmi2Error);
    EXPECT(F(fmi2GetFMUstate)(cs, &st) == fmi2OK);
    EXPECT(F(fmi2SerializedFMUstateSize)(cs, st, &size) == fmi2OK);
    blob = malloc(size);
    EXPECT(F(fmi2SerializeFMUstate)(cs, st, blob, size) == fmi2OK);
    EXPECT(F(fmi2DeSerializeFMUstate)(cs, blob, size - 1, &st2) == fmi2Error);
    EXPECT(F(fmi2DeSerializeFMUstate)(cs, blob, size, &st2) == fmi2OK);
    EXPECT(F(fmi2DeSerializeFMUstate)(cs, blob, size, &st2) == fmi2OK);   /* re-use */
    EXPECT(F(fmi2SetFMUstate)(cs, st2) == fmi2OK);
    EXPECT(F(fmi2GetFMUstate)(cs, &st) == fmi2OK);                       /* re-use */
    v = 1e300;
    EXPECT(F(fmi2SetReal)(cs, &vu, 1, &v) == fmi2OK);
    EXPECT(F(fmi2DoStep)(cs, 2.0, 5.0, 1) == fmi2Error);                 /* non-finite */
    EXPECT(F(fmi2GetReal)(cs, vrs, 2, x) == fmi2OK);
    EXPECT(F(fmi2SetFMUstate)(cs, st) == fmi2OK);                        /* recover */
    EXPECT(F(fmi2DoStep)(cs, 2.0, 0.1, 1) == fmi2OK);
    EXPECT(F(fmi2GetRealStatus)(cs, fmi2LastSuccessfulTime, &v) == fmi2OK);
    EXPECT(F(fmi2CancelStep)(cs) == fmi2Error);
    EXPECT(F(fmi2FreeFMUstate)(cs, &st) == fmi2OK);
    EXPECT(F(fmi2FreeFMUstate)(cs, &st2) == fmi2OK);
    EXPECT(F(fmi2SetDebugLogging)(cs, 1, 0, NULL) == fmi2OK);
    EXPECT(F(fmi2DoStep)(cs, 2.1, 0.1, 1) == fmi2OK);
    EXPECT(F(fmi2Terminate)(cs) == fmi2OK);
    EXPECT(F(fmi2Reset)(cs) == fmi2OK);

    /* a second instance without a logger, then both freed */
    cs2 = F(fmi2Instantiate)("cs2", fmi2CoSimulation, GUID, "", &nolog, 0, 1);
    EXPECT(cs2 != NULL);
    EXPECT(F(fmi2DoStep)(cs2, 0, 0.1, 1) == fmi2Error);
    EXPECT(F(fmi2SetFMUstate)(cs2, blob) == fmi2Error);   /* not an in-memory state */
    blob[size - 1] ^= 1;                                   /* a corrupted payload is refused */
    EXPECT(F(fmi2DeSerializeFMUstate)(cs, blob, size, &st2) == fmi2Error);
    EXPECT(F(fmi2GetFMUstate)(cs2, &st) == fmi2OK);       /* left to the instance to free */
    F(fmi2FreeInstance)(cs2);
    F(fmi2FreeInstance)(cs);
    F(fmi2FreeInstance)(cs);                               /* a second free is a no-op */
    F(fmi2FreeInstance)(cs2);
    st = st2 = NULL;                                       /* freed with their instances */
    free(blob);

    /* Model Exchange: a hand-rolled explicit Euler loop */
    me = F(fmi2Instantiate)("me", fmi2ModelExchange, GUID, "", &cb, 0, 0);
    EXPECT(me != NULL);
    EXPECT(F(fmi2SetupExperiment)(me, 0, 0, 0.0, 0, 0.0) == fmi2OK);
    EXPECT(F(fmi2EnterInitializationMode)(me) == fmi2OK);
    EXPECT(F(fmi2GetContinuousStates)(me, x, 2) == fmi2OK);
    EXPECT(F(fmi2ExitInitializationMode)(me) == fmi2OK);
    EXPECT(F(fmi2NewDiscreteStates)(me, &ei) == fmi2OK);
    EXPECT(F(fmi2EnterContinuousTimeMode)(me) == fmi2OK);
    EXPECT(F(fmi2GetContinuousStates)(me, x, 3) == fmi2Error);
    EXPECT(F(fmi2GetEventIndicators)(me, NULL, 0) == fmi2OK);
    for (k = 1; k <= 100; k++) {
        EXPECT(F(fmi2GetDerivatives)(me, dx, 2) == fmi2OK);
        x[0] += 0.01 * dx[0];
        x[1] += 0.01 * dx[1];
        EXPECT(F(fmi2SetTime)(me, k * 0.01) == fmi2OK);
        EXPECT(F(fmi2SetContinuousStates)(me, x, 2) == fmi2OK);
        EXPECT(F(fmi2CompletedIntegratorStep)(me, 1, &enter, &term) == fmi2OK);
    }
    EXPECT(F(fmi2DoStep)(me, 1.0, 0.1, 1) == fmi2Error);
    EXPECT(F(fmi2GetFMUstate)(me, &st) == fmi2OK);
    EXPECT(F(fmi2SetFMUstate)(me, st) == fmi2OK);
    EXPECT(F(fmi2FreeFMUstate)(me, &st) == fmi2OK);
    EXPECT(F(fmi2EnterEventMode)(me) == fmi2OK);
    EXPECT(F(fmi2Terminate)(me) == fmi2OK);
    F(fmi2FreeInstance)(me);

    dlclose(lib);
    if (failures) { fprintf(stderr, "%d failures\n", failures); return 1; }
    printf("driver ok\n");
    return 0;
}
