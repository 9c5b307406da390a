/* fmi2Functions.c -- the FMI 2.0 API of every HexLow FMU (Model Exchange and
 * Co-Simulation in one shared library, standard unprefixed names).
 *
 * This layer enforces the FMI 2.0 state machine and validates arguments; the
 * work is done in cosimulation.c and the generated model.c.  A call that is
 * rejected here (wrong state, bad argument, value out of range) changes
 * nothing and leaves the instance in its state; an error while computing
 * (non-finite result, failed model assertion) moves the instance to Error,
 * from where fmi2Reset or fmi2SetFMUstate recover. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "fmi2Functions.h"
#include "model.h"
#include "cosimulation.h"

/* ------------------------------------------------------------------------- */
/* States in which each function may be called (FMI 2.0 spec, tables in      */
/* 3.2.3 for Model Exchange and 4.2.4 for Co-Simulation, merged: the ME-only  */
/* and CS-only states never meet in one instance).                           */
/* ------------------------------------------------------------------------- */

#define ANY_LIVE (Instantiated | InitializationMode | EventMode | ContinuousTimeMode \
                  | StepComplete | StepFailed | StepCanceled | Terminated | Error)
#define READABLE (InitializationMode | EventMode | ContinuousTimeMode \
                  | StepComplete | StepFailed | StepCanceled | Terminated | Error)

#define MASK_fmi2SetDebugLogging          (ANY_LIVE | StepInProgress)
#define MASK_fmi2SetupExperiment          Instantiated
#define MASK_fmi2EnterInitializationMode  Instantiated
#define MASK_fmi2ExitInitializationMode   InitializationMode
#define MASK_fmi2Terminate                (EventMode | ContinuousTimeMode | StepComplete | StepFailed)
#define MASK_fmi2Reset                    ANY_LIVE
#define MASK_fmi2GetReal                  READABLE
#define MASK_fmi2GetInteger               READABLE
#define MASK_fmi2GetBoolean               READABLE
#define MASK_fmi2GetString                READABLE
/* Per-variable restrictions come on top, see settable(). */
#define MASK_fmi2SetReal                  (Instantiated | InitializationMode | EventMode \
                                           | ContinuousTimeMode | StepComplete)
#define MASK_fmi2SetInteger               (Instantiated | InitializationMode | EventMode | StepComplete)
#define MASK_fmi2SetBoolean               MASK_fmi2SetInteger
#define MASK_fmi2SetString                MASK_fmi2SetInteger
#define MASK_fmi2GetFMUstate              ANY_LIVE
#define MASK_fmi2SetFMUstate              ANY_LIVE
#define MASK_fmi2FreeFMUstate             ANY_LIVE
#define MASK_fmi2SerializedFMUstateSize   ANY_LIVE
#define MASK_fmi2SerializeFMUstate        ANY_LIVE
#define MASK_fmi2DeSerializeFMUstate      ANY_LIVE
#define MASK_fmi2GetDirectionalDerivative READABLE

/* Model Exchange */
#define MASK_fmi2EnterEventMode           (EventMode | ContinuousTimeMode)
#define MASK_fmi2NewDiscreteStates        EventMode
#define MASK_fmi2EnterContinuousTimeMode  EventMode
#define MASK_fmi2CompletedIntegratorStep  ContinuousTimeMode
#define MASK_fmi2SetTime                  (EventMode | ContinuousTimeMode)
#define MASK_fmi2SetContinuousStates      ContinuousTimeMode
#define MASK_fmi2GetEventIndicators       (InitializationMode | EventMode | ContinuousTimeMode \
                                           | Terminated | Error)
#define MASK_fmi2GetContinuousStates      MASK_fmi2GetEventIndicators
#define MASK_fmi2GetDerivatives           (EventMode | ContinuousTimeMode | Terminated | Error)
#define MASK_fmi2GetNominalsOfContinuousStates (Instantiated | EventMode | ContinuousTimeMode \
                                                | Terminated | Error)

/* Co-Simulation */
#define MASK_fmi2SetRealInputDerivatives  (Instantiated | InitializationMode | StepComplete)
#define MASK_fmi2GetRealOutputDerivatives (StepComplete | StepFailed | StepCanceled | Terminated | Error)
#define MASK_fmi2DoStep                   StepComplete
#define MASK_fmi2CancelStep               StepInProgress   /* never reached: no asynchronous steps */
#define MASK_fmi2GetStatus                (StepComplete | StepInProgress | StepFailed | Terminated)
#define MASK_fmi2GetRealStatus            MASK_fmi2GetStatus
#define MASK_fmi2GetIntegerStatus         MASK_fmi2GetStatus
#define MASK_fmi2GetBooleanStatus         MASK_fmi2GetStatus
#define MASK_fmi2GetStringStatus          MASK_fmi2GetStatus

