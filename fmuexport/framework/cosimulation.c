/* cosimulation.c -- HexLow instance services: lifecycle, logging, evaluation
 * with result checks, FMU states, and the fixed-step RK4 Co-Simulation solver.
 *
 * No mutable static data anywhere: two instances in one process share nothing.
 * All memory comes from the environment's allocateMemory/freeMemory. */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "cosimulation.h"

const char *const hexlowLogCategoryNames[N_LOG_CATEGORIES] = {
    "logEvents", "logStatusWarning", "logStatusError", "logAll"
};

/* ------------------------------------------------------------------------- */
/* Names for messages                                                         */
/* ------------------------------------------------------------------------- */

const char *hexlowStateName(ModelState state) {
    switch (state) {
    case StartAndEnd:        return "StartAndEnd";
    case Instantiated:       return "Instantiated";
    case InitializationMode: return "InitializationMode";
    case EventMode:          return "EventMode";
    case ContinuousTimeMode: return "ContinuousTimeMode";
    case StepComplete:       return "StepComplete";
    case StepInProgress:     return "StepInProgress";
    case StepFailed:         return "StepFailed";
    case StepCanceled:       return "StepCanceled";
    case Terminated:         return "Terminated";
    case Error:              return "Error";
    case Fatal:              return "Fatal";
    }
    return "?";
}

const char *hexlowCausalityName(Causality c) {
    switch (c) {
    case CausalityParameter:           return "parameter";
    case CausalityCalculatedParameter: return "calculatedParameter";
    case CausalityInput:               return "input";
    case CausalityOutput:              return "output";
    case CausalityLocal:               return "local";
    case CausalityIndependent:         return "independent";
    }
    return "?";
}

const char *hexlowVariabilityName(Variability v) {
    switch (v) {
    case VariabilityConstant:   return "constant";
    case VariabilityFixed:      return "fixed";
    case VariabilityTunable:    return "tunable";
    case VariabilityDiscrete:   return "discrete";
    case VariabilityContinuous: return "continuous";
    }
    return "?";
}

/* ------------------------------------------------------------------------- */
/* Logging                                                                    */
/* ------------------------------------------------------------------------- */

static void vlogWith(const fmi2CallbackFunctions *cb, const char *instanceName,
                     fmi2Status status, const char *category, const char *fmt, va_list ap) {
    char buf[2048];
    if (!cb || !cb->logger) return;
    vsnprintf(buf, sizeof buf, fmt, ap);
    /* Pass the text as an argument, never as the format: variable names
     * may contain '%'. */
    cb->logger(cb->componentEnvironment, instanceName ? instanceName : "?", status,
               category, "%s", buf);
}

void hexlowLog(const ModelInstance *inst, fmi2Status status, LogCategory category,
               const char *fmt, ...) {
    va_list ap;
    if (!inst) return;
    if (!inst->logOn[category] && !inst->logOn[LogAll]) return;
    va_start(ap, fmt);
    vlogWith(&inst->cb, inst->instanceName, status, hexlowLogCategoryNames[category], fmt, ap);
    va_end(ap);
}

/* Logging before an instance exists (fmi2Instantiate failures). */
static void logInstantiate(const fmi2CallbackFunctions *cb, const char *instanceName,
                           const char *fmt, ...) {
    va_list ap;
    va_start(ap, fmt);
    vlogWith(cb, instanceName, fmi2Error, hexlowLogCategoryNames[LogStatusError], fmt, ap);
    va_end(ap);
}

fmi2Status hexlowSetDebugLogging(ModelInstance *inst, fmi2Boolean loggingOn,
                                 size_t nCategories, const fmi2String categories[]) {
    size_t i, j;
    bool on = loggingOn != fmi2False;

    if (nCategories == 0) {             /* all categories */
        for (j = 0; j < N_LOG_CATEGORIES; j++) inst->logOn[j] = on;
        return fmi2OK;
    }
    if (!categories) {
        logError(inst, "fmi2SetDebugLogging: categories[] is NULL but nCategories = %zu",
                 nCategories);
        return fmi2Error;
    }
    /* Validate every name before changing anything. */
    for (i = 0; i < nCategories; i++) {
        bool known = false;
        for (j = 0; j < N_LOG_CATEGORIES && categories[i]; j++)
            if (strcmp(categories[i], hexlowLogCategoryNames[j]) == 0) known = true;
        if (!known) {
            logError(inst, "fmi2SetDebugLogging: unknown log category \"%s\" (known: logEvents, "
                     "logStatusWarning, logStatusError, logAll)",
                     categories[i] ? categories[i] : "(NULL)");
            return fmi2Error;
        }
    }
    for (i = 0; i < nCategories; i++)
        for (j = 0; j < N_LOG_CATEGORIES; j++)
            if (strcmp(categories[i], hexlowLogCategoryNames[j]) == 0) inst->logOn[j] = on;
    return fmi2OK;
}

