/* stepper.c -- the compiled stepping core of the pyharness master.
 *
 * Runs n macro steps of a prepared plan without returning to Python: per step
 * and component, gather the inputs from the signal bus, one fmi2Set<Type> per
 * type in use, one fmi2DoStep, one fmi2Get<Type> per type, scatter the outputs
 * into the bus and check them for NaN/Inf; record a row every k steps.
 *
 * It does exactly the arithmetic of the Python engine (algorithm.py), in the same
 * order, so both produce the same bits: build with -ffp-contract=off so that
 * v * factor + offset is not fused into one rounding.
 *
 * Component and Plan are filled in by Python (pyharness/core/layout.py, ctypes):
 * hexlow_layout exports their layout, which Python compares with its own on
 * every load.  A field changed here must change there, or the core is refused.
 */
#include <math.h>
#include <stddef.h>
#include <time.h>

typedef int (*SetRealFn)(void *, const unsigned *, size_t, const double *);
typedef int (*GetRealFn)(void *, const unsigned *, size_t, double *);
typedef int (*SetIntFn)(void *, const unsigned *, size_t, const int *);
typedef int (*GetIntFn)(void *, const unsigned *, size_t, int *);
typedef int (*DoStepFn)(void *, double, double, int);

enum { REAL = 0, INTEGER = 1, BOOLEAN = 2, N_TYPES = 3 };

typedef struct {
    void *instance;
    SetRealFn setReal;
    GetRealFn getReal;
    SetIntFn setInt[N_TYPES];   /* [INTEGER], [BOOLEAN]; [REAL] unused */
    GetIntFn getInt[N_TYPES];
    DoStepFn doStep;
    long nIn[N_TYPES];
    const unsigned *inVR[N_TYPES];
    const long *inSource[N_TYPES];   /* bus indices */
    const double *inFactor;          /* Real inputs only; NULL: no conversion */
    const double *inOffset;
    long nOut[N_TYPES];
    const unsigned *outVR[N_TYPES];
    const long *outSlot[N_TYPES];
    double *realIn;                  /* work buffers, one per direction */
    int *intIn[N_TYPES];
    double *realOut;
    int *intOut[N_TYPES];
    const int *outStop;              /* per Real output: a non-finite value stops the run (1) or
                                      * is noted in Plan.firstNonfinite (0); NULL: all stop */
    double seconds;                  /* out: time inside this component's fmi2DoStep */
} Component;

typedef struct {
    long nComponents;
    Component *components;           /* in stepping order */
    double *bus;
    double *previous;                /* Jacobi: the bus at t_n */
    long nBus;
    int jacobi;
    double startTime;
    double step;
    long firstStep;                  /* this call steps n = firstStep .. lastStep-1 */
    long lastStep;
    long recordEvery;
    long nRecord;
    const long *recordSlots;
    double *recordTime;
    double *recordValues;            /* rows x nRecord */
    long recordRows;                 /* in/out */
    /* out */
    long failedStep;
    long failedComponent;
    int failedStatus;
    int failedCall;                  /* 0 fmi2Set*, 1 fmi2DoStep, 2 fmi2Get* */
    long failedSlot;
    double fmuSeconds;
    long *firstNonfinite;            /* in/out, per bus slot: the first step n whose end found it
                                      * not finite, where that does not stop the run; -1: none */
    long nInputs;                    /* an input file's values: nInputs bus slots, set from */
    const long *inputSlots;          /* inputTable's row n - firstStep at the start of step n */
    const double *inputTable;
    /* out, live: {the step, the component being stepped, the rows recorded}, read while the
     * core runs (the watchdog of a hung run) or after its process died (an isolated run) */
    volatile long *where;
} Plan;

/* Each structure's fields (name, offset, size) and size, for the check against layout.py. */
typedef struct {
    const char *name;
    long offset;
    long size;
} Field;

#define FIELD(type, member) {#member, (long)offsetof(type, member), (long)sizeof(((type *)0)->member)}

static const Field COMPONENT_FIELDS[] = {
    FIELD(Component, instance), FIELD(Component, setReal), FIELD(Component, getReal),
    FIELD(Component, setInt), FIELD(Component, getInt), FIELD(Component, doStep),
    FIELD(Component, nIn), FIELD(Component, inVR), FIELD(Component, inSource),
    FIELD(Component, inFactor), FIELD(Component, inOffset), FIELD(Component, nOut),
    FIELD(Component, outVR), FIELD(Component, outSlot), FIELD(Component, realIn),
    FIELD(Component, intIn), FIELD(Component, realOut), FIELD(Component, intOut),
    FIELD(Component, outStop), FIELD(Component, seconds)};

