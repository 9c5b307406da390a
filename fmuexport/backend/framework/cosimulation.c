/* cosimulation.c -- HexLow instance services: lifecycle, logging, evaluation
 * with result checks, FMU states, and the fixed-step RK4 Co-Simulation solver.
 *
 * Events follow Modelica: relations are evaluated only in event mode (and
 * initialization) and frozen in continuous time; the framework iterates the
 * equations and when clauses to a fixed point at each event.  The
 * Co-Simulation integrator is the adaptive, L-stable TR-BDF2 (an implicit
 * Runge-Kutta method of order 2; Hosea and Shampine's ode23tb) with Newton's
 * method on a finite-difference Jacobian, state events located on a cubic
 * Hermite interpolant and time events hit exactly; a fixed-step RK4 remains for users
 * who ask for it (parameter fixedStepSolver).
 *
 * No mutable static data anywhere: two instances in one process share nothing.
 * All memory comes from the environment's allocateMemory/freeMemory. */
#include <float.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "cosimulation.h"
#if MODEL_HAS_FUNCTIONS
#include "functions.h"
#endif

/* The FMI functions that messages name: FMI 2.0's, or FMI 3.0's in the FMI 3.0 build (cosimulation.h). */
#define FN_SET_DEBUG_LOGGING     HEXLOW_FMI("fmi2SetDebugLogging", "fmi3SetDebugLogging")
#define FN_INSTANTIATE           HEXLOW_FMI("fmi2Instantiate", "fmi3Instantiate")
#define FN_GET_FMU_STATE         HEXLOW_FMI("fmi2GetFMUstate", "fmi3GetFMUState")
#define FN_SET_FMU_STATE         HEXLOW_FMI("fmi2SetFMUstate", "fmi3SetFMUState")
#define FN_FREE_FMU_STATE        HEXLOW_FMI("fmi2FreeFMUstate", "fmi3FreeFMUState")
#define FN_SERIALIZE_FMU_STATE   HEXLOW_FMI("fmi2SerializeFMUstate", "fmi3SerializeFMUState")
#define FN_DESERIALIZE_FMU_STATE HEXLOW_FMI("fmi2DeSerializeFMUstate", "fmi3DeserializeFMUState")
#define FN_DO_STEP               HEXLOW_FMI("fmi2DoStep", "fmi3DoStep")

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
        logError(inst, FN_SET_DEBUG_LOGGING ": categories[] is NULL but nCategories = %zu",
                 nCategories);
        return fmi2Error;
    }
    /* Validate every name before changing anything. */
    for (i = 0; i < nCategories; i++) {
        bool known = false;
        for (j = 0; j < N_LOG_CATEGORIES && categories[i]; j++)
            if (strcmp(categories[i], hexlowLogCategoryNames[j]) == 0) known = true;
        if (!known) {
            logError(inst, FN_SET_DEBUG_LOGGING ": unknown log category \"%s\" (known: logEvents, "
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
/* Compiled functions: the run-time of each instance (functions.h)           */
/* ------------------------------------------------------------------------- */

#if MODEL_HAS_FUNCTIONS
/* Messages of functions and external code: ModelicaMessage under logAll, warnings and errors
 * under their categories. */
static void runtimeLog(void *instance, HxSeverity severity, const char *message) {
    const ModelInstance *inst = (const ModelInstance *)instance;
    if (severity == HxSeverityError) hexlowLog(inst, fmi2Error, LogStatusError, "%s", message);
    else if (severity == HxSeverityWarning) hexlowLog(inst, fmi2Warning, LogStatusWarning, "%s", message);
    else hexlowLog(inst, fmi2OK, LogAll, "%s", message);
}

static bool createRuntime(ModelInstance *inst) {
    HxHost host;
    host.instance = inst;
    host.log = runtimeLog;
    host.allocate = inst->cb.allocateMemory;
    host.release = inst->cb.freeMemory;
    inst->s.d.runtime = hxRuntimeCreate(&host, N_EXTERNAL_OBJECTS, N_MEMOIZED_CALLS);
    return inst->s.d.runtime != NULL;
}

/* A function called terminate() in the evaluation just done: the simulation stops. */
static void takeTerminate(ModelInstance *inst) {
    HxRuntime *rt = (HxRuntime *)inst->s.d.runtime;
    if (rt->terminate) {
        rt->terminate = 0;
        inst->s.terminateRequested = true;
    }
}
#define TAKE_TERMINATE(inst) takeTerminate(inst)
#else
#define TAKE_TERMINATE(inst) ((void)0)
#endif

/* ------------------------------------------------------------------------- */
/* Instance lifecycle                                                         */
/* ------------------------------------------------------------------------- */

void hexlowResetInstance(ModelInstance *inst) {
    InstanceData *s = &inst->s;
    void *runtime = s->d.runtime;   /* the instance's own, not a value (model.h) */
    memset(&s->d, 0, sizeof s->d);
    s->d.runtime = runtime;
#if MODEL_HAS_FUNCTIONS
    hxRuntimeReset((HxRuntime *)runtime);   /* external objects destroyed */
#endif
    modelSetStartValues(&s->d);
    s->d.time = 0.0;
    s->state = Instantiated;
    s->isDirtyValues = true;
    s->nonfiniteStates = false;
    s->startTime = 0.0;
    s->stopTimeDefined = false;
    s->stopTime = 0.0;
    s->toleranceDefined = false;
    s->tolerance = 0.0;
    s->nSteps = 0;
    s->lastSuccessfulTime = 0.0;
    s->hNext = 0.0;
    s->inputsChanged = false;
    s->discreteInputsChanged = false;
    s->terminateRequested = false;
    s->nEvents = 0;
    s->nIntegratorSteps = 0;
    s->nRejectedSteps = 0;
    s->nJacobians = 0;
    s->jacValid = false;
}

ModelInstance *hexlowCreateInstance(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                                    const fmi2CallbackFunctions *functions, fmi2Boolean loggingOn) {
    ModelInstance *inst;
    size_t len, j;

    if (!functions || !functions->allocateMemory || !functions->freeMemory) {
        logInstantiate(functions, instanceName,
                       FN_INSTANTIATE ": allocateMemory and freeMemory callbacks are required");
        return NULL;
    }
    if (!instanceName || !instanceName[0]) {
        logInstantiate(functions, instanceName, FN_INSTANTIATE ": instanceName must be non-empty");
        return NULL;
    }
    if (!fmuGUID || strcmp(fmuGUID, INSTANTIATION_TOKEN) != 0) {
        logInstantiate(functions, instanceName,
                       FN_INSTANTIATE ": wrong GUID \"%s\", this FMU has \"%s\"",
                       fmuGUID ? fmuGUID : "(NULL)", INSTANTIATION_TOKEN);
        return NULL;
    }
    if (fmuType != fmi2ModelExchange && fmuType != fmi2CoSimulation) {
        logInstantiate(functions, instanceName,
                       FN_INSTANTIATE ": unknown fmuType %d (expected fmi2ModelExchange = %d "
                       "or fmi2CoSimulation = %d)", (int)fmuType, (int)fmi2ModelExchange,
                       (int)fmi2CoSimulation);
        return NULL;
    }

    inst = (ModelInstance *)functions->allocateMemory(1, sizeof *inst);
    if (!inst) {
        logInstantiate(functions, instanceName, FN_INSTANTIATE ": out of memory");
        return NULL;
    }
    /* allocateMemory is calloc-like, but do not rely on the environment for
     * that: padding bytes end up in serialized FMU states. */
    memset(inst, 0, sizeof *inst);
    len = strlen(instanceName);
    inst->instanceName = (char *)functions->allocateMemory(len + 1, 1);
    if (!inst->instanceName) {
        functions->freeMemory(inst);
        logInstantiate(functions, instanceName, FN_INSTANTIATE ": out of memory");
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

#if MODEL_HAS_FUNCTIONS
    if (!createRuntime(inst)) {
        functions->freeMemory(inst->instanceName);
        functions->freeMemory(inst);
        logInstantiate(functions, instanceName, "fmi2Instantiate: out of memory");
        return NULL;
    }
#endif
    hexlowResetInstance(inst);
    logDebug(inst, FN_INSTANTIATE ": %s instance of %s",
             fmuType == fmi2ModelExchange ? "ModelExchange" : "CoSimulation", INSTANTIATION_TOKEN);
    return inst;
}

void hexlowFreeInstance(ModelInstance *inst) {
    fmi2CallbackFreeMemory freeMemory = inst->cb.freeMemory;
#if MODEL_HAS_FUNCTIONS
    hxRuntimeFree((HxRuntime *)inst->s.d.runtime);   /* destroys the external objects */
#endif
    freeMemory(inst->instanceName);
    freeMemory(inst);
}

/* ------------------------------------------------------------------------- */
/* Evaluation and result checks                                               */
/* ------------------------------------------------------------------------- */

/* The first Real that hexlowCheckFinite would report, N_REALS if none. */
static size_t firstNonfinite(const ModelData *d) {
    size_t k;
    for (k = 0; k < N_REALS; k++) {
        Causality c = modelRealInfo[k].causality;
        if ((c == CausalityOutput || c == CausalityLocal || c == CausalityCalculatedParameter)
            && !isfinite(d->r[k]))
            return k;
    }
#if N_STATES > 0
    for (k = 0; k < N_STATES; k++)
        if (!isfinite(d->r[modelDerivativeVR[k]])) return modelDerivativeVR[k];
#endif
    return N_REALS;
}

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
    TAKE_TERMINATE(inst);
    /* ME in continuous time: an algebraic loop without a solution at a point an importer's
     * integrator tried (a predicted step too long: a diode's heating that no temperature
     * balances), or an exponential that overflows there, is a warning, and the values it
     * reaches, derivatives among them, are NaN: the integrator rejects the step and tries a
     * shorter one (FMI 2.0 names fmi2Discard for this, which importers such as fmpy's CVODE
     * cannot take).  The instance stays usable and is evaluated again at the next point (the
     * integrator's Newton iterate after NaN derivatives has NaN states:
     * fmi2SetContinuousStates takes them with a warning, and they give NaN too); a completed
     * step there is an error (fmi2CompletedIntegratorStep), so a NaN never becomes an
     * accepted state. */
    if (!inst->s.d.functionFailed && inst->type == fmi2ModelExchange
        && inst->s.state == ContinuousTimeMode) {
        const size_t bad = firstNonfinite(&inst->s.d);
        if (inst->s.d.loopFailed > 0) {
            const char *msg = modelCheck(&inst->s.d);
            hexlowLog(inst, fmi2Warning, LogStatusWarning, "%s: at t = %.16g: %s; the values it "
                      "reaches are NaN, for the integrator to retry with a shorter step", caller,
                      inst->s.d.time, msg ? msg : "an algebraic loop failed");
        } else if (inst->s.nonfiniteStates) {
            hexlowLog(inst, fmi2Warning, LogStatusWarning, "%s: at t = %.16g: a state is NaN: so "
                      "are the values it reaches", caller, inst->s.d.time);
        } else if (bad < N_REALS) {
            hexlowLog(inst, fmi2Warning, LogStatusWarning, "%s: %s = %.16g is not finite at t = "
                      "%.16g, for the integrator to retry with a shorter step", caller,
                      modelRealInfo[bad].name, inst->s.d.r[bad], inst->s.d.time);
        }
        if (inst->s.d.loopFailed > 0 || inst->s.nonfiniteStates || bad < N_REALS) {
            inst->s.isDirtyValues = true;
            return fmi2Warning;
        }
    }
    /* a failed algebraic loop (or function) leaves NaN behind: say which before which variable */
    if (((inst->s.d.loopFailed || inst->s.d.functionFailed) && hexlowRunModelCheck(inst, caller) != fmi2OK)
        || hexlowCheckFinite(inst, caller) != fmi2OK || hexlowRunModelCheck(inst, caller) != fmi2OK) {
        inst->s.state = Error;
        return fmi2Error;
    }
    return fmi2OK;
}

#if MODEL_HAS_EVENTS && (N_RELATIONS > 0 || N_WHEN_CONDITIONS > 0)
#if N_EVENT_INDICATORS > 0
static bool anyCrossed(const ModelData *d, const double z[]);
#endif

/* CS: inputs that changed at a communication point.  Where they switch a
 * relation (or a discrete input changed, which a when clause may read) that is
 * an event there, so that outputs read before the next step already see it;
 * otherwise the plain evaluation.  *moved: a reinit() changed the states (the
 * adaptive integrator then starts afresh). */
static fmi2Status inputsChangedEvent(ModelInstance *inst, const char *caller, bool *moved) {
    bool event = inst->s.discreteInputsChanged;
    *moved = false;
    if (hexlowEvaluate(inst, caller) != fmi2OK) return fmi2Error;
#if N_EVENT_INDICATORS > 0
    if (!event) {
        modelEventIndicators(&inst->s.d, inst->zNew);
        event = anyCrossed(&inst->s.d, inst->zNew);
    }
#endif
    if (event) {
        hexlowBeginEvent(inst);
        if (hexlowEventIteration(inst, caller, moved) != fmi2OK) return fmi2Error;
        hexlowEndEvent(inst);
        if (*moved) {   /* a reinit(): the integrator starts afresh */
            inst->s.hNext = 0.0;
            inst->s.jacValid = false;
        }
    }
    inst->s.inputsChanged = false;
    inst->s.discreteInputsChanged = false;
    return fmi2OK;
}
#endif

fmi2Status hexlowFailedStep(ModelInstance *inst, const char *caller) {
    if (inst->s.state != Error) {   /* the warning of hexlowEvaluate (a failed loop, NaN): an error now */
        if (hexlowRunModelCheck(inst, caller) == fmi2OK && hexlowCheckFinite(inst, caller) == fmi2OK)
            logError(inst, "%s: the model's equations failed at t = %.16g", caller, inst->s.d.time);
        inst->s.state = Error;
    }
    return fmi2Error;
}

fmi2Status hexlowEnsureEvaluated(ModelInstance *inst, const char *caller) {
    if (!inst->s.isDirtyValues || inst->s.state == Error) return fmi2OK;
#if MODEL_HAS_EVENTS && (N_RELATIONS > 0 || N_WHEN_CONDITIONS > 0)
    if (inst->type == fmi2CoSimulation && inst->s.state == StepComplete && inst->s.inputsChanged) {
        bool moved;
        return inputsChangedEvent(inst, caller, &moved);
    }
#endif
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
        blob = checkedBlob(inst, *FMUstate, FN_GET_FMU_STATE);
        if (!blob) return fmi2Error;
    } else {
        blob = allocBlob(inst, FN_GET_FMU_STATE);
        if (!blob) return fmi2Error;
        *FMUstate = blob;
    }
    memcpy(&blob->s, &inst->s, sizeof inst->s);
    return fmi2OK;
}

fmi2Status hexlowSetFMUstate(ModelInstance *inst, fmi2FMUstate FMUstate) {
    FMUStateBlob *blob = checkedBlob(inst, FMUstate, FN_SET_FMU_STATE);
    void *runtime = inst->s.d.runtime;   /* the instance's own, not the state's (model.h) */
    if (!blob) return fmi2Error;
    memcpy(&inst->s, &blob->s, sizeof inst->s);
    inst->s.d.runtime = runtime;
#if MODEL_HAS_FUNCTIONS
    hxRuntimeRestored((HxRuntime *)runtime);   /* objects compared with the state's parameters */
#endif
    return fmi2OK;
}

fmi2Status hexlowFreeFMUstate(ModelInstance *inst, fmi2FMUstate *FMUstate) {
    FMUStateBlob *blob;
    if (!*FMUstate) return fmi2OK;   /* freeing nothing is fine */
    blob = checkedBlob(inst, *FMUstate, FN_FREE_FMU_STATE);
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
    FMUStateBlob *blob = checkedBlob(inst, FMUstate, FN_SERIALIZE_FMU_STATE);
    if (!blob) return fmi2Error;
    if (size != hexlowSerializedSize()) {
        logError(inst, FN_SERIALIZE_FMU_STATE ": size = %zu, expected %zu "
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
    const char *caller = FN_DESERIALIZE_FMU_STATE;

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
/* Events                                                                     */
/* ------------------------------------------------------------------------- */

/* Two times closer than this are one instant (sample instants computed as
 * start + k*interval meet communication points computed as t0 + n*h). */
static double sameInstant(double t) {
    return 1e-12 * fmax(1.0, fabs(t));
}

#if N_SAMPLES > 0
static double sampleNext(const ModelData *d, size_t j) {
    return d->sampleStart[j] + d->sampleCount[j] * d->sampleInterval[j];
}
#endif

#if MODEL_HAS_EVENTS
static void savePre(ModelData *d) {
    memcpy(d->pre_r, d->r, sizeof d->r);
    memcpy(d->pre_i, d->i, sizeof d->i);
    memcpy(d->pre_b, d->b, sizeof d->b);
    memcpy(d->pre_wc, d->wc, sizeof d->wc);
}

/* Did a discrete-time variable or a when condition change in the last pass? */
static bool discreteChanged(const ModelData *d) {
#if N_INTEGER_VARIABLES > 0 || N_BOOLEAN_VARIABLES > 0 || N_DISCRETE_REALS > 0 || N_WHEN_CONDITIONS > 0
    size_t k;
#endif
#if N_INTEGER_VARIABLES > 0
    for (k = 0; k < N_INTEGER_VARIABLES; k++)
        if (d->i[k] != d->pre_i[k]) return true;
#endif
#if N_BOOLEAN_VARIABLES > 0
    for (k = 0; k < N_BOOLEAN_VARIABLES; k++)
        if (d->b[k] != d->pre_b[k]) return true;
#endif
#if N_DISCRETE_REALS > 0
    for (k = 0; k < N_DISCRETE_REALS; k++) {
        fmi2ValueReference vr = modelDiscreteRealVR[k];
        if (d->r[vr] != d->pre_r[vr] && !(isnan(d->r[vr]) && isnan(d->pre_r[vr]))) return true;
    }
#endif
#if N_WHEN_CONDITIONS > 0
    for (k = 0; k < N_WHEN_CONDITIONS; k++)
        if (d->wc[k] != d->pre_wc[k]) return true;
#endif
    return false;
}
#endif

/* Relations that C's short-circuit || && ?: did not reach keep an old value;
 * give every relation with an indicator its value here, so that what is frozen
 * for continuous time is the relation at the event, everywhere. */
#if MODEL_HAS_EVENTS
static void syncRelations(ModelInstance *inst) {
#if N_EVENT_INDICATORS > 0
    ModelData *d = &inst->s.d;
    size_t k;
    modelEventIndicators(d, inst->zNew);
    for (k = 0; k < N_EVENT_INDICATORS; k++) {
        const int r = modelIndicatorRelation[k];
        if (!d->relSeen[r]) hx_crossing(d, r, inst->zNew[k], modelIndicatorStrict[k]);
    }
#else
    (void)inst;
#endif
}
#endif

static fmi2Status checkResults(ModelInstance *inst, const char *caller) {
    TAKE_TERMINATE(inst);
    /* a failed algebraic loop (or function) leaves NaN behind: say which before which variable */
    if (((inst->s.d.loopFailed || inst->s.d.functionFailed) && hexlowRunModelCheck(inst, caller) != fmi2OK)
        || hexlowCheckFinite(inst, caller) != fmi2OK || hexlowRunModelCheck(inst, caller) != fmi2OK) {
        inst->s.state = Error;
        return fmi2Error;
    }
    return fmi2OK;
}

void hexlowBeginEvent(ModelInstance *inst) {
    ModelData *d = &inst->s.d;
#if MODEL_HAS_EVENTS
    /* ME: an event (a state event an importer's root finder located) a few rounding errors
     * before a time event is that time event too: the time moves to its instant, so that its
     * relations switch now.  Else the next event time an importer is told would be within
     * rounding of now, a step no integrator can take (CVODE: "tout too close to t0"). */
    if (inst->type == fmi2ModelExchange && !inst->clocked) {
        const double next = modelNextTimeEvent(d);
        if (isfinite(next) && next - d->time <= 16.0 * DBL_EPSILON * fabs(next)) {
            logEvent(inst, "event at t = %.16g: the time event at t = %.16g, within rounding, "
                     "is handled with it", d->time, next);
            d->time = next;
        }
    }
#endif
    memcpy(d->relLeft, d->rel, sizeof d->rel);
#if N_SAMPLES > 0
    size_t j;
    /* with clocks (FMI 3.0), the importer activates the sample()s (fmi3SetClock), not the time */
    if (!inst->clocked)
        for (j = 0; j < N_SAMPLES; j++) {
            double next = sampleNext(d, j);
            d->sampleActive[j] = d->time >= next - sameInstant(next);
        }
#endif
    d->eventMode = 1;
}

fmi2Status hexlowEventPass(ModelInstance *inst, const char *caller, bool *changed,
                           bool *statesChanged) {
    ModelData *d = &inst->s.d;
    *changed = false;
    *statesChanged = false;
    d->eventMode = 1;
    if (inst->s.state == InitializationMode || d->isInitial) modelCalculateParameters(d);
#if MODEL_HAS_EVENTS
    savePre(d);
    d->reinitDone = 0;
    memset(d->relSeen, 0, sizeof d->relSeen);
    modelEvaluate(d);
    d->terminate = 0;
    d->whenAssertion = NULL;
    modelWhen(d);
    if (d->whenAssertion) {
        logError(inst, "%s: at t = %.16g: %s", caller, d->time, d->whenAssertion);
        inst->s.state = Error;
        return fmi2Error;
    }
    if (d->terminate && !inst->s.terminateRequested) {
        /* terminate(): the simulation ends at this event (ME: terminateSimulation; CS: the step
         * ends here with fmi2Discard, fmi2Terminated true) */
        inst->s.terminateRequested = true;
        logEvent(inst, "%s: terminate() at t = %.16g: %s", caller, d->time,
                 d->terminateMessage ? d->terminateMessage : "");
    }
    if (d->reinitDone) {
        *statesChanged = true;
        modelEvaluate(d);   /* the equations at the new states */
    }
    syncRelations(inst);
    *changed = discreteChanged(d);
#else
    modelEvaluate(d);
#endif
    inst->s.isDirtyValues = false;
    return checkResults(inst, caller);
}

/* Passes until no discrete variable changes: Modelica's event iteration. */
#define MAX_EVENT_PASSES 100

fmi2Status hexlowEventIteration(ModelInstance *inst, const char *caller, bool *statesChanged) {
    int pass;
    bool changed = true, moved;
    *statesChanged = false;
    for (pass = 0; pass < MAX_EVENT_PASSES && changed; pass++) {
        if (hexlowEventPass(inst, caller, &changed, &moved) != fmi2OK) return fmi2Error;
        *statesChanged = *statesChanged || moved;
    }
    if (changed) {
        logError(inst, "%s: event iteration at t = %.16g did not converge in %d passes "
                 "(a discrete variable keeps changing)", caller, inst->s.d.time, MAX_EVENT_PASSES);
        inst->s.state = Error;
        return fmi2Error;
    }
    return fmi2OK;
}

void hexlowEndEvent(ModelInstance *inst) {
    ModelData *d = &inst->s.d;
    HX_DELAY_RECORD(d);   /* the values after the event */
#if N_SAMPLES > 0
    size_t j;
    for (j = 0; j < N_SAMPLES; j++) {
        if (d->sampleActive[j])
            while (sampleNext(d, j) <= d->time + sameInstant(d->time)) d->sampleCount[j] += 1.0;
        d->sampleActive[j] = 0;
    }
#endif
    d->eventMode = 0;
    d->startEvent = 0;
#if MODEL_HAS_EVENTS && N_EVENT_INDICATORS > 0
    {   /* where each indicator starts this continuous phase (see hx_crossing) */
        size_t k;
        modelEventIndicators(d, inst->zNew);
        for (k = 0; k < N_EVENT_INDICATORS; k++) {
            d->relZ[modelIndicatorRelation[k]] = inst->zNew[k];
            d->relScale[modelIndicatorRelation[k]] = fabs(inst->zNew[k]);
        }
        d->relRested = 1;
    }
#endif
#if MODEL_HAS_EVENTS && N_WHEN_CONDITIONS > 0
    /* the conditions as continuous time sees them (a sample() is false again), so that the
     * next event finds the rising edge */
    modelWhenConditions(d);
    memcpy(d->pre_wc, d->wc, sizeof d->wc);
#endif
    inst->s.nEvents++;
    logEvent(inst, "event at t = %.16g handled", d->time);
}

double hexlowNextEventTime(const ModelInstance *inst) {
    const ModelData *d = &inst->s.d;
    double next = INFINITY;
    (void)d;
#if N_SAMPLES > 0
    size_t j;
#endif
#if MODEL_HAS_EVENTS
    next = modelNextTimeEvent(d);
#endif
#if N_SAMPLES > 0
    for (j = 0; j < N_SAMPLES; j++) {
        double count = d->sampleCount[j], t;
        do {   /* the first instant strictly after now (an active one is now) */
            t = d->sampleStart[j] + count * d->sampleInterval[j];
            count += 1.0;
        } while (t <= d->time + sameInstant(d->time));
        if (t < next) next = t;
    }
#endif
    return next;
}

fmi2Status hexlowInitialize(ModelInstance *inst, const char *caller) {
    ModelData *d = &inst->s.d;
    bool moved;
#if N_SAMPLES > 0
    size_t j;
#endif
    d->isInitial = 1;
    if (hexlowEventIteration(inst, caller, &moved) != fmi2OK) return fmi2Error;
    d->isInitial = 0;
    d->startEvent = 1;   /* until hexlowEndEvent */
#if N_SAMPLES > 0
    for (j = 0; j < N_SAMPLES; j++) {
        double k;
        if (!(d->sampleInterval[j] > 0.0) || !isfinite(d->sampleInterval[j])
            || !isfinite(d->sampleStart[j])) {
            logError(inst, "%s: sample(%.16g, %.16g): the interval must be positive and finite",
                     caller, d->sampleStart[j], d->sampleInterval[j]);
            inst->s.state = Error;
            return fmi2Error;
        }
        /* the first instant at or after the start time */
        k = ceil((d->time - d->sampleStart[j]) / d->sampleInterval[j] - 1e-9);
        d->sampleCount[j] = k > 0.0 ? k : 0.0;
    }
#endif
    HX_DELAY_RECORD(d);   /* the first sample of each delay: its value at the start time */
    return fmi2OK;
}

#if N_EVENT_INDICATORS > 0
/* Indicator k at the value z says its relation differs from the frozen value. */
static bool crossedAt(const ModelData *d, double z, size_t k) {
    bool live = modelIndicatorStrict[k] ? z > 0.0 : z >= 0.0;
    return live != (d->rel[modelIndicatorRelation[k]] != 0);
}

static bool crossed(const ModelData *d, const double z[], size_t k) {
    return crossedAt(d, z[k], k);
}

/* The indicators z at an accepted point of continuous time: their sizes (see hx_crossing). */
static void noteSizes(ModelData *d, const double z[]) {
    size_t k;
    if (!d->relRested || d->eventMode) return;
    for (k = 0; k < N_EVENT_INDICATORS; k++) {
        const int r = modelIndicatorRelation[k];
        d->relScale[r] = fmax(d->relScale[r], fabs(z[k]));
    }
}
#endif

fmi2Status hexlowEventIndicators(ModelInstance *inst, const char *caller, double z[]) {
    const fmi2Status evaluated = hexlowEnsureEvaluated(inst, caller);
    if (evaluated > fmi2Warning) return fmi2Error;
#if MODEL_HAS_EVENTS && N_EVENT_INDICATORS > 0
    modelEventIndicators(&inst->s.d, z);
    if (inst->s.d.functionFailed) {   /* a function in an indicator raised an error */
        hexlowRunModelCheck(inst, caller);
        inst->s.state = Error;
        return fmi2Error;
    }
    {   /* An event may end with an indicator within rounding of zero on the other side of its
         * relation (hx_crossing's tolerance; a loop with positive feedback left at its unstable
         * solution, v_out = V0*v_in at the limit): the importer's root finder would never see it
         * cross.  Such an indicator is reported from where it rested, on its relation's side;
         * one resting at exactly zero (a stuck friction element's velocity) likewise. */
        ModelData *d = &inst->s.d;
        size_t k;
        noteSizes(d, z);
        for (k = 0; k < N_EVENT_INDICATORS; k++) {
            const int r = modelIndicatorRelation[k];
            if (!d->relRested || d->eventMode) continue;
            if (crossedAt(d, d->relZ[r], k)) z[k] -= d->relZ[r];
            else if (d->relZ[r] != 0.0) continue;
            if (z[k] == 0.0) z[k] = d->rel[r] ? 1e-300 : -1e-300;
        }
    }
#else
    (void)z;
#endif
    return evaluated;
}

/* ------------------------------------------------------------------------- */
/* Co-Simulation                                                              */
/* ------------------------------------------------------------------------- */

static bool fixedStep(const ModelInstance *inst) {
#ifdef VR_FIXED_STEP
    return inst->s.d.b[VR_FIXED_STEP] != fmi2False;
#else
    (void)inst;
    return true;
#endif
}

#if N_STATES > 0
static double relativeTolerance(const ModelInstance *inst) {
#ifdef DEFAULT_TOLERANCE
    double fallback = DEFAULT_TOLERANCE;
#else
    double fallback = 1e-6;
#endif
    return inst->s.toleranceDefined && inst->s.tolerance > 0.0 ? inst->s.tolerance : fallback;
}
#endif

#if N_EVENT_INDICATORS > 0
static bool anyCrossed(const ModelData *d, const double z[]) {
    size_t k;
    for (k = 0; k < N_EVENT_INDICATORS; k++)
        if (crossed(d, z, k)) return true;
    return false;
}
#endif

bool hexlowRelationsCrossed(ModelInstance *inst) {
#if N_EVENT_INDICATORS > 0
    /* only relations whose indicator rested at exactly zero at the last event: a sign change
     * elsewhere is the importer's to locate (its root finder), not a step event */
    const ModelData *d = &inst->s.d;
    size_t k;
    if (!d->relRested) return false;
    modelEventIndicators(&inst->s.d, inst->zNew);
    for (k = 0; k < N_EVENT_INDICATORS; k++)
        if (d->relZ[modelIndicatorRelation[k]] == 0.0 && crossed(d, inst->zNew, k)) return true;
    return false;
#else
    (void)inst;
    return false;
#endif
}

#if N_STATES > 0
static void putStates(ModelData *d, const double x[]) {
    size_t i;
    for (i = 0; i < N_STATES; i++) d->r[modelStateVR[i]] = x[i];
}

static void getStates(const ModelData *d, double x[]) {
    size_t i;
    for (i = 0; i < N_STATES; i++) x[i] = d->r[modelStateVR[i]];
}

/* f(t, x) into f[]; leaves d evaluated at (t, x). */
static void rhs(ModelData *d, double t, const double x[], double f[]) {
    size_t i;
    d->time = t;
    putStates(d, x);
    modelEvaluate(d);
    for (i = 0; i < N_STATES; i++) f[i] = d->r[modelDerivativeVR[i]];
}

static bool allFinite(const double v[], size_t n) {
    size_t i;
    for (i = 0; i < n; i++)
        if (!isfinite(v[i])) return false;
    return true;
}

/* LU decomposition with partial pivoting of the n x n column-major a, in place. */
static bool luFactor(double a[], int piv[], size_t n) {
    size_t i, j, k;
    for (k = 0; k < n; k++) {
        size_t p = k;
        double big = fabs(a[k + k * n]);
        for (i = k + 1; i < n; i++)
            if (fabs(a[i + k * n]) > big) { big = fabs(a[i + k * n]); p = i; }
        piv[k] = (int)p;
        if (!(big > 0.0) || !isfinite(big)) return false;
        if (p != k)
            for (j = 0; j < n; j++) {
                double t = a[k + j * n]; a[k + j * n] = a[p + j * n]; a[p + j * n] = t;
            }
        for (i = k + 1; i < n; i++) {
            double m = a[i + k * n] / a[k + k * n];
            a[i + k * n] = m;
            if (m != 0.0)
                for (j = k + 1; j < n; j++) a[i + j * n] -= m * a[k + j * n];
        }
    }
    return true;
}

static void luSolve(const double a[], const int piv[], size_t n, double b[]) {
    size_t i, j, k;
    for (k = 0; k < n; k++) {
        size_t p = (size_t)piv[k];
        if (p != k) { double t = b[k]; b[k] = b[p]; b[p] = t; }
        for (i = k + 1; i < n; i++) b[i] -= a[i + k * n] * b[k];
    }
    for (j = n; j-- > 0;) {
        b[j] /= a[j + j * n];
        for (i = 0; i < j; i++) b[i] -= a[i + j * n] * b[j];
    }
}

/* TR-BDF2 (Bank et al. 1985; Hosea and Shampine 1996, MATLAB's ode23tb): a
 * trapezoidal stage to t + GAMMA*h, then a BDF2 stage to t + h, both with the
 * iteration matrix I - TRBDF_D*h*J; L-stable, second order. */
#define TRBDF_GAMMA 0.58578643762690495120   /* 2 - sqrt(2) */
#define TRBDF_D     0.29289321881345247560   /* GAMMA/2 */
/* local error = TRBDF_C * h^3 * (third derivative), C = (-3 g^2 + 4 g - 2)/(12 (2 - g)) */
#define TRBDF_C     (-0.04044011451217694)

/* Finite-difference Jacobian df/dx at (t, x) with f0 = f(t, x) into inst->s.jac.
 * Leaves d at (t, x) unevaluated. */
static void jacobian(ModelInstance *inst, double t, const double x[], const double f0[]) {
    ModelData *d = &inst->s.d;
    double *J = inst->s.jac, *col = inst->wsF1, *xp = inst->wsX;
    const double sqrtEps = 1.4901161193847656e-08;
    size_t i, j;
    memcpy(xp, x, sizeof(double) * N_STATES);
    for (j = 0; j < N_STATES; j++) {
        double del = sqrtEps * fmax(fabs(x[j]), 1e-3);
        volatile double xj = x[j] + del;   /* the step actually taken, after rounding */
        del = xj - x[j];
        xp[j] = xj;
        rhs(d, t, xp, col);
        for (i = 0; i < N_STATES; i++) J[i + j * N_STATES] = (col[i] - f0[i]) / del;
        xp[j] = x[j];
    }
    inst->s.nJacobians++;
    inst->s.jacValid = true;
}

#if N_EVENT_INDICATORS > 0
/* The cubic Hermite interpolant of a step at theta in [0, 1]: states x0, x1
 * and slopes f0, f1 at its ends, h its length. */
static void denseOutput(const double x0[], const double f0[], const double x1[],
                        const double f1[], double h, double theta, double out[]) {
    const double t2 = theta * theta, t3 = t2 * theta;
    const double h00 = 2.0 * t3 - 3.0 * t2 + 1.0, h10 = t3 - 2.0 * t2 + theta;
    const double h01 = -2.0 * t3 + 3.0 * t2, h11 = t3 - t2;
    size_t i;
    for (i = 0; i < N_STATES; i++)
        out[i] = h00 * x0[i] + h10 * h * f0[i] + h01 * x1[i] + h11 * h * f1[i];
}
#endif
#endif /* N_STATES > 0 */

/* Bisection for the first crossing in (t0, t1]: on entry d is at t1, where an
 * indicator has crossed; `at(theta)` puts d at t0 + theta*(t1 - t0) and
 * evaluates it.  Leaves d at the earliest point found past the crossing, and
 * returns its theta. */
#if N_EVENT_INDICATORS > 0 && N_STATES > 0
typedef struct {
    ModelInstance *inst;
    double t0, t1;
#if N_STATES > 0
    const double *x, *f0, *x1, *f1;
    double h;
    double *buf;
#endif
} Segment;

static void segmentAt(const Segment *g, double theta) {
    ModelData *d = &g->inst->s.d;
    double t = theta >= 1.0 ? g->t1 : g->t0 + theta * (g->t1 - g->t0);
#if N_STATES > 0
    if (g->x) {
        denseOutput(g->x, g->f0, g->x1, g->f1, g->h, theta, g->buf);
        putStates(d, g->buf);
    }
#endif
    d->time = t;
    modelEvaluate(d);
}

static double locate(const Segment *g) {
    ModelInstance *inst = g->inst;
    double lo = 0.0, hi = 1.0;
    const double span = g->t1 - g->t0;
    const double resolution = 1e-12 * fmax(1.0, fabs(g->t1));
    int iter;
    for (iter = 0; iter < 100 && (hi - lo) * span > resolution; iter++) {
        double mid = 0.5 * (lo + hi);
        segmentAt(g, mid);
        modelEventIndicators(&inst->s.d, inst->zNew);
        if (anyCrossed(&inst->s.d, inst->zNew)) hi = mid; else lo = mid;
    }
    segmentAt(g, hi);
    return hi;
}
#endif

/* Handle the event at the current time (d evaluated there).  After a state
 * or time event the dynamics may have changed, so the step size starts afresh
 * (restart); after new inputs at a communication point it is kept. */
static fmi2Status handleEvent(ModelInstance *inst, bool restart) {
    bool moved;
    hexlowBeginEvent(inst);
    if (hexlowEventIteration(inst, FN_DO_STEP, &moved) != fmi2OK) return fmi2Error;
    hexlowEndEvent(inst);
    inst->s.inputsChanged = false;
    if (restart || moved) {
        inst->s.hNext = 0.0;
        inst->s.jacValid = false;
    }
    return fmi2OK;
}

/* Fixed-step RK4 from d->time to t1 in equal substeps no longer than the
 * internal step; stops early at the end of the first substep where an
 * indicator crossed (no location: the event is at the substep end). */
static fmi2Status integrateFixed(ModelInstance *inst, double t1, double span, bool *stateEvent) {
    ModelData *d = &inst->s.d;
    const double t0 = d->time;
    const double step = d->r[VR_INTERNAL_STEP];
    /* n substeps of equal length span/n (span = t1 - t0, passed as the communication step
     * itself where it is the whole step, so that no rounding of t1 - t0 enters); the 1e-9
     * keeps span = 2*step from becoming 3 substeps through rounding */
    double n_ = ceil(span / step - 1e-9);
    unsigned long n, j;
    *stateEvent = false;
    if (n_ < 1.0) n_ = 1.0;
    if (n_ > 1e12) {
        logError(inst, FN_DO_STEP ": the span %.16g needs %.16g substeps of %s = %.16g; refusing "
                 "(increase %s)", span, n_, modelRealInfo[VR_INTERNAL_STEP].name, step,
                 modelRealInfo[VR_INTERNAL_STEP].name);
        return fmi2Error;
    }
    n = (unsigned long)n_;
    for (j = 0; j < n; j++) {
        /* times from the span start, never by accumulation */
        const double dt_ = span / (double)n;
        const double ta = t0 + (double)j * dt_;
        const double tb = (j + 1 == n) ? t1 : t0 + (double)(j + 1) * dt_;
#if N_STATES > 0
        const double dt = dt_, tm = ta + 0.5 * dt;
        double *x0 = inst->rkX0;
        double (*k)[HEXLOW_DIM(N_STATES)] = inst->rkK;
        size_t i;
        getStates(d, x0);
        rhs(d, ta, x0, k[0]);
        for (i = 0; i < N_STATES; i++) inst->wsX[i] = x0[i] + 0.5 * dt * k[0][i];
        rhs(d, tm, inst->wsX, k[1]);
        for (i = 0; i < N_STATES; i++) inst->wsX[i] = x0[i] + 0.5 * dt * k[1][i];
        rhs(d, tm, inst->wsX, k[2]);
        for (i = 0; i < N_STATES; i++) inst->wsX[i] = x0[i] + dt * k[2][i];
        rhs(d, tb, inst->wsX, k[3]);
        for (i = 0; i < N_STATES; i++)
            inst->wsX[i] = x0[i] + dt / 6.0 * (k[0][i] + 2.0 * k[1][i] + 2.0 * k[2][i] + k[3][i]);
        if (!allFinite(inst->wsX, N_STATES)) {
            for (i = 0; i < N_STATES && isfinite(inst->wsX[i]); i++) {}
            logError(inst, FN_DO_STEP ": %s = %.16g is not finite at t = %.16g (fixed-step RK4, "
                     "substep of %.16g s)", modelRealInfo[modelStateVR[i]].name,
                     inst->wsX[i], tb, dt);
            return fmi2Error;
        }
        putStates(d, inst->wsX);
#else
        (void)ta;
#endif
        d->time = tb;
#if N_EVENT_INDICATORS > 0
        modelEvaluate(d);   /* the indicators at the substep end */
        modelEventIndicators(d, inst->zNew);
        noteSizes(d, inst->zNew);
        if (anyCrossed(d, inst->zNew)) {
            *stateEvent = true;
            return fmi2OK;
        }
#elif N_DELAYS > 0
        modelEvaluate(d);   /* the delayed expressions at the substep end */
#endif
        HX_DELAY_RECORD(d);
    }
    return fmi2OK;
}

#if N_STATES > 0
/* Scaled max norm of v: |v_i| / (atol*nominal_i + rtol*max(|x_i|, |y_i|)); NaN if any is
 * (the absolute tolerance of each state on its nominal's scale, as CVode's in fmpy). */
static double scaledNorm(const double v[], const double x[], const double y[], double rtol,
                         double atol) {
    double m = 0.0;
    size_t i;
    for (i = 0; i < N_STATES; i++) {
        double e = fabs(v[i]) / (atol * modelStateNominal[i] + rtol * fmax(fabs(x[i]), fabs(y[i])));
        if (!(e <= m)) m = e;
    }
    return m;
}

/* Newton's method on z - c - hd*f(tz, z) = 0 with the factored iteration matrix;
 * z holds the predictor on entry and the solution on exit.  False when it does
 * not converge (the caller then refreshes the Jacobian or shrinks the step).
 * The convergence test is CVODE's: a correction times the rate of convergence
 * seen so far (at most 1) below a twentieth of the tolerance.  A correction
 * that small is converged even where the rate is near 1: the iterates then
 * wander at the level of the right-hand side's rounding and kinks (a min/max
 * or a saturation without an event), far below the tolerance, and a test on
 * the rate alone rejected most steps of the monolithic flights there
 * (Flight60: 488 000 of 633 000 in its first 10 s).  Only a growing
 * correction (a rate over 2) is divergence, as in CVODE. */
static bool newton(ModelInstance *inst, double tz, double hd, const double c[], double z[],
                   const double x[], double rtol, double atol, double *rate) {
    ModelData *d = &inst->s.d;
    double *F = inst->wsF2, *dz = inst->wsDx;
    double previous = 0.0, crate = 1.0;
    size_t i;
    int it;
    *rate = 0.0;
    for (it = 0; it < 6; it++) {
        double norm;
        rhs(d, tz, z, F);
        for (i = 0; i < N_STATES; i++) dz[i] = -(z[i] - c[i] - hd * F[i]);
        luSolve(inst->wsW, inst->wsPivot, N_STATES, dz);
        for (i = 0; i < N_STATES; i++) z[i] += dz[i];
        norm = scaledNorm(dz, x, z, rtol, atol);
        if (!isfinite(norm)) return false;
        if (it > 0) {
            const double r = norm / previous;
            if (r > 2.0) return false;   /* diverging */
            crate = fmax(0.3 * crate, r);
            if (r > *rate) *rate = r;
        }
        if (norm * fmin(1.0, crate) <= 0.05) return true;
        previous = norm;
    }
    return false;
}

/* Where the end of an integration is this close to where it stands (relative to the time), it
 * is a sliver of rounding, not a step: 64 ulps. */
#define SLIVER (64.0 * DBL_EPSILON)

/* Adaptive TR-BDF2 from d->time to t1 (d evaluated at its time); stops at the
 * first located state event.  The Jacobian is computed at the start and kept
 * while Newton converges fast; the iteration matrix is refactored when h changes. */
static fmi2Status integrateAdaptive(ModelInstance *inst, double t1, bool *stateEvent) {
    ModelData *d = &inst->s.d;
    const size_t n = N_STATES;
    /* the error control holds each step's local error to a tenth of the tolerance: the global
     * error of an order-2 method over a run is then of the order of the tolerance itself, as
     * an importer's own variable-order solver (CVode) gives it in Model Exchange */
    const double rtol = 0.1 * relativeTolerance(inst), atol = rtol;
    /* the BDF2 stage: z2 - hd*f(z2) = a*z1 + b*x */
    const double a = 1.0 / (TRBDF_GAMMA * (2.0 - TRBDF_GAMMA));
    const double b = -(1.0 - TRBDF_GAMMA) * (1.0 - TRBDF_GAMMA) / (TRBDF_GAMMA * (2.0 - TRBDF_GAMMA));
    double *x = inst->rkX0, *f0 = inst->wsF0, *z1 = inst->rkK[0], *f1 = inst->rkK[1];
    double *z2 = inst->wsX, *f2 = inst->rkK[2], *c = inst->rkK[3], *est = inst->wsEst;
    double *W = inst->wsW;
    double t = d->time, h = inst->s.hNext, wHd = -1.0;
    bool fresh, rejectedLast = false;
    size_t i, j;

    *stateEvent = false;
    getStates(d, x);
    rhs(d, t, x, f0);
    fresh = !inst->s.jacValid;
    if (fresh) jacobian(inst, t, x, f0);   /* d is left perturbed: every stage evaluates first */
    /* a step that ended at an event an instant after another (a friction element that starts to
     * slide, then changes its mode as its velocity leaves zero) says nothing of the next one */
    if (h < 1e-10 * fmax(1.0, fabs(t))) h = 0.0;
    if (!(h > 0.0)) {   /* a first step from the size of x and f (Hairer, Norsett, Wanner) */
        double d0 = 0.0, d1 = 0.0;
        for (i = 0; i < n; i++) {
            double sc = atol * modelStateNominal[i] + rtol * fabs(x[i]);
            d0 = fmax(d0, fabs(x[i]) / sc);
            d1 = fmax(d1, fabs(f0[i]) / sc);
        }
        h = (d0 < 1e-5 || d1 < 1e-5) ? 1e-6 : 0.01 * d0 / d1;
        /* states near zero with a large derivative (a velocity leaving zero) would give a step
         * near the floor below; the error control shrinks one that is too large */
        h = fmin(fmax(h, 1e-9 * fmax(1.0, fabs(t))), 1e-3);
    }
    while (t < t1) {
        bool last, sliver = false;
        double err = 0.0, rate = 0.0;
        for (;;) {   /* attempts at a step from t */
            double hd, remaining = t1 - t;
            bool ok;
            if (remaining <= SLIVER * fmax(fabs(t), fabs(t1))) {
                /* a few rounding errors short of the end (a time event or communication point
                 * computed apart from where the last step ended): no step of the method fits,
                 * and explicit Euler over it is exact to rounding */
                for (i = 0; i < n; i++) z2[i] = x[i] + remaining * f0[i];
                last = sliver = true;
                break;
            }
            last = h >= remaining * (1.0 - 1e-12);
            if (last) h = remaining;
            else if (h > 0.5 * remaining && h < remaining) h = 0.5 * remaining;  /* no sliver */
            if (h < 1e-14 * fmax(1.0, fabs(t))) {
                logError(inst, FN_DO_STEP ": the adaptive integrator's step fell to %.3g s at "
                         "t = %.16g (the model may be discontinuous without an event there, or "
                         "stiffer than it can follow)", h, t);
                return fmi2Error;
            }
            hd = h * TRBDF_D;
            if (hd != wHd) {
                for (j = 0; j < n; j++)
                    for (i = 0; i < n; i++)
                        W[i + j * n] = (i == j ? 1.0 : 0.0) - hd * inst->s.jac[i + j * n];
                wHd = luFactor(W, inst->wsPivot, n) ? hd : -2.0;
            }
            ok = wHd == hd;
            if (ok) {   /* trapezoidal stage to t + g*h */
                for (i = 0; i < n; i++) {
                    z1[i] = x[i] + TRBDF_GAMMA * h * f0[i];
                    c[i] = x[i] + hd * f0[i];
                }
                ok = newton(inst, t + TRBDF_GAMMA * h, hd, c, z1, x, rtol, atol, &rate);
            }
            if (ok) {   /* BDF2 stage to t + h */
                for (i = 0; i < n; i++) {
                    f1[i] = (z1[i] - c[i]) / hd;   /* f(z1), from the stage equation */
                    c[i] = a * z1[i] + b * x[i];
                    z2[i] = z1[i] + (1.0 - TRBDF_GAMMA) * h * f1[i];
                }
                ok = newton(inst, last ? t1 : t + h, hd, c, z2, x, rtol, atol, &rate);
            }
            if (!ok) {
                inst->s.nRejectedSteps++;
                if (!fresh) {   /* first a Jacobian here, then smaller steps */
                    jacobian(inst, t, x, f0);
                    fresh = true;
                    wHd = -1.0;
                } else {
                    h *= 0.25;
                }
                rejectedLast = true;
                continue;
            }
            for (i = 0; i < n; i++) {
                f2[i] = (z2[i] - c[i]) / hd;
                est[i] = 2.0 * TRBDF_C * h * (f0[i] / TRBDF_GAMMA
                                              - f1[i] / (TRBDF_GAMMA * (1.0 - TRBDF_GAMMA))
                                              + f2[i] / (1.0 - TRBDF_GAMMA));
            }
            luSolve(W, inst->wsPivot, n, est);   /* filtered, for the stiff components */
            err = scaledNorm(est, x, z2, rtol, atol);
            if (err <= 1.0) break;
            inst->s.nRejectedSteps++;
            h *= isfinite(err) ? fmax(0.2, 0.9 * pow(err, -1.0 / 3.0)) : 0.2;
            rejectedLast = true;
        }
        inst->s.nIntegratorSteps++;
        {
            const double tNew = last ? t1 : t + h;
            rhs(d, tNew, z2, f2);   /* d at (tNew, z2), evaluated; f there for the next step */
#if N_EVENT_INDICATORS > 0
            modelEventIndicators(d, inst->zNew);
            noteSizes(d, inst->zNew);
            if (anyCrossed(d, inst->zNew)) {
                Segment g;
                g.inst = inst; g.t0 = t; g.t1 = tNew;
                g.x = x; g.f0 = f0; g.x1 = z2; g.f1 = f2; g.h = tNew - t; g.buf = inst->wsF1;
                (void)locate(&g);
                logDebug(inst, FN_DO_STEP ": state event located at t = %.16g", d->time);
                *stateEvent = true;
                inst->s.hNext = h;
                return fmi2OK;
            }
#endif
            HX_DELAY_RECORD(d);   /* an accepted step without an event: a sample of each delay */
            t = tNew;
            memcpy(x, z2, sizeof(double) * n);
            memcpy(f0, f2, sizeof(double) * n);
            fresh = false;
            /* the next step: order 2, error estimate of order 3; no growth right after a rejection */
            if (!sliver) h *= err > 0.0 ? fmin(rejectedLast ? 1.0 : 4.0, 0.9 * pow(err, -1.0 / 3.0)) : 4.0;
            rejectedLast = false;
            if (rate > 0.3 && t < t1) {   /* Newton slowed down: the Jacobian is out of date */
                jacobian(inst, t, x, f0);
                fresh = true;
                wHd = -1.0;
            }
            if (!last) inst->s.hNext = h;
            else if (h > inst->s.hNext) inst->s.hNext = h;
        }
    }
    return fmi2OK;   /* d holds (t1, x), evaluated */
}
#endif

#if N_SAMPLES > 0
/* With clocks: the sample() whose tick is due now (its next instant is the current time), or -1. */
static int dueClock(const ModelInstance *inst) {
    const ModelData *d = &inst->s.d;
    int j;
    for (j = 0; j < N_SAMPLES; j++)
        if (sampleNext(d, (size_t)j) <= d->time + sameInstant(d->time)) return j;
    return -1;
}
#endif

fmi2Status hexlowDoStep(ModelInstance *inst, double tc, double h) {
    bool pending;
    double reached;
    fmi2Status status = hexlowStep(inst, tc, h, StepThroughEvents, &pending, &reached);
    if (status == fmi2OK && inst->s.terminateRequested) {
        /* terminate(): the step ends at it, and the master stops there (FMI 2.0, 4.2.3:
         * fmi2Discard, and fmi2GetBooleanStatus(fmi2Terminated) says why) */
        logEvent(inst, "fmi2DoStep: terminate() at t = %.16g", reached);
        inst->s.state = StepFailed;
        return fmi2Discard;
    }
    return status;
}

fmi2Status hexlowStep(ModelInstance *inst, double tc, double h, StepEvents mode,
                      bool *eventPending, double *reached) {
    ModelData *d = &inst->s.d;
    const double tEnd = tc + h;
    const bool fixed = fixedStep(inst);
    double step = d->r[VR_INTERNAL_STEP];
    double tFinal = tEnd;   /* where the step ends: tEnd, or the event it returns at */
    fmi2Status status;
#if N_STATES > 0
    double *xStart = inst->rkXStart;
#endif

    *eventPending = false;
    *reached = tc;

    if (inst->s.terminateRequested) {
        logError(inst, FN_DO_STEP ": the model called terminate() at t = %.16g; no step after it",
                 d->time);
        return fmi2Discard;
    }
    if (fixed && (!isfinite(step) || step <= 0.0)) {
        logError(inst, FN_DO_STEP ": %s = %.16g must be a positive finite step size",
                 modelRealInfo[VR_INTERNAL_STEP].name, step);
        return fmi2Error;
    }
    logDebug(inst, FN_DO_STEP ": t = %.16g, h = %.16g (%s)", tc, h,
             fixed ? "fixed-step RK4" : "adaptive TR-BDF2");
#if N_STATES > 0
    getStates(d, xStart);
#endif
    /* Inputs that changed at this communication point may switch relations:
     * an event there (a model without relations or when clauses needs none). */
#if MODEL_HAS_EVENTS && (N_RELATIONS > 0 || N_WHEN_CONDITIONS > 0)
    if (inst->s.inputsChanged) {
        bool moved;
        if (inputsChangedEvent(inst, FN_DO_STEP, &moved) != fmi2OK) goto failed;
    }
#endif
    inst->s.inputsChanged = false;
    inst->s.discreteInputsChanged = false;
    d->time = tc;

    while (d->time < tEnd) {
        double tNext = hexlowNextEventTime(inst);
        bool timeEvent = tNext <= tEnd + sameInstant(tEnd);
        double tStop = timeEvent ? fmin(tNext, tEnd) : tEnd;
        bool stateEvent = false;
        if (timeEvent && tNext > tEnd) tStop = tEnd;
        if (tStop - d->time > 0.0) {
            const double span = (d->time == tc && tStop == tEnd) ? h : tStop - d->time;
            d->eventMode = 0;
#if N_STATES > 0
            if (fixed) status = integrateFixed(inst, tStop, span, &stateEvent);
            else status = integrateAdaptive(inst, tStop, &stateEvent);
#else
            status = integrateFixed(inst, tStop, span, &stateEvent);
#endif
            if (status != fmi2OK) goto failed;
        }
        if (!stateEvent) d->time = tStop;
        if (stateEvent || (timeEvent && d->time >= tStop)) {
#if N_SAMPLES > 0
            /* with clocks, a tick is the importer's to handle, in its Event Mode (fmi3SetClock) */
            const int tick = inst->clocked && !stateEvent ? dueClock(inst) : -1;
#else
            const int tick = -1;
#endif
            if (tick >= 0 && mode != ReturnAtEvent && d->time < tEnd - sameInstant(tEnd)) {
                logError(inst, FN_DO_STEP ": the clock of sample(%.16g, %.16g) ticks at t = %.16g, "
                         "inside the step from %.16g to %.16g: with clocks, the communication "
                         "points must include their ticks (or early return be allowed)",
                         d->sampleStart[tick], d->sampleInterval[tick], d->time, tc, tEnd);
                goto failed;
            }
            if (mode == ReturnAtEvent || tick >= 0) {   /* left for the importer's Event Mode */
                *eventPending = true;
                tFinal = d->time;
                break;
            }
            if (handleEvent(inst, true) != fmi2OK) goto failed;
            if (mode == ReturnAfterEvent || (inst->s.terminateRequested && mode != StepThroughEvents)) {
                tFinal = d->time;
                break;
            }
        } else {
            break;
        }
        if (inst->s.terminateRequested) {   /* terminate() at this event: the step ends here */
            tFinal = d->time;
            break;
        }
    }

    d->time = tFinal;
    d->eventMode = 0;
    /* Outputs must belong to the new time, and are checked there. */
    status = hexlowEvaluate(inst, FN_DO_STEP);
    if (status != fmi2OK) return status;
    HX_DELAY_RECORD(d);
    inst->s.nSteps++;
    inst->s.lastSuccessfulTime = tFinal;
    *reached = tFinal;
    return fmi2OK;

failed:
    /* Leave the values of the last communication point readable. */
#if N_STATES > 0
    putStates(d, xStart);
#endif
    d->time = tc;
    d->eventMode = 0;
    modelEvaluate(d);
    inst->s.isDirtyValues = false;
    inst->s.state = Error;
    return fmi2Error;
}