/* ------------------------------------------------------------------------- */
/* Instance lifecycle                                                         */
/* ------------------------------------------------------------------------- */

void hexlowResetInstance(ModelInstance *inst) {
    InstanceData *s = &inst->s;
    memset(&s->d, 0, sizeof s->d);
    modelSetStartValues(&s->d);
    s->d.time = 0.0;
    s->state = Instantiated;
    s->isDirtyValues = true;
    s->startTime = 0.0;
    s->stopTimeDefined = false;
    s->stopTime = 0.0;
    s->toleranceDefined = false;
    s->tolerance = 0.0;
    s->nSteps = 0;
    s->lastSuccessfulTime = 0.0;
}

ModelInstance *hexlowCreateInstance(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                                    const fmi2CallbackFunctions *functions, fmi2Boolean loggingOn) {
    ModelInstance *inst;
    size_t len, j;

    if (!functions || !functions->allocateMemory || !functions->freeMemory) {
        logInstantiate(functions, instanceName,
                       "fmi2Instantiate: allocateMemory and freeMemory callbacks are required");
        return NULL;
    }
    if (!instanceName || !instanceName[0]) {
        logInstantiate(functions, instanceName, "fmi2Instantiate: instanceName must be non-empty");
        return NULL;
    }
    if (!fmuGUID || strcmp(fmuGUID, INSTANTIATION_TOKEN) != 0) {
        logInstantiate(functions, instanceName,
                       "fmi2Instantiate: wrong GUID \"%s\", this FMU has \"%s\"",
                       fmuGUID ? fmuGUID : "(NULL)", INSTANTIATION_TOKEN);
        return NULL;
    }
    if (fmuType != fmi2ModelExchange && fmuType != fmi2CoSimulation) {
        logInstantiate(functions, instanceName,
                       "fmi2Instantiate: unknown fmuType %d (expected fmi2ModelExchange = %d "
                       "or fmi2CoSimulation = %d)", (int)fmuType, (int)fmi2ModelExchange,
                       (int)fmi2CoSimulation);
        return NULL;
    }

    inst = (ModelInstance *)functions->allocateMemory(1, sizeof *inst);
    if (!inst) {
        logInstantiate(functions, instanceName, "fmi2Instantiate: out of memory");
        return NULL;
    }
    /* allocateMemory is calloc-like, but do not rely on the environment for
     * that: padding bytes end up in serialized FMU states. */
    memset(inst, 0, sizeof *inst);
    len = strlen(instanceName);
    inst->instanceName = (char *)functions->allocateMemory(len + 1, 1);
    if (!inst->instanceName) {
        functions->freeMemory(inst);
        logInstantiate(functions, instanceName, "fmi2Instantiate: out of memory");
        return NULL;
    }
    memcpy(inst->instanceName, instanceName, len + 1);
    inst->cb = *functions;
    inst->type = fmuType;

    /* loggingOn enables every category; without it errors and warnings are
     * still reported (they are not debug output), events and chatter not. */
    for (j = 0; j < N_LOG_CATEGORIES; j++) inst->logOn[j] = loggingOn != fmi2False;
    inst->logOn[LogStatusError] = true;
    inst->logOn[LogStatusWarning] = true;

    hexlowResetInstance(inst);
    logDebug(inst, "fmi2Instantiate: %s instance of %s",
             fmuType == fmi2ModelExchange ? "ModelExchange" : "CoSimulation", INSTANTIATION_TOKEN);
    return inst;
}

void hexlowFreeInstance(ModelInstance *inst) {
    fmi2CallbackFreeMemory freeMemory = inst->cb.freeMemory;
    freeMemory(inst->instanceName);
    freeMemory(inst);
}

/* ------------------------------------------------------------------------- */
/* Evaluation and result checks                                               */
/* ------------------------------------------------------------------------- */