/* Which interface types may call a function. */
#define FOR_ME   1
#define FOR_CS   2
#define FOR_BOTH (FOR_ME | FOR_CS)

static const char *typeName(fmi2Type t) {
    return t == fmi2ModelExchange ? "ModelExchange" : "CoSimulation";
}

/* The gate every instance function passes first.  A NULL instance has no
 * logger to report to, so it is only answered with fmi2Error. */
static bool callAllowed(ModelInstance *inst, const char *fn, int mask, int types) {
    if (!inst) return false;
    if (!(types & (inst->type == fmi2ModelExchange ? FOR_ME : FOR_CS))) {
        logError(inst, "%s: not available for a %s instance", fn, typeName(inst->type));
        return false;
    }
    if (!(inst->s.state & mask)) {
        logError(inst, "%s: illegal call sequence: called in state %s", fn,
                 hexlowStateName(inst->s.state));
        return false;
    }
    return true;
}

#define BEGIN(fn, types)                                              \
    ModelInstance *inst = (ModelInstance *)c;                         \
    if (!callAllowed(inst, #fn, MASK_##fn, (types))) return fmi2Error

static bool nullArg(ModelInstance *inst, const char *fn, const char *arg, const void *p) {
    if (p) return false;
    logError(inst, "%s: argument %s is NULL", fn, arg);
    return true;
}

/* vr[] and value[] must be valid when nvr > 0. */
#define CHECK_ARRAYS(fn)                                                              \
    if (nvr > 0 && (nullArg(inst, #fn, "vr[]", vr) || nullArg(inst, #fn, "value[]", value))) \
        return fmi2Error

static bool vrOutOfRange(ModelInstance *inst, const char *fn, const char *type,
                         fmi2ValueReference vr, size_t n) {
    if (vr < n) return false;
    if (n == 0)
        logError(inst, "%s: value reference %u is out of range: there are no %s variables",
                 fn, (unsigned)vr, type);
    else
        logError(inst, "%s: value reference %u is out of range (%s value references are 0..%u)",
                 fn, (unsigned)vr, type, (unsigned)(n - 1));
    return true;
}

/* Size checks of the ME vector functions. */
static bool wrongSize(ModelInstance *inst, const char *fn, const char *arg,
                      size_t given, size_t expected) {
    if (given == expected) return false;
    logError(inst, "%s: %s = %zu, expected %zu", fn, arg, given, expected);
    return true;
}

/* ------------------------------------------------------------------------- */
/* Inquiry, instantiation, logging                                            */
/* ------------------------------------------------------------------------- */

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }

const char *fmi2GetVersion(void) { return fmi2Version; }

/* The live instances of this library (linked through nextLive), so that fmi2FreeInstance frees
 * only what fmi2Instantiate made and did not free yet.  A spin lock guards the list against
 * instances made and freed on several threads at once. */
static ModelInstance *liveInstances = NULL;
#if defined(__GNUC__)
static volatile int liveLock = 0;
static void lockLive(void) { while (__sync_lock_test_and_set(&liveLock, 1)) {} }
static void unlockLive(void) { __sync_lock_release(&liveLock); }
#else
static void lockLive(void) {}
static void unlockLive(void) {}
#endif

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation,
                              const fmi2CallbackFunctions *functions,
                              fmi2Boolean visible, fmi2Boolean loggingOn) {
    ModelInstance *inst;
    (void)fmuResourceLocation;   /* HexLow FMUs have no resources */
    (void)visible;
    inst = hexlowCreateInstance(instanceName, fmuType, fmuGUID, functions, loggingOn);
    if (inst) {
        lockLive();
        inst->nextLive = liveInstances;
        liveInstances = inst;
        unlockLive();
    }
    return inst;
}

void fmi2FreeInstance(fmi2Component c) {
    /* Allowed in every state: refusing would only leak the instance.  Only a live instance of
     * this library is freed: a second fmi2FreeInstance of the same one, or a pointer it never
     * made, is a no-op instead of a double free.  The FMU states it still owns go with it. */
    ModelInstance *inst = (ModelInstance *)c, *p, *previous = NULL;
    if (!inst) return;
    lockLive();
    for (p = liveInstances; p && p != inst; p = (ModelInstance *)p->nextLive) previous = p;
    if (p) {
        if (previous) previous->nextLive = p->nextLive;
        else liveInstances = (ModelInstance *)p->nextLive;
    }
    unlockLive();
    if (!p) return;
    hexlowFreeAllFMUstates(inst);
    hexlowFreeInstance(inst);
}

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t nCategories,
                               const fmi2String categories[]) {
    BEGIN(fmi2SetDebugLogging, FOR_BOTH);
    return hexlowSetDebugLogging(inst, loggingOn, nCategories, categories);
}

/* ------------------------------------------------------------------------- */
/* Initialisation, termination, reset                                         */
/* ------------------------------------------------------------------------- */

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                               fmi2Real startTime, fmi2Boolean stopTimeDefined,
                               fmi2Real stopTime) {
    BEGIN(fmi2SetupExperiment, FOR_BOTH);
    if (!isfinite(startTime)) {
        logError(inst, "fmi2SetupExperiment: startTime = %.16g is not finite", startTime);
        return fmi2Error;
    }
    if (stopTimeDefined && !(stopTime >= startTime)) {
        logError(inst, "fmi2SetupExperiment: stopTime = %.16g is before startTime = %.16g",
                 stopTime, startTime);
        return fmi2Error;
    }
    /* The tolerance is the adaptive CS integrator's (relative and absolute);
     * without one it uses the experiment's (DEFAULT_TOLERANCE). */
    inst->s.toleranceDefined = toleranceDefined != fmi2False;
    inst->s.tolerance = inst->s.toleranceDefined ? tolerance : 0.0;
    inst->s.startTime = startTime;
    inst->s.stopTimeDefined = stopTimeDefined != fmi2False;
    inst->s.stopTime = inst->s.stopTimeDefined ? stopTime : 0.0;
    inst->s.d.time = startTime;
    inst->s.lastSuccessfulTime = startTime;
    inst->s.isDirtyValues = true;
    return fmi2OK;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
    BEGIN(fmi2EnterInitializationMode, FOR_BOTH);
    modelCalculateParameters(&inst->s.d);
    if (inst->s.d.functionFailed) {   /* a function (an external object's constructor) failed */
        hexlowRunModelCheck(inst, "fmi2EnterInitializationMode");
        inst->s.state = Error;
        return fmi2Error;
    }
    /* relations are evaluated during initialization, and initial() is true */
    inst->s.d.eventMode = 1;
    inst->s.d.isInitial = 1;
    inst->s.state = InitializationMode;
    inst->s.isDirtyValues = true;
    return fmi2OK;
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    fmi2Status status;
    BEGIN(fmi2ExitInitializationMode, FOR_BOTH);
    /* Still in InitializationMode here, so the passes recalculate the
     * parameters first: values set during initialisation count. */
    status = hexlowInitialize(inst, "fmi2ExitInitializationMode");
    if (status != fmi2OK) return status;
    inst->s.lastSuccessfulTime = inst->s.d.time;
    /* The start time is an event instant (samples at t0, when-clauses on
     * values that initialization set): ME leaves it to the importer's
     * fmi2NewDiscreteStates, as FMI 2.0 prescribes; CS handles it here. */
    hexlowBeginEvent(inst);
    inst->statesChangedInEvent = false;
    if (inst->type == fmi2ModelExchange) {
        inst->s.state = EventMode;
    } else {
        bool moved;
        inst->s.state = StepComplete;
        if (hexlowEventIteration(inst, "fmi2ExitInitializationMode", &moved) != fmi2OK)
            return fmi2Error;
        hexlowEndEvent(inst);
    }
    logEvent(inst, "fmi2ExitInitializationMode: initialized at t = %.16g", inst->s.d.time);
    return fmi2OK;
}

fmi2Status fmi2Terminate(fmi2Component c) {
    BEGIN(fmi2Terminate, FOR_BOTH);
    logEvent(inst, "fmi2Terminate at t = %.16g: %llu events; CS integrator: %llu steps, %llu "
             "rejected, %llu Jacobians", inst->s.d.time, (unsigned long long)inst->s.nEvents,
             (unsigned long long)inst->s.nIntegratorSteps,
             (unsigned long long)inst->s.nRejectedSteps, (unsigned long long)inst->s.nJacobians);
    inst->s.state = Terminated;
    return fmi2OK;
}

fmi2Status fmi2Reset(fmi2Component c) {
    BEGIN(fmi2Reset, FOR_BOTH);
    hexlowResetInstance(inst);   /* logging settings are kept */
    return fmi2OK;
}

/* ------------------------------------------------------------------------- */
/* Getters                                                                    */
/* ------------------------------------------------------------------------- */

/* fmi2GetReal, fmi2GetInteger, fmi2GetBoolean: the same checks, then a copy out
 * of the type's array. */
#define AS_IS(x)      (x)
#define AS_BOOLEAN(x) ((x) ? fmi2True : fmi2False)   /* exactly 0/1 */

#define DEFINE_GETTER(T, N, array, convert)                                              \
    fmi2Status fmi2Get##T(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,    \
                          fmi2##T value[]) {                                             \
        size_t k;                                                                        \
        fmi2Status status = fmi2OK;                                                      \
        BEGIN(fmi2Get##T, FOR_BOTH);                                                     \
        CHECK_ARRAYS(fmi2Get##T);                                                        \
        for (k = 0; k < nvr; k++)                                                        \
            if (vrOutOfRange(inst, "fmi2Get" #T, #T, vr[k], N)) return fmi2Error;        \
        if (nvr > 0) status = hexlowEnsureEvaluated(inst, "fmi2Get" #T);                \
        if (status > fmi2Warning) return fmi2Error;                                      \
        for (k = 0; k < nvr; k++) value[k] = convert(inst->s.d.array[vr[k]]);            \
        return status;                                                                   \
    }

DEFINE_GETTER(Real, N_REAL_VARIABLES, r, AS_IS)
DEFINE_GETTER(Integer, N_INTEGER_VARIABLES, i, AS_IS)
DEFINE_GETTER(Boolean, N_BOOLEAN_VARIABLES, b, AS_BOOLEAN)

fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                         fmi2String value[]) {
    BEGIN(fmi2GetString, FOR_BOTH);
    CHECK_ARRAYS(fmi2GetString);
    if (nvr > 0) {   /* there are no String variables: every reference is out of range */
        vrOutOfRange(inst, "fmi2GetString", "String", vr[0], 0);
        return fmi2Error;
    }
    return fmi2OK;
}

/* ------------------------------------------------------------------------- */
/* Setters                                                                    */
/* ------------------------------------------------------------------------- */

static bool isStateVR(fmi2ValueReference vr) {
#if N_STATES > 0   /* guarded: k < 0 would trip -Wtype-limits */
    size_t k;
    for (k = 0; k < N_STATES; k++)
        if (modelStateVR[k] == vr) return true;
#else
    (void)vr;
#endif
    return false;
}

/* May variable `v` be set in the current state?  (FMI 2.0 spec 3.2.3 / 4.2.4,
 * conditions on fmi2SetXXX.)  "Has a start value that may be set" means a
 * parameter, an input, or a continuous state with initial exact or approx. */
static bool settable(ModelInstance *inst, const char *fn, const VariableInfo *v, bool isState) {
    int allowed = 0;
    const char *never = NULL;

    if (v->variability == VariabilityConstant) never = "it is a constant";
    else if (v->causality == CausalityCalculatedParameter) never = "it is a calculated parameter";
    else if (v->causality == CausalityParameter)
        allowed = v->variability == VariabilityTunable
                      ? (Instantiated | InitializationMode | EventMode | StepComplete)
                      : (Instantiated | InitializationMode);
    else if (v->causality == CausalityInput)
        allowed = Instantiated | InitializationMode | EventMode | StepComplete
                  | (v->variability == VariabilityContinuous ? ContinuousTimeMode : 0);
    else if (isState && v->initial == InitialCalculated)
        never = "its start value is calculated from parameters (initial=\"calculated\")";
    else if (isState)
        allowed = Instantiated | InitializationMode;   /* start value of a state */
    else
        never = "it is computed by the model";

    if (never) {
        logError(inst, "%s: cannot set %s (causality %s, variability %s): %s", fn, v->name,
                 hexlowCausalityName(v->causality), hexlowVariabilityName(v->variability), never);
        return false;
    }
    if (!(inst->s.state & allowed)) {
        logError(inst, "%s: cannot set %s (causality %s, variability %s) in state %s", fn,
                 v->name, hexlowCausalityName(v->causality),
                 hexlowVariabilityName(v->variability), hexlowStateName(inst->s.state));
        return false;
    }
    return true;
}

/* Finite and within [min, max]; otherwise logged and refused. */
static bool acceptable(ModelInstance *inst, const char *fn, const VariableInfo *v, double x) {
    if (!isfinite(x)) {
        logError(inst, "%s: %s = %.16g is not finite; value not set", fn, v->name, x);
        return false;
    }
    if (x < v->min || x > v->max) {
        logError(inst, "%s: %s = %.16g is outside [%.16g, %.16g]; value not set", fn, v->name,
                 x, v->min, v->max);
        return false;
    }
    return true;
}

static bool notAState(fmi2ValueReference vr) {
    (void)vr;
    return false;
}

/* fmi2SetReal, fmi2SetInteger, fmi2SetBoolean validate the whole call before
 * storing anything, so a refused call leaves every value as it was.  Only
 * Reals can be states; any non-zero Boolean is stored as fmi2True. */
#define DEFINE_SETTER(T, N, array, info, isState, convert, discrete)                     \
    fmi2Status fmi2Set##T(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,    \
                          const fmi2##T value[]) {                                       \
        size_t k;                                                                        \
        BEGIN(fmi2Set##T, FOR_BOTH);                                                     \
        CHECK_ARRAYS(fmi2Set##T);                                                        \
        for (k = 0; k < nvr; k++)                                                        \
            if (vrOutOfRange(inst, "fmi2Set" #T, #T, vr[k], N)                           \
                || !settable(inst, "fmi2Set" #T, &info[vr[k]], isState(vr[k]))           \
                || !acceptable(inst, "fmi2Set" #T, &info[vr[k]], (double)value[k]))      \
                return fmi2Error;                                                        \
        for (k = 0; k < nvr; k++) {                                                      \
            if (info[vr[k]].causality == CausalityInput                                  \
                && inst->s.d.array[vr[k]] != convert(value[k])) {                        \
                inst->s.inputsChanged = true;                                            \
                if (discrete) inst->s.discreteInputsChanged = true;                      \
            }                                                                            \
            inst->s.d.array[vr[k]] = convert(value[k]);                                  \
        }                                                                                \
        if (nvr > 0) inst->s.isDirtyValues = true;                                       \
        return fmi2OK;                                                                   \
    }

DEFINE_SETTER(Real, N_REAL_VARIABLES, r, modelRealInfo, isStateVR, AS_IS, false)
DEFINE_SETTER(Integer, N_INTEGER_VARIABLES, i, modelIntegerInfo, notAState, AS_IS, true)
DEFINE_SETTER(Boolean, N_BOOLEAN_VARIABLES, b, modelBooleanInfo, notAState, AS_BOOLEAN, true)

fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                         const fmi2String value[]) {
    BEGIN(fmi2SetString, FOR_BOTH);
    CHECK_ARRAYS(fmi2SetString);
    if (nvr > 0) {   /* there are no String variables: every reference is out of range */
        vrOutOfRange(inst, "fmi2SetString", "String", vr[0], 0);
        return fmi2Error;
    }
    return fmi2OK;
}

/* ------------------------------------------------------------------------- */
/* FMU states                                                                 */
/* ------------------------------------------------------------------------- */

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *FMUstate) {
    BEGIN(fmi2GetFMUstate, FOR_BOTH);
    if (nullArg(inst, "fmi2GetFMUstate", "FMUstate", FMUstate)) return fmi2Error;
    return hexlowGetFMUstate(inst, FMUstate);
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate FMUstate) {
    BEGIN(fmi2SetFMUstate, FOR_BOTH);
    return hexlowSetFMUstate(inst, FMUstate);
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *FMUstate) {
    BEGIN(fmi2FreeFMUstate, FOR_BOTH);
    if (nullArg(inst, "fmi2FreeFMUstate", "FMUstate", FMUstate)) return fmi2Error;
    return hexlowFreeFMUstate(inst, FMUstate);
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate FMUstate, size_t *size) {
    BEGIN(fmi2SerializedFMUstateSize, FOR_BOTH);
    if (nullArg(inst, "fmi2SerializedFMUstateSize", "FMUstate", FMUstate)
        || nullArg(inst, "fmi2SerializedFMUstateSize", "size", size))
        return fmi2Error;
    *size = hexlowSerializedSize();
    return fmi2OK;
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate FMUstate,
                                 fmi2Byte serializedState[], size_t size) {
    BEGIN(fmi2SerializeFMUstate, FOR_BOTH);
    if (nullArg(inst, "fmi2SerializeFMUstate", "serializedState", serializedState))
        return fmi2Error;
    return hexlowSerializeFMUstate(inst, FMUstate, serializedState, size);
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte serializedState[], size_t size,
                                   fmi2FMUstate *FMUstate) {
    BEGIN(fmi2DeSerializeFMUstate, FOR_BOTH);
    if (nullArg(inst, "fmi2DeSerializeFMUstate", "serializedState", serializedState)
        || nullArg(inst, "fmi2DeSerializeFMUstate", "FMUstate", FMUstate))
        return fmi2Error;
    return hexlowDeSerializeFMUstate(inst, serializedState, size, FMUstate);
}

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference vUnknown_ref[],
                                        size_t nUnknown, const fmi2ValueReference vKnown_ref[],
                                        size_t nKnown, const fmi2Real dvKnown[],
                                        fmi2Real dvUnknown[]) {
    (void)vUnknown_ref; (void)nUnknown; (void)vKnown_ref; (void)nKnown;
    (void)dvKnown; (void)dvUnknown;
    BEGIN(fmi2GetDirectionalDerivative, FOR_BOTH);
    logError(inst, "fmi2GetDirectionalDerivative: not supported "
             "(providesDirectionalDerivative is false)");
    return fmi2Error;
}

/* ------------------------------------------------------------------------- */
/* Model Exchange                                                             */
/* ------------------------------------------------------------------------- */

fmi2Status fmi2EnterEventMode(fmi2Component c) {
    BEGIN(fmi2EnterEventMode, FOR_ME);
    if (inst->s.state == ContinuousTimeMode) {
        hexlowBeginEvent(inst);
        inst->statesChangedInEvent = false;
    }
    inst->s.state = EventMode;
    logEvent(inst, "fmi2EnterEventMode: event mode at t = %.16g", inst->s.d.time);
    return fmi2OK;
}

fmi2Status fmi2NewDiscreteStates(fmi2Component c, fmi2EventInfo *eventInfo) {
    BEGIN(fmi2NewDiscreteStates, FOR_ME);
    if (nullArg(inst, "fmi2NewDiscreteStates", "eventInfo", eventInfo)) return fmi2Error;
    {
        /* One pass of the event iteration per call; the importer calls again while
         * newDiscreteStatesNeeded.  A reinit() anywhere in this event is reported
         * in every later call of it, as importers read the flag of the last one. */
        bool changed, moved;
        double next;
        if (hexlowEventPass(inst, "fmi2NewDiscreteStates", &changed, &moved) != fmi2OK)
            return fmi2Error;
        /* Also where only discrete variables changed: the right-hand side then jumps, and an
         * importer that keeps its integrator's history across the event (fmusim with CVODE
         * does, unless told the states changed) steps on with a stale one. */
        inst->statesChangedInEvent = inst->statesChangedInEvent || moved || changed;
        next = hexlowNextEventTime(inst);
        eventInfo->newDiscreteStatesNeeded = changed ? fmi2True : fmi2False;
        eventInfo->terminateSimulation = inst->s.terminateRequested ? fmi2True : fmi2False;
        eventInfo->nominalsOfContinuousStatesChanged = fmi2False;
        eventInfo->valuesOfContinuousStatesChanged = inst->statesChangedInEvent ? fmi2True : fmi2False;
        eventInfo->nextEventTimeDefined = isfinite(next) ? fmi2True : fmi2False;
        eventInfo->nextEventTime = isfinite(next) ? next : 0.0;
        if (moved) logEvent(inst, "fmi2NewDiscreteStates: states reinitialized at t = %.16g",
                            inst->s.d.time);
    }
    return fmi2OK;
}

fmi2Status fmi2EnterContinuousTimeMode(fmi2Component c) {
    BEGIN(fmi2EnterContinuousTimeMode, FOR_ME);
    hexlowEndEvent(inst);   /* relations freeze; samples move on */
    inst->s.state = ContinuousTimeMode;
    return fmi2OK;
}

fmi2Status fmi2CompletedIntegratorStep(fmi2Component c, fmi2Boolean noSetFMUStatePriorToCurrentPoint,
                                       fmi2Boolean *enterEventMode, fmi2Boolean *terminateSimulation) {
    (void)noSetFMUStatePriorToCurrentPoint;
    BEGIN(fmi2CompletedIntegratorStep, FOR_ME);
    if (nullArg(inst, "fmi2CompletedIntegratorStep", "enterEventMode", enterEventMode)
        || nullArg(inst, "fmi2CompletedIntegratorStep", "terminateSimulation", terminateSimulation))
        return fmi2Error;
    *enterEventMode = fmi2False;
    *terminateSimulation = fmi2False;
    /* An accepted step is where model assertions are checked in ME, and where each delay()
     * takes a sample. */
    if (hexlowEnsureEvaluated(inst, "fmi2CompletedIntegratorStep") != fmi2OK)
        return hexlowFailedStep(inst, "fmi2CompletedIntegratorStep");
#if N_DELAYS > 0
    HX_DELAY_RECORD(&inst->s.d);
#endif
    /* a relation whose indicator left zero without a sign change: an event now (a step event) */
    if (hexlowRelationsCrossed(inst)) *enterEventMode = fmi2True;
    *terminateSimulation = inst->s.terminateRequested ? fmi2True : fmi2False;   /* terminate() of a function */
    return fmi2OK;
}

fmi2Status fmi2SetTime(fmi2Component c, fmi2Real time) {
    BEGIN(fmi2SetTime, FOR_ME);
    if (!isfinite(time)) {
        logError(inst, "fmi2SetTime: time = %.16g is not finite", time);
        return fmi2Error;
    }
    inst->s.d.time = time;
    inst->s.isDirtyValues = true;
    return fmi2OK;
}

fmi2Status fmi2SetContinuousStates(fmi2Component c, const fmi2Real x[], size_t nx) {
    size_t k;
    BEGIN(fmi2SetContinuousStates, FOR_ME);
    if (wrongSize(inst, "fmi2SetContinuousStates", "nx", nx, N_STATES)) return fmi2Error;
    if (nx > 0 && nullArg(inst, "fmi2SetContinuousStates", "x[]", x)) return fmi2Error;
    inst->s.nonfiniteStates = false;
    for (k = 0; k < nx; k++)
        if (!isfinite(x[k])) {
            /* an integrator's iterate after the NaN derivatives of a failed algebraic loop
             * (hexlowEvaluate): a warning, and NaN derivatives again, so that it shortens the
             * step; a completed step at such states is an error */
            hexlowLog(inst, fmi2Warning, LogStatusWarning, "fmi2SetContinuousStates: %s = %.16g "
                      "is not finite at t = %.16g", modelRealInfo[modelStateVR[k]].name, x[k],
                      inst->s.d.time);
            inst->s.nonfiniteStates = true;
        }
    for (k = 0; k < nx; k++) inst->s.d.r[modelStateVR[k]] = x[k];
    if (nx > 0) inst->s.isDirtyValues = true;
    return inst->s.nonfiniteStates ? fmi2Warning : fmi2OK;
}

fmi2Status fmi2GetDerivatives(fmi2Component c, fmi2Real derivatives[], size_t nx) {
    size_t k;
    fmi2Status status;
    BEGIN(fmi2GetDerivatives, FOR_ME);
    if (wrongSize(inst, "fmi2GetDerivatives", "nx", nx, N_STATES)) return fmi2Error;
    if (nx > 0 && nullArg(inst, "fmi2GetDerivatives", "derivatives[]", derivatives))
        return fmi2Error;
    status = hexlowEnsureEvaluated(inst, "fmi2GetDerivatives");
    if (status > fmi2Warning) return fmi2Error;
    for (k = 0; k < nx; k++) derivatives[k] = inst->s.d.r[modelDerivativeVR[k]];
    return status;   /* fmi2Warning: a loop failed, some derivatives are NaN (hexlowEvaluate) */
}

fmi2Status fmi2GetEventIndicators(fmi2Component c, fmi2Real eventIndicators[], size_t ni) {
    BEGIN(fmi2GetEventIndicators, FOR_ME);
    if (wrongSize(inst, "fmi2GetEventIndicators", "ni", ni, N_EVENT_INDICATORS)) return fmi2Error;
    if (ni > 0 && nullArg(inst, "fmi2GetEventIndicators", "eventIndicators[]", eventIndicators))
        return fmi2Error;
    return hexlowEventIndicators(inst, "fmi2GetEventIndicators", eventIndicators);
}

fmi2Status fmi2GetContinuousStates(fmi2Component c, fmi2Real x[], size_t nx) {
    size_t k;
    BEGIN(fmi2GetContinuousStates, FOR_ME);
    if (wrongSize(inst, "fmi2GetContinuousStates", "nx", nx, N_STATES)) return fmi2Error;
    if (nx > 0 && nullArg(inst, "fmi2GetContinuousStates", "x[]", x)) return fmi2Error;
    /* In initialisation mode states with calculated start values depend on
     * parameters that may just have been set. */
    if (hexlowEnsureEvaluated(inst, "fmi2GetContinuousStates") > fmi2Warning) return fmi2Error;
    for (k = 0; k < nx; k++) x[k] = inst->s.d.r[modelStateVR[k]];
    return fmi2OK;
}

fmi2Status fmi2GetNominalsOfContinuousStates(fmi2Component c, fmi2Real x_nominal[], size_t nx) {
    size_t k;
    BEGIN(fmi2GetNominalsOfContinuousStates, FOR_ME);
    if (wrongSize(inst, "fmi2GetNominalsOfContinuousStates", "nx", nx, N_STATES)) return fmi2Error;
    if (nx > 0 && nullArg(inst, "fmi2GetNominalsOfContinuousStates", "x_nominal[]", x_nominal))
        return fmi2Error;
    for (k = 0; k < nx; k++) x_nominal[k] = modelStateNominal[k];
    return fmi2OK;
}

/* ------------------------------------------------------------------------- */
/* Co-Simulation                                                              */
/* ------------------------------------------------------------------------- */

fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                       const fmi2Integer order[], const fmi2Real value[]) {
    (void)vr; (void)order; (void)value;
    BEGIN(fmi2SetRealInputDerivatives, FOR_CS);
    if (nvr == 0) return fmi2OK;
    logError(inst, "fmi2SetRealInputDerivatives: not supported (canInterpolateInputs is false)");
    return fmi2Error;
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                        const fmi2Integer order[], fmi2Real value[]) {
    (void)vr; (void)order; (void)value;
    BEGIN(fmi2GetRealOutputDerivatives, FOR_CS);
    if (nvr == 0) return fmi2OK;
    logError(inst, "fmi2GetRealOutputDerivatives: not supported (maxOutputDerivativeOrder is 0)");
    return fmi2Error;
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint,
                      fmi2Real communicationStepSize,
                      fmi2Boolean noSetFMUStatePriorToCurrentPoint) {
    double t, tol;
    (void)noSetFMUStatePriorToCurrentPoint;   /* states are cheap copies anyway */
    BEGIN(fmi2DoStep, FOR_CS);
    t = inst->s.d.time;
    if (!isfinite(communicationStepSize) || communicationStepSize <= 0.0) {
        logError(inst, "fmi2DoStep: communicationStepSize = %.16g must be positive and finite",
                 communicationStepSize);
        return fmi2Error;
    }
    tol = 1e-9 * fmax(1.0, fabs(t));
    if (!(fabs(currentCommunicationPoint - t) <= tol)) {
        logError(inst, "fmi2DoStep: currentCommunicationPoint = %.16g differs from the FMU's "
                 "time t = %.16g", currentCommunicationPoint, t);
        return fmi2Error;
    }
    if (inst->s.stopTimeDefined) {
        double end = currentCommunicationPoint + communicationStepSize;
        if (end > inst->s.stopTime + 1e-9 * fmax(1.0, fabs(inst->s.stopTime))) {
            logError(inst, "fmi2DoStep: step to t = %.16g goes beyond stopTime = %.16g",
                     end, inst->s.stopTime);
            return fmi2Error;
        }
    }
    return hexlowDoStep(inst, currentCommunicationPoint, communicationStepSize);
}

fmi2Status fmi2CancelStep(fmi2Component c) {
    /* Steps are synchronous, so there is never a step to cancel: the mask
     * only admits StepInProgress, which is never entered. */
    BEGIN(fmi2CancelStep, FOR_CS);
    return fmi2Error;
}

static fmi2Status asyncOnly(ModelInstance *inst, const char *fn, fmi2StatusKind s) {
    logError(inst, "%s: status kind %d is not available (fmi2DoStep is never asynchronous)",
             fn, (int)s);
    return fmi2Error;
}

fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *value) {
    (void)value;
    BEGIN(fmi2GetStatus, FOR_CS);
    return asyncOnly(inst, "fmi2GetStatus", s);
}

fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *value) {
    BEGIN(fmi2GetRealStatus, FOR_CS);
    if (s != fmi2LastSuccessfulTime) return asyncOnly(inst, "fmi2GetRealStatus", s);
    if (nullArg(inst, "fmi2GetRealStatus", "value", value)) return fmi2Error;
    *value = inst->s.lastSuccessfulTime;
    return fmi2OK;
}

fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *value) {
    (void)value;
    BEGIN(fmi2GetIntegerStatus, FOR_CS);
    return asyncOnly(inst, "fmi2GetIntegerStatus", s);
}

fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *value) {
    BEGIN(fmi2GetBooleanStatus, FOR_CS);
    if (s != fmi2Terminated) return asyncOnly(inst, "fmi2GetBooleanStatus", s);
    if (nullArg(inst, "fmi2GetBooleanStatus", "value", value)) return fmi2Error;
    *value = inst->s.terminateRequested ? fmi2True : fmi2False;
    return fmi2OK;
}

fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *value) {
    (void)value;
    BEGIN(fmi2GetStringStatus, FOR_CS);
    return asyncOnly(inst, "fmi2GetStringStatus", s);
}