static const Field PLAN_FIELDS[] = {
    FIELD(Plan, nComponents), FIELD(Plan, components), FIELD(Plan, bus), FIELD(Plan, previous),
    FIELD(Plan, nBus), FIELD(Plan, jacobi), FIELD(Plan, startTime), FIELD(Plan, step),
    FIELD(Plan, firstStep), FIELD(Plan, lastStep), FIELD(Plan, recordEvery), FIELD(Plan, nRecord),
    FIELD(Plan, recordSlots), FIELD(Plan, recordTime), FIELD(Plan, recordValues),
    FIELD(Plan, recordRows), FIELD(Plan, failedStep), FIELD(Plan, failedComponent),
    FIELD(Plan, failedStatus), FIELD(Plan, failedCall), FIELD(Plan, failedSlot),
    FIELD(Plan, fmuSeconds), FIELD(Plan, firstNonfinite), FIELD(Plan, nInputs), FIELD(Plan, inputSlots),
    FIELD(Plan, inputTable), FIELD(Plan, where)};

/* which: 0 Component, 1 Plan; sets *fields and *size, returns the number of fields (-1: no such) */
long hexlow_layout(int which, const Field **fields, long *size) {
    switch (which) {
    case 0:
        *fields = COMPONENT_FIELDS;
        *size = (long)sizeof(Component);
        return (long)(sizeof COMPONENT_FIELDS / sizeof COMPONENT_FIELDS[0]);
    case 1:
        *fields = PLAN_FIELDS;
        *size = (long)sizeof(Plan);
        return (long)(sizeof PLAN_FIELDS / sizeof PLAN_FIELDS[0]);
    default:
        return -1;
    }
}

static double now(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* 0: ok; 1: an FMI call failed (failedStatus); 2: a non-finite output that stops the run (failedSlot) */
int hexlow_run(Plan *p) {
    long n, c, k, t;
    for (n = p->firstStep; n < p->lastStep; n++) {
        const double time = p->startTime + (double)n * p->step;
        const double *source = p->bus;
        for (k = 0; k < p->nInputs; k++)
            p->bus[p->inputSlots[k]] = p->inputTable[(n - p->firstStep) * p->nInputs + k];
        if (p->jacobi) {
            for (k = 0; k < p->nBus; k++) p->previous[k] = p->bus[k];
            source = p->previous;
        }
        for (c = 0; c < p->nComponents; c++) {
            Component *m = &p->components[c];
            int status, call = 0;
            double began, elapsed;
            for (k = 0; k < m->nIn[REAL]; k++) {
                double v = source[m->inSource[REAL][k]];
                if (m->inFactor) {
                    v = v * m->inFactor[k];
                    v = v + m->inOffset[k];
                }
                m->realIn[k] = v;
            }
            for (t = INTEGER; t < N_TYPES; t++)
                for (k = 0; k < m->nIn[t]; k++) m->intIn[t][k] = (int)source[m->inSource[t][k]];
            if (m->nIn[REAL] > 0) {
                status = m->setReal(m->instance, m->inVR[REAL], (size_t)m->nIn[REAL], m->realIn);
                if (status > 1) goto failed;
            }
            for (t = INTEGER; t < N_TYPES; t++) {
                if (m->nIn[t] > 0) {
                    status = m->setInt[t](m->instance, m->inVR[t], (size_t)m->nIn[t], m->intIn[t]);
                    if (status > 1) goto failed;
                }
            }
            call = 1;
            p->where[0] = n;
            p->where[1] = c;
            began = now();
            status = m->doStep(m->instance, time, p->step, 1);
            elapsed = now() - began;
            m->seconds += elapsed;
            p->fmuSeconds += elapsed;
            if (status > 1) goto failed;
            call = 2;
            if (m->nOut[REAL] > 0) {
                status = m->getReal(m->instance, m->outVR[REAL], (size_t)m->nOut[REAL], m->realOut);
                if (status > 1) goto failed;
            }
            for (t = INTEGER; t < N_TYPES; t++) {
                if (m->nOut[t] > 0) {
                    status = m->getInt[t](m->instance, m->outVR[t], (size_t)m->nOut[t], m->intOut[t]);
                    if (status > 1) goto failed;
                }
            }
            for (k = 0; k < m->nOut[REAL]; k++) p->bus[m->outSlot[REAL][k]] = m->realOut[k];
            for (t = INTEGER; t < N_TYPES; t++)
                for (k = 0; k < m->nOut[t]; k++) p->bus[m->outSlot[t][k]] = (double)m->intOut[t][k];
            for (k = 0; k < m->nOut[REAL]; k++) {
                if (!isfinite(m->realOut[k])) {
                    const long slot = m->outSlot[REAL][k];
                    if (m->outStop == NULL || m->outStop[k]) {
                        p->failedStep = n;
                        p->failedComponent = c;
                        p->failedSlot = slot;
                        return 2;
                    }
                    if (p->firstNonfinite[slot] < 0) p->firstNonfinite[slot] = n;
                }
            }
            continue;
        failed:
            p->failedStep = n;
            p->failedComponent = c;
            p->failedStatus = status;
            p->failedCall = call;
            return 1;
        }
        if ((n + 1) % p->recordEvery == 0) {
            double *row = p->recordValues + p->recordRows * p->nRecord;
            p->recordTime[p->recordRows] = p->startTime + (double)(n + 1) * p->step;
            for (k = 0; k < p->nRecord; k++) row[k] = p->bus[p->recordSlots[k]];
            p->recordRows++;
            p->where[2] = p->recordRows;
        }
    }
    return 0;
}