fmi2Status hexlowCheckFinite(ModelInstance *inst, const char *caller) {
    const ModelData *d = &inst->s.d;
    fmi2Status status = fmi2OK;
    size_t k;

    for (k = 0; k < N_REALS; k++) {
        Causality c = modelRealInfo[k].causality;
        if ((c == CausalityOutput || c == CausalityLocal || c == CausalityCalculatedParameter)
            && !isfinite(d->r[k])) {
            logError(inst, "%s: %s = %.16g is not finite at t = %.16g",
                     caller, modelRealInfo[k].name, d->r[k], d->time);
            status = fmi2Error;
        }
    }
#if N_STATES > 0
    /* Derivatives are normally locals (checked above); check them anyway in
     * case a generator gives them another causality. */
    for (k = 0; k < N_STATES; k++) {
        fmi2ValueReference vr = modelDerivativeVR[k];
        Causality c = modelRealInfo[vr].causality;
        if (c != CausalityOutput && c != CausalityLocal && c != CausalityCalculatedParameter
            && !isfinite(d->r[vr])) {
            logError(inst, "%s: %s = %.16g is not finite at t = %.16g",
                     caller, modelRealInfo[vr].name, d->r[vr], d->time);
            status = fmi2Error;
        }
    }
#endif
    return status;
}

fmi2Status hexlowRunModelCheck(ModelInstance *inst, const char *caller) {
    const char *msg = modelCheck(&inst->s.d);
    if (msg) {
        logError(inst, "%s: model check failed at t = %.16g: %s", caller, inst->s.d.time, msg);
        return fmi2Error;
    }
    return fmi2OK;
}

fmi2Status hexlowEvaluate(ModelInstance *inst, const char *caller) {
    /* In initialization mode parameters may still change, so calculated
     * parameters and calculated start values are refreshed first.  Later
     * they must not be: that would overwrite the integrated states. */
    if (inst->s.state == InitializationMode) modelCalculateParameters(&inst->s.d);
    modelEvaluate(&inst->s.d);
    inst->s.isDirtyValues = false;
    if (hexlowCheckFinite(inst, caller) != fmi2OK || hexlowRunModelCheck(inst, caller) != fmi2OK) {
        inst->s.state = Error;
        return fmi2Error;
    }
    return fmi2OK;
}

fmi2Status hexlowEnsureEvaluated(ModelInstance *inst, const char *caller) {
    if (!inst->s.isDirtyValues || inst->s.state == Error) return fmi2OK;
    return hexlowEvaluate(inst, caller);
}

/* ------------------------------------------------------------------------- */
/* FMU states                                                                 */
/* ------------------------------------------------------------------------- */

/* 64-bit FNV-1a of the instantiation token: ties a state to this FMU build. */
static uint64_t tokenHash(void) {
    const unsigned char *p = (const unsigned char *)INSTANTIATION_TOKEN;
    uint64_t h = 14695981039346656037ULL;
    while (*p) { h ^= *p++; h *= 1099511628211ULL; }
    return h;
}

#define FMUSTATE_MAGIC     0x484C4F5753544154ULL  /* "HLOWSTAT" */
#define SERIALIZED_MAGIC   "HEXLOWS\0"
#define SERIALIZED_VERSION 2u   /* 2: a checksum of the payload in the header */

/* In-memory FMU state: a tag (so that a foreign or freed pointer is caught
 * with a message rather than silently copied), the interface type (an ME
 * state makes no sense in a CS instance) and the data. */
typedef struct FMUStateBlob {
    uint64_t magic;
    uint64_t token;
    int32_t type;
    ModelInstance *owner;       /* the instance that made it: it frees what is left in fmi2FreeInstance */
    struct FMUStateBlob *next;  /* the owner's list of its states */
    InstanceData s;
} FMUStateBlob;

/* Serialized form: a fixed header followed by the InstanceData bytes.  The
 * header is written field by field with memcpy (no alignment assumptions). */
typedef struct {
    char magic[8];
    uint32_t version;
    uint32_t headerSize;
    uint64_t token;
    uint64_t payloadSize;
    int32_t type;
    uint32_t reserved;
    uint64_t checksum;      /* FNV-1a of the payload: a corrupted state is refused */
} SerializedHeader;

static uint64_t payloadChecksum(const fmi2Byte *p, size_t n) {
    uint64_t h = 0xcbf29ce484222325ULL;
    size_t k;
    for (k = 0; k < n; k++) {
        h ^= (unsigned char)p[k];
        h *= 0x100000001b3ULL;
    }
    return h;
}

static bool knownState(ModelState s) {
    switch (s) {
    case Instantiated: case InitializationMode: case EventMode: case ContinuousTimeMode:
    case StepComplete: case StepFailed: case StepCanceled: case Terminated: case Error:
        return true;
    default:
        return false;
    }
}

static FMUStateBlob *checkedBlob(ModelInstance *inst, fmi2FMUstate FMUstate, const char *caller) {
    FMUStateBlob *blob = (FMUStateBlob *)FMUstate;
    if (!blob) {
        logError(inst, "%s: FMUstate is NULL", caller);
        return NULL;
    }
    if (blob->magic != FMUSTATE_MAGIC || blob->token != tokenHash()) {
        logError(inst, "%s: FMUstate was not created by this FMU (or was already freed)", caller);
        return NULL;
    }
    if (blob->type != (int32_t)inst->type) {
        logError(inst, "%s: FMUstate belongs to a %s instance, this is a %s instance", caller,
                 blob->type == fmi2ModelExchange ? "ModelExchange" : "CoSimulation",
                 inst->type == fmi2ModelExchange ? "ModelExchange" : "CoSimulation");
        return NULL;
    }
    return blob;
}

static FMUStateBlob *allocBlob(ModelInstance *inst, const char *caller) {
    FMUStateBlob *blob = (FMUStateBlob *)inst->cb.allocateMemory(1, sizeof *blob);
    if (!blob) {
        logError(inst, "%s: out of memory", caller);
        return NULL;
    }
    memset(blob, 0, sizeof *blob);
    blob->magic = FMUSTATE_MAGIC;
    blob->token = tokenHash();
    blob->type = (int32_t)inst->type;
    blob->owner = inst;
    blob->next = (FMUStateBlob *)inst->fmuStates;
    inst->fmuStates = blob;
    return blob;
}

/* Unlink blob from its owner's list and free it (the magic is cleared first, so that a dangling
 * use is recognised). */
static void releaseBlob(FMUStateBlob *blob) {
    FMUStateBlob **link = (FMUStateBlob **)&blob->owner->fmuStates;
    fmi2CallbackFreeMemory freeMemory = blob->owner->cb.freeMemory;
    while (*link && *link != blob) link = &(*link)->next;
    if (*link) *link = blob->next;
    blob->magic = 0;
    freeMemory(blob);
}

void hexlowFreeAllFMUstates(ModelInstance *inst) {
    while (inst->fmuStates) releaseBlob((FMUStateBlob *)inst->fmuStates);
}

fmi2Status hexlowGetFMUstate(ModelInstance *inst, fmi2FMUstate *FMUstate) {
    FMUStateBlob *blob;
    if (*FMUstate) {            /* spec: reuse a state obtained earlier */
        blob = checkedBlob(inst, *FMUstate, "fmi2GetFMUstate");
        if (!blob) return fmi2Error;
    } else {
        blob = allocBlob(inst, "fmi2GetFMUstate");
        if (!blob) return fmi2Error;
        *FMUstate = blob;
    }
    memcpy(&blob->s, &inst->s, sizeof inst->s);
    return fmi2OK;
}

fmi2Status hexlowSetFMUstate(ModelInstance *inst, fmi2FMUstate FMUstate) {
    FMUStateBlob *blob = checkedBlob(inst, FMUstate, "fmi2SetFMUstate");
    if (!blob) return fmi2Error;
    memcpy(&inst->s, &blob->s, sizeof inst->s);
    return fmi2OK;
}

fmi2Status hexlowFreeFMUstate(ModelInstance *inst, fmi2FMUstate *FMUstate) {
    FMUStateBlob *blob;
    if (!*FMUstate) return fmi2OK;   /* freeing nothing is fine */
    blob = checkedBlob(inst, *FMUstate, "fmi2FreeFMUstate");
    if (!blob) return fmi2Error;
    releaseBlob(blob);
    *FMUstate = NULL;
    return fmi2OK;
}

size_t hexlowSerializedSize(void) {
    return sizeof(SerializedHeader) + sizeof(InstanceData);
}

fmi2Status hexlowSerializeFMUstate(ModelInstance *inst, fmi2FMUstate FMUstate,
                                   fmi2Byte serializedState[], size_t size) {
    SerializedHeader h;
    FMUStateBlob *blob = checkedBlob(inst, FMUstate, "fmi2SerializeFMUstate");
    if (!blob) return fmi2Error;
    if (size != hexlowSerializedSize()) {
        logError(inst, "fmi2SerializeFMUstate: size = %zu, expected %zu "
                 "(from fmi2SerializedFMUstateSize)", size, hexlowSerializedSize());
        return fmi2Error;
    }
    memset(&h, 0, sizeof h);
    memcpy(h.magic, SERIALIZED_MAGIC, sizeof h.magic);
    h.version = SERIALIZED_VERSION;
    h.headerSize = (uint32_t)sizeof h;
    h.token = tokenHash();
    h.payloadSize = sizeof(InstanceData);
    h.type = (int32_t)inst->type;
    memcpy(serializedState + sizeof h, &blob->s, sizeof blob->s);
    h.checksum = payloadChecksum(serializedState + sizeof h, sizeof blob->s);
    memcpy(serializedState, &h, sizeof h);
    return fmi2OK;
}

fmi2Status hexlowDeSerializeFMUstate(ModelInstance *inst, const fmi2Byte serializedState[],
                                     size_t size, fmi2FMUstate *FMUstate) {
    SerializedHeader h;
    InstanceData s;
    FMUStateBlob *blob;
    const char *caller = "fmi2DeSerializeFMUstate";

    if (size != hexlowSerializedSize()) {
        logError(inst, "%s: size = %zu, expected %zu", caller, size, hexlowSerializedSize());
        return fmi2Error;
    }
    memcpy(&h, serializedState, sizeof h);
    if (memcmp(h.magic, SERIALIZED_MAGIC, sizeof h.magic) != 0) {
        logError(inst, "%s: not a HexLow FMU state (bad magic)", caller);
        return fmi2Error;
    }
    if (h.version != SERIALIZED_VERSION || h.headerSize != sizeof h
        || h.payloadSize != sizeof(InstanceData)) {
        logError(inst, "%s: incompatible FMU state (version %u, header %u, payload %llu bytes; "
                 "expected version %u, header %u, payload %llu bytes)", caller,
                 (unsigned)h.version, (unsigned)h.headerSize, (unsigned long long)h.payloadSize,
                 SERIALIZED_VERSION, (unsigned)sizeof h,
                 (unsigned long long)sizeof(InstanceData));
        return fmi2Error;
    }
    if (h.token != tokenHash()) {
        logError(inst, "%s: FMU state was serialized by a different FMU (instantiation token "
                 "mismatch, this FMU is %s)", caller, INSTANTIATION_TOKEN);
        return fmi2Error;
    }
    if (h.type != (int32_t)inst->type) {
        logError(inst, "%s: FMU state was serialized by a %s instance, this is a %s instance",
                 caller, h.type == fmi2ModelExchange ? "ModelExchange" : "CoSimulation",
                 inst->type == fmi2ModelExchange ? "ModelExchange" : "CoSimulation");
        return fmi2Error;
    }
    if (h.checksum != payloadChecksum(serializedState + sizeof h, sizeof s)) {
        logError(inst, "%s: corrupt FMU state (the payload's checksum does not match)", caller);
        return fmi2Error;
    }
    memcpy(&s, serializedState + sizeof h, sizeof s);
    if (!knownState(s.state)) {
        logError(inst, "%s: corrupt FMU state (state code %d)", caller, (int)s.state);
        return fmi2Error;
    }

    if (*FMUstate) {
        blob = checkedBlob(inst, *FMUstate, caller);
        if (!blob) return fmi2Error;
    } else {
        blob = allocBlob(inst, caller);
        if (!blob) return fmi2Error;
        *FMUstate = blob;
    }
    memcpy(&blob->s, &s, sizeof s);
    return fmi2OK;
}

/* ------------------------------------------------------------------------- */
/* Co-Simulation: fixed-step classical Runge-Kutta (RK4)                      */
/* ------------------------------------------------------------------------- */

#if N_STATES > 0
/* Derivatives at time t for the states currently in d, into k[]. */
static void derivativesAt(ModelData *d, double t, double k[]) {
    size_t i;
    d->time = t;
    modelEvaluate(d);
    for (i = 0; i < N_STATES; i++) k[i] = d->r[modelDerivativeVR[i]];
}

static void setStates(ModelData *d, const double x0[], double a, const double k[]) {
    size_t i;
    for (i = 0; i < N_STATES; i++) d->r[modelStateVR[i]] = x0[i] + a * k[i];
}

/* Index of the first non-finite entry, or -1. */
static long firstNonFinite(const double v[]) {
    size_t i;
    for (i = 0; i < N_STATES; i++)
        if (!isfinite(v[i])) return (long)i;
    return -1;
}
#endif

fmi2Status hexlowDoStep(ModelInstance *inst, double tc, double h) {
    ModelData *d = &inst->s.d;
    const double tEnd = tc + h;
    double step = d->r[VR_INTERNAL_STEP];
    double n_;
    unsigned long n;
    fmi2Status status;

    if (!isfinite(step) || step <= 0.0) {
        logError(inst, "fmi2DoStep: %s = %.16g must be a positive finite step size",
                 modelRealInfo[VR_INTERNAL_STEP].name, step);
        return fmi2Error;
    }
    /* n substeps of equal length h/n, none longer than the internal step; the
     * 1e-9 keeps h = 2*step from becoming 3 substeps through rounding. */
    n_ = ceil(h / step - 1e-9);
    if (n_ < 1.0) n_ = 1.0;
    if (n_ > 1e12) {
        logError(inst, "fmi2DoStep: communication step %.16g needs %.16g substeps of %s = %.16g; "
                 "refusing (increase %s)", h, n_, modelRealInfo[VR_INTERNAL_STEP].name, step,
                 modelRealInfo[VR_INTERNAL_STEP].name);
        return fmi2Error;
    }
    n = (unsigned long)n_;
    logDebug(inst, "fmi2DoStep: t = %.16g, h = %.16g, %lu RK4 substeps", tc, h, n);

#if N_STATES > 0
    {
        const double dt = h / (double)n;
        double *x0 = inst->rkX0;
        double (*k)[HEXLOW_DIM(N_STATES)] = inst->rkK;
        double *xStart = inst->rkXStart;
        unsigned long j;
        size_t i;
        long bad;

        for (i = 0; i < N_STATES; i++) xStart[i] = d->r[modelStateVR[i]];

        for (j = 0; j < n; j++) {
            /* Times from the step start, never by accumulation, so that
             * rounding does not drift over many substeps. */
            const double t0 = tc + (double)j * dt;
            const double t1 = (j + 1 == n) ? tEnd : tc + (double)(j + 1) * dt;
            const double tm = t0 + 0.5 * dt;

            for (i = 0; i < N_STATES; i++) x0[i] = d->r[modelStateVR[i]];
            derivativesAt(d, t0, k[0]);
            setStates(d, x0, 0.5 * dt, k[0]);
            derivativesAt(d, tm, k[1]);
            setStates(d, x0, 0.5 * dt, k[1]);
            derivativesAt(d, tm, k[2]);
            setStates(d, x0, dt, k[2]);
            derivativesAt(d, t1, k[3]);
            for (i = 0; i < N_STATES; i++)
                d->r[modelStateVR[i]] = x0[i] + dt / 6.0 * (k[0][i] + 2.0 * k[1][i]
                                                             + 2.0 * k[2][i] + k[3][i]);

            for (i = 0; i < N_STATES; i++) x0[i] = d->r[modelStateVR[i]];
            bad = firstNonFinite(x0);
            if (bad >= 0) {
                fmi2ValueReference vr = modelStateVR[bad];
                logError(inst, "fmi2DoStep: %s = %.16g is not finite at t = %.16g "
                         "(substep %lu of %lu, step from t = %.16g, h = %.16g)",
                         modelRealInfo[vr].name, d->r[vr], t1, j + 1, n, tc, h);
                /* Leave the values of the last communication point readable. */
                for (i = 0; i < N_STATES; i++) d->r[modelStateVR[i]] = xStart[i];
                d->time = tc;
                modelEvaluate(d);
                inst->s.isDirtyValues = false;
                inst->s.state = Error;
                return fmi2Error;
            }
        }
    }
#endif

    d->time = tEnd;
    /* Outputs must belong to the new time, and are checked there. */
    status = hexlowEvaluate(inst, "fmi2DoStep");
    if (status != fmi2OK) return status;
    inst->s.nSteps++;
    inst->s.lastSuccessfulTime = tEnd;
    return fmi2OK;
}
