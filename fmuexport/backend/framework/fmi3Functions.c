/* fmi3Functions.c -- the FMI 3.0 API of every HexLow FMU (Model Exchange and Co-Simulation in
 * one shared library), compiled with -DFMI_VERSION=3.
 *
 * The FMI 3.0 counterpart of fmi2Functions.c, on the same framework: the instance, its state
 * machine's states, evaluation, events (the event iteration, time and state events), the
 * Co-Simulation integrators with event location, and FMU states are cosimulation.c's, shared
 * with the FMI 2.0 FMU; the model code (model.c) is the same.  What is FMI 3.0's own is here:
 * the state machine of FMI 3.0's functions (masks), value references across types and array
 * variables (the generated table of fmi3Variables.c), Event Mode in Co-Simulation with early
 * return, and the input clocks that stand for sample().
 *
 * As in fmi2Functions.c, a call that is refused (wrong state, bad argument, value out of
 * range) changes nothing and is logged naming the variable and the value; an error while
 * computing moves the instance to Error, from where fmi3Reset or fmi3SetFMUState recover.
 * Errors and warnings are logged whatever loggingOn says (as the FMI Reference FMUs do: a
 * failed call must say why); events and chatter only when asked for. */
#if FMI_VERSION != 3
#error "fmi3Functions.c is the FMI 3.0 API: compile it with -DFMI_VERSION=3"
#endif

#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi3Functions.h"
#include "model.h"
#include "cosimulation.h"
#include "fmi3Variables.h"

/* ------------------------------------------------------------------------- */
/* The instance                                                               */
/* ------------------------------------------------------------------------- */

/* The FMI 3.0 instance: the shared one and what FMI 3.0 adds.  The Event Mode bookkeeping is
 * not part of an FMU state (fmi3SetFMUState and fmi3Reset start it afresh). */
typedef struct Instance3 {
    ModelInstance *inst;
    fmi3InstanceEnvironment environment;
    fmi3LogMessageCallback logMessage;
    bool eventModeUsed;        /* CS: the importer handles events in Event Mode */
    bool earlyReturnAllowed;   /* CS: fmi3DoStep may return before the step's end */
    int passes;                /* fmi3UpdateDiscreteStates calls in this Event Mode */
    bool needUpdate;           /* the last of them asked for another */
    bool clockPending;         /* a clock was activated after the last of them */
    bool reinitInEvent;        /* a reinit() in this Event Mode (CS: the integrator restarts) */
    bool eventPending;         /* CS: fmi3DoStep returned with eventHandlingNeeded */
    double pendingTime;
    struct Instance3 *nextLive;
} Instance3;

/* The live instances of this library, so that fmi3FreeInstance frees only what an
 * fmi3Instantiate made (as in fmi2Functions.c). */
static Instance3 *liveInstances = NULL;
#if defined(__GNUC__)
static volatile int liveLock = 0;
static void lockLive(void) { while (__sync_lock_test_and_set(&liveLock, 1)) {} }
static void unlockLive(void) { __sync_lock_release(&liveLock); }
#else
static void lockLive(void) {}
static void unlockLive(void) {}
#endif

/* The framework logs through FMI 2.0's logger signature; this passes its text on to FMI 3.0's
 * logMessage (the status codes have the same values). */
static void logAdapter(fmi2ComponentEnvironment environment, fmi2String instanceName,
                       fmi2Status status, fmi2String category, fmi2String message, ...) {
    Instance3 *w = (Instance3 *)environment;
    char buf[2048];
    va_list ap;
    (void)instanceName;
    if (!w || !w->logMessage) return;
    va_start(ap, message);
    vsnprintf(buf, sizeof buf, message, ap);
    va_end(ap);
    w->logMessage(w->environment, (fmi3Status)status, category, buf);
}

static void logBefore(fmi3LogMessageCallback logMessage, fmi3InstanceEnvironment environment,
                      const char *fmt, ...)
#if defined(__GNUC__) && !defined(__MINGW32__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;
/* Logging before an instance exists (refused instantiations). */
static void logBefore(fmi3LogMessageCallback logMessage, fmi3InstanceEnvironment environment,
                      const char *fmt, ...) {
    char buf[1024];
    va_list ap;
    if (!logMessage) return;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    logMessage(environment, fmi3Error, "logStatusError", buf);
}

static void startEventMode(Instance3 *w) {
    w->passes = 0;
    w->needUpdate = false;
    w->clockPending = false;
    w->reinitInEvent = false;
    w->inst->statesChangedInEvent = false;
}

static Instance3 *instantiate(fmi3String instanceName, fmi3String token, fmi3Boolean loggingOn,
                              fmi3InstanceEnvironment environment, fmi3LogMessageCallback logMessage,
                              fmi2Type type, const char *fn) {
    Instance3 *w;
    fmi2CallbackFunctions cb;
    if (!instanceName || !instanceName[0]) {
        logBefore(logMessage, environment, "%s: instanceName must be non-empty", fn);
        return NULL;
    }
    if (!token || strcmp(token, INSTANTIATION_TOKEN) != 0) {
        logBefore(logMessage, environment, "%s: wrong instantiationToken \"%s\", this FMU has \"%s\"",
                  fn, token ? token : "(NULL)", INSTANTIATION_TOKEN);
        return NULL;
    }
    w = (Instance3 *)calloc(1, sizeof *w);
    if (!w) {
        logBefore(logMessage, environment, "%s: out of memory", fn);
        return NULL;
    }
    w->environment = environment;
    w->logMessage = logMessage;
    memset(&cb, 0, sizeof cb);
    cb.logger = logAdapter;
    cb.allocateMemory = calloc;
    cb.freeMemory = free;
    cb.componentEnvironment = w;
    w->inst = hexlowCreateInstance(instanceName, type, token, &cb, loggingOn ? fmi2True : fmi2False);
    if (!w->inst) {
        free(w);
        return NULL;
    }
    /* every sample() is an input clock: the importer activates it, the time does not */
    w->inst->clocked = N_SAMPLES > 0;
    startEventMode(w);
    lockLive();
    w->nextLive = liveInstances;
    liveInstances = w;
    unlockLive();
    return w;
}

/* ------------------------------------------------------------------------- */
/* The state machine: the states in which each function may be called        */
/* (FMI 3.0, 2.3 and 3.2/4.2; StepComplete is FMI 3.0's Step Mode)           */
/* ------------------------------------------------------------------------- */

#define ANY_LIVE (Instantiated | InitializationMode | EventMode | ContinuousTimeMode | StepComplete \
                  | Terminated | Error)
#define READABLE ANY_LIVE
#define RUNNING  (EventMode | ContinuousTimeMode | StepComplete)

#define MASK_fmi3SetDebugLogging          ANY_LIVE
#define MASK_fmi3EnterInitializationMode  Instantiated
#define MASK_fmi3ExitInitializationMode   InitializationMode
#define MASK_fmi3EnterEventMode           (ContinuousTimeMode | StepComplete)
#define MASK_fmi3Terminate                RUNNING
#define MASK_fmi3Reset                    ANY_LIVE
#define MASK_fmi3Get                      READABLE
#define MASK_fmi3Set                      (Instantiated | InitializationMode | RUNNING)  /* and per variable */
#define MASK_fmi3GetClock                 EventMode
#define MASK_fmi3SetClock                 EventMode
#define MASK_fmi3Clocks                   (InitializationMode | RUNNING)    /* intervals and shifts */
#define MASK_fmi3FMUState                 ANY_LIVE
#define MASK_fmi3Unsupported              ANY_LIVE
#define MASK_fmi3UpdateDiscreteStates     EventMode
/* Model Exchange */
#define MASK_fmi3EnterContinuousTimeMode  EventMode
#define MASK_fmi3CompletedIntegratorStep  ContinuousTimeMode
#define MASK_fmi3SetTime                  (EventMode | ContinuousTimeMode)
#define MASK_fmi3SetContinuousStates      ContinuousTimeMode
#define MASK_fmi3GetContinuousStateDerivatives (InitializationMode | EventMode | ContinuousTimeMode \
                                                | Terminated | Error)
#define MASK_fmi3GetEventIndicators       MASK_fmi3GetContinuousStateDerivatives
#define MASK_fmi3GetContinuousStates      MASK_fmi3GetContinuousStateDerivatives
#define MASK_fmi3GetNominalsOfContinuousStates (Instantiated | MASK_fmi3GetContinuousStateDerivatives)
#define MASK_fmi3GetNumbers               ANY_LIVE
/* Co-Simulation */
#define MASK_fmi3EnterStepMode            EventMode
#define MASK_fmi3GetOutputDerivatives     (StepComplete | Terminated | Error)
#define MASK_fmi3DoStep                   StepComplete

#define FOR_ME   1
#define FOR_CS   2
#define FOR_BOTH (FOR_ME | FOR_CS)

static const char *stateName3(ModelState state) {
    return state == StepComplete ? "StepMode" : hexlowStateName(state);
}

static const char *typeName(fmi2Type t) {
    return t == fmi2ModelExchange ? "ModelExchange" : "CoSimulation";
}

/* The gate every instance function passes first.  A NULL instance has no logger to report to,
 * so it is only answered with fmi3Error. */
static bool callAllowed(Instance3 *w, const char *fn, int mask, int types) {
    if (!w || !w->inst) return false;
    if (!(types & (w->inst->type == fmi2ModelExchange ? FOR_ME : FOR_CS))) {
        logError(w->inst, "%s: not available for a %s instance", fn, typeName(w->inst->type));
        return false;
    }
    if (!(w->inst->s.state & mask)) {
        logError(w->inst, "%s: illegal call sequence: called in state %s", fn,
                 stateName3(w->inst->s.state));
        return false;
    }
    return true;
}

#define BEGIN(fn, mask, types)                                        \
    Instance3 *w = (Instance3 *)instance;                             \
    ModelInstance *inst;                                              \
    if (!callAllowed(w, #fn, (mask), (types))) return fmi3Error;      \
    inst = w->inst

static bool nullArg(ModelInstance *inst, const char *fn, const char *arg, const void *p) {
    if (p) return false;
    logError(inst, "%s: argument %s is NULL", fn, arg);
    return true;
}

static bool wrongSize(ModelInstance *inst, const char *fn, const char *arg, size_t given,
                      size_t expected) {
    if (given == expected) return false;
    logError(inst, "%s: %s = %zu, expected %zu", fn, arg, given, expected);
    return true;
}

static fmi3Status notSupported(ModelInstance *inst, const char *fn, const char *why) {
    logError(inst, "%s: not supported (%s)", fn, why);
    return fmi3Error;
}

/* ------------------------------------------------------------------------- */
/* Inquiry, instantiation, logging                                            */
/* ------------------------------------------------------------------------- */

const char *fmi3GetVersion(void) { return fmi3Version; }

fmi3Status fmi3SetDebugLogging(fmi3Instance instance, fmi3Boolean loggingOn, size_t nCategories,
                               const fmi3String categories[]) {
    BEGIN(fmi3SetDebugLogging, MASK_fmi3SetDebugLogging, FOR_BOTH);
    return (fmi3Status)hexlowSetDebugLogging(inst, loggingOn ? fmi2True : fmi2False, nCategories,
                                             categories);
}

fmi3Instance fmi3InstantiateModelExchange(fmi3String instanceName, fmi3String instantiationToken,
                                          fmi3String resourcePath, fmi3Boolean visible,
                                          fmi3Boolean loggingOn,
                                          fmi3InstanceEnvironment instanceEnvironment,
                                          fmi3LogMessageCallback logMessage) {
    (void)resourcePath;   /* HexLow FMUs have no resources */
    (void)visible;
    return instantiate(instanceName, instantiationToken, loggingOn, instanceEnvironment, logMessage,
                       fmi2ModelExchange, "fmi3InstantiateModelExchange");
}

fmi3Instance fmi3InstantiateCoSimulation(fmi3String instanceName, fmi3String instantiationToken,
                                         fmi3String resourcePath, fmi3Boolean visible,
                                         fmi3Boolean loggingOn, fmi3Boolean eventModeUsed,
                                         fmi3Boolean earlyReturnAllowed,
                                         const fmi3ValueReference requiredIntermediateVariables[],
                                         size_t nRequiredIntermediateVariables,
                                         fmi3InstanceEnvironment instanceEnvironment,
                                         fmi3LogMessageCallback logMessage,
                                         fmi3IntermediateUpdateCallback intermediateUpdate) {
    const char *fn = "fmi3InstantiateCoSimulation";
    Instance3 *w;
    (void)resourcePath;
    (void)visible;
    (void)intermediateUpdate;   /* never called: providesIntermediateUpdate is false */
    if (nRequiredIntermediateVariables > 0) {
        logBefore(logMessage, instanceEnvironment, "%s: requiredIntermediateVariables names value "
                  "reference %u, but no variable has intermediateUpdate=\"true\" (this FMU provides "
                  "no Intermediate Update Mode)", fn,
                  requiredIntermediateVariables ? (unsigned)requiredIntermediateVariables[0] : 0u);
        return NULL;
    }
#if N_SAMPLES > 0
    if (!eventModeUsed) {
        logBefore(logMessage, instanceEnvironment, "%s: this FMU has %d input clock(s) (its "
                  "sample()s), and FMI 3.0 requires eventModeUsed = fmi3True for an FMU with "
                  "clocks: the clocks are activated in Event Mode", fn, (int)N_SAMPLES);
        return NULL;
    }
#endif
    w = instantiate(instanceName, instantiationToken, loggingOn, instanceEnvironment, logMessage,
                    fmi2CoSimulation, fn);
    if (w) {
        w->eventModeUsed = eventModeUsed;
        w->earlyReturnAllowed = earlyReturnAllowed;
    }
    return w;
}

fmi3Instance fmi3InstantiateScheduledExecution(fmi3String instanceName,
                                               fmi3String instantiationToken,
                                               fmi3String resourcePath, fmi3Boolean visible,
                                               fmi3Boolean loggingOn,
                                               fmi3InstanceEnvironment instanceEnvironment,
                                               fmi3LogMessageCallback logMessage,
                                               fmi3ClockUpdateCallback clockUpdate,
                                               fmi3LockPreemptionCallback lockPreemption,
                                               fmi3UnlockPreemptionCallback unlockPreemption) {
    (void)instanceName; (void)instantiationToken; (void)resourcePath; (void)visible;
    (void)loggingOn; (void)clockUpdate; (void)lockPreemption; (void)unlockPreemption;
    logBefore(logMessage, instanceEnvironment, "fmi3InstantiateScheduledExecution: this FMU "
              "implements Model Exchange and Co-Simulation, not Scheduled Execution (its "
              "modelDescription.xml has no <ScheduledExecution>)");
    return NULL;
}

void fmi3FreeInstance(fmi3Instance instance) {
    /* Allowed in every state; only a live instance of this library is freed (a second call,
     * or a foreign pointer, is a no-op), with the FMU states it still owns. */
    Instance3 *w = (Instance3 *)instance, *p, *previous = NULL;
    if (!w) return;
    lockLive();
    for (p = liveInstances; p && p != w; p = p->nextLive) previous = p;
    if (p) {
        if (previous) previous->nextLive = p->nextLive;
        else liveInstances = p->nextLive;
    }
    unlockLive();
    if (!p) return;
    hexlowFreeAllFMUstates(w->inst);
    hexlowFreeInstance(w->inst);
    free(w);
}

/* ------------------------------------------------------------------------- */
/* Clocks: sample(start, interval) as a time-based, periodic input clock      */
/* ------------------------------------------------------------------------- */

#if N_SAMPLES > 0
/* Two instants closer than this are one tick (the importer computes t0 + k*interval itself). */
static double clockTolerance(double t) {
    return 1e-9 * fmax(1.0, fabs(t));
}

static double nextTick(const ModelData *d, size_t j) {
    return d->sampleStart[j] + d->sampleCount[j] * d->sampleInterval[j];
}

static const Fmi3Variable *clockVariable(size_t j, fmi3ValueReference *vr) {
    size_t k;
    for (k = 0; k < modelNVariables3; k++)
        if (modelVariables3[k].kind == Fmi3KindClock && modelVariables3[k].first == j) {
            *vr = (fmi3ValueReference)k;
            return &modelVariables3[k];
        }
    *vr = 0;
    return NULL;
}

static void clockName(size_t j, char *buf, size_t n) {
    fmi3ValueReference vr;
    const Fmi3Variable *v = clockVariable(j, &vr);
    snprintf(buf, n, "%s (value reference %u)", v ? v->name : "?", (unsigned)vr);
}
#endif

/* A tick before time t that the importer did not activate (after initialization only). */
static bool tickMissed(Instance3 *w, const char *fn, double t) {
#if N_SAMPLES > 0
    ModelData *d = &w->inst->s.d;
    size_t j;
    for (j = 0; j < N_SAMPLES; j++) {
        const double tick = nextTick(d, j);
        if (t > tick + clockTolerance(tick)) {
            char name[256];
            clockName(j, name, sizeof name);
            logError(w->inst, "%s: t = %.16g is past the tick of the clock %s of sample(%.16g, "
                     "%.16g) at t = %.16g, which was not activated (fmi3SetClock in Event Mode "
                     "at its tick; its interval and first tick: fmi3GetIntervalDecimal, "
                     "fmi3GetShiftDecimal)", fn, t, name, d->sampleStart[j], d->sampleInterval[j],
                     tick);
            return true;
        }
    }
#else
    (void)w; (void)fn; (void)t;
#endif
    return false;
}

/* A tick due now that this Event Mode did not activate. */
static bool tickDueNotActivated(Instance3 *w, const char *fn) {
#if N_SAMPLES > 0
    ModelData *d = &w->inst->s.d;
    size_t j;
    for (j = 0; j < N_SAMPLES; j++) {
        const double tick = nextTick(d, j);
        if (!d->sampleActive[j] && d->time >= tick - clockTolerance(tick)) {
            char name[256];
            clockName(j, name, sizeof name);
            logError(w->inst, "%s: the clock %s of sample(%.16g, %.16g) ticks at t = %.16g and "
                     "was not activated in this Event Mode (fmi3SetClock)", fn, name,
                     d->sampleStart[j], d->sampleInterval[j], tick);
            return true;
        }
    }
#else
    (void)w; (void)fn;
#endif
    return false;
}

/* After an event iteration pass: the clocks active in it are deactivated (FMI 3.0, 2.3.5: by
 * the FMU, in fmi3UpdateDiscreteStates), their next tick scheduled. */
static void deactivateClocks(Instance3 *w) {
#if N_SAMPLES > 0
    ModelData *d = &w->inst->s.d;
    size_t j;
    for (j = 0; j < N_SAMPLES; j++) {
        if (!d->sampleActive[j]) continue;
        while (nextTick(d, j) <= d->time + clockTolerance(d->time)) d->sampleCount[j] += 1.0;
        d->sampleActive[j] = 0;
    }
#else
    (void)w;
#endif
}

/* ------------------------------------------------------------------------- */
/* Initialisation, termination, reset                                         */
/* ------------------------------------------------------------------------- */

fmi3Status fmi3EnterInitializationMode(fmi3Instance instance, fmi3Boolean toleranceDefined,
                                       fmi3Float64 tolerance, fmi3Float64 startTime,
                                       fmi3Boolean stopTimeDefined, fmi3Float64 stopTime) {
    BEGIN(fmi3EnterInitializationMode, MASK_fmi3EnterInitializationMode, FOR_BOTH);
    if (!isfinite(startTime)) {
        logError(inst, "fmi3EnterInitializationMode: startTime = %.16g is not finite", startTime);
        return fmi3Error;
    }
    if (stopTimeDefined && !(stopTime >= startTime)) {
        logError(inst, "fmi3EnterInitializationMode: stopTime = %.16g is before startTime = %.16g",
                 stopTime, startTime);
        return fmi3Error;
    }
    if (toleranceDefined && !(tolerance > 0.0 && isfinite(tolerance))) {
        logError(inst, "fmi3EnterInitializationMode: tolerance = %.16g must be positive and finite",
                 tolerance);
        return fmi3Error;
    }
    /* The tolerance is the adaptive CS integrator's (relative and absolute); without one it
     * uses the experiment's (DEFAULT_TOLERANCE). */
    inst->s.toleranceDefined = toleranceDefined;
    inst->s.tolerance = toleranceDefined ? tolerance : 0.0;
    inst->s.startTime = startTime;
    inst->s.stopTimeDefined = stopTimeDefined;
    inst->s.stopTime = stopTimeDefined ? stopTime : 0.0;
    inst->s.d.time = startTime;
    inst->s.lastSuccessfulTime = startTime;
    modelCalculateParameters(&inst->s.d);
    /* relations are evaluated during initialization, and initial() is true */
    inst->s.d.eventMode = 1;
    inst->s.d.isInitial = 1;
    inst->s.state = InitializationMode;
    inst->s.isDirtyValues = true;
    return fmi3OK;
}

fmi3Status fmi3ExitInitializationMode(fmi3Instance instance) {
    fmi2Status status;
    BEGIN(fmi3ExitInitializationMode, MASK_fmi3ExitInitializationMode, FOR_BOTH);
    /* still in InitializationMode: values set during initialization count */
    status = hexlowInitialize(inst, "fmi3ExitInitializationMode");
    if (status != fmi2OK) return (fmi3Status)status;
    inst->s.lastSuccessfulTime = inst->s.d.time;
    /* The start time is an event instant (samples at t0, when clauses on values that
     * initialization set): ME and CS with Event Mode leave it to the importer's
     * fmi3UpdateDiscreteStates, CS without it handles it here, as FMI 2.0 does. */
    hexlowBeginEvent(inst);
    startEventMode(w);
    w->eventPending = false;
    if (inst->type == fmi2ModelExchange || w->eventModeUsed) {
        inst->s.state = EventMode;
    } else {
        bool moved;
        inst->s.state = StepComplete;
        if (hexlowEventIteration(inst, "fmi3ExitInitializationMode", &moved) != fmi2OK)
            return fmi3Error;
        hexlowEndEvent(inst);
    }
    logEvent(inst, "fmi3ExitInitializationMode: initialized at t = %.16g", inst->s.d.time);
    return fmi3OK;
}

fmi3Status fmi3EnterEventMode(fmi3Instance instance) {
    BEGIN(fmi3EnterEventMode, MASK_fmi3EnterEventMode, FOR_BOTH);
    if (inst->type == fmi2CoSimulation && !w->eventModeUsed) {
        logError(inst, "fmi3EnterEventMode: the instance was made with eventModeUsed = fmi3False");
        return fmi3Error;
    }
    if (tickMissed(w, "fmi3EnterEventMode", inst->s.d.time)) return fmi3Error;
    hexlowBeginEvent(inst);
    startEventMode(w);
    inst->s.state = EventMode;
    logEvent(inst, "fmi3EnterEventMode: Event Mode at t = %.16g", inst->s.d.time);
    return fmi3OK;
}

fmi3Status fmi3Terminate(fmi3Instance instance) {
    BEGIN(fmi3Terminate, MASK_fmi3Terminate, FOR_BOTH);
    logEvent(inst, "fmi3Terminate at t = %.16g: %llu events; CS integrator: %llu steps, %llu "
             "rejected, %llu Jacobians", inst->s.d.time, (unsigned long long)inst->s.nEvents,
             (unsigned long long)inst->s.nIntegratorSteps,
             (unsigned long long)inst->s.nRejectedSteps, (unsigned long long)inst->s.nJacobians);
    inst->s.state = Terminated;
    return fmi3OK;
}

fmi3Status fmi3Reset(fmi3Instance instance) {
    BEGIN(fmi3Reset, MASK_fmi3Reset, FOR_BOTH);
    hexlowResetInstance(inst);   /* logging settings are kept */
    startEventMode(w);
    w->eventPending = false;
    return fmi3OK;
}

/* ------------------------------------------------------------------------- */
/* Value references                                                           */
/* ------------------------------------------------------------------------- */

static const char *const typeNames[] = {"a Float64", "an Int32", "a Boolean", "an Enumeration", "a Clock"};

/* Check a get/set call's value references against the type of the function and count their
 * values; `function` names what the caller is (e.g. "Float64"), `wanted` the variable type it
 * accesses, or -1 where the FMU has no variables of that type (Float32, Int8, ...). */
static bool checkReferences(ModelInstance *inst, const char *fn, const char *function, int wanted,
                            const fmi3ValueReference vr[], size_t nvr, size_t nValues) {
    size_t k, count = 0;
    if (nvr > 0 && nullArg(inst, fn, "valueReferences[]", vr)) return false;
    for (k = 0; k < nvr; k++) {
        const Fmi3Variable *v;
        if (vr[k] >= modelNVariables3) {
            logError(inst, "%s: value reference %u is out of range (value references are 0..%u)",
                     fn, (unsigned)vr[k], (unsigned)(modelNVariables3 - 1));
            return false;
        }
        v = &modelVariables3[vr[k]];
        if ((int)v->type != wanted) {
            const char *hint = v->type == Fmi3Enumeration ? " (an Enumeration is got and set as Int64)"
                               : v->type == Fmi3Clock ? " (use fmi3GetClock / fmi3SetClock)" : "";
            logError(inst, "%s: value reference %u (%s) is %s variable, not %s%s", fn,
                     (unsigned)vr[k], v->name, typeNames[v->type], function, hint);
            return false;
        }
        count += v->count;
    }
    if (nValues != count) {
        logError(inst, "%s: nValues = %zu, but the %zu value reference(s) have %zu value(s) "
                 "(arrays count every element)", fn, nValues, nvr, count);
        return false;
    }
    return true;
}

/* ------------------------------------------------------------------------- */
/* Getters                                                                    */
/* ------------------------------------------------------------------------- */

/* Before reading: evaluated where the values are computed (in Instantiated the start values
 * are read as they are). */
static bool readyToRead(ModelInstance *inst, const char *fn, size_t nvr) {
    if (nvr == 0 || inst->s.state == Instantiated) return true;
    return hexlowEnsureEvaluated(inst, fn) <= fmi2Warning;   /* a warning: a loop failed (NaN) */
}

fmi3Status fmi3GetFloat64(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                          fmi3Float64 values[], size_t nValues) {
    size_t k, e, n = 0;
    bool indicators = false;
    BEGIN(fmi3GetFloat64, MASK_fmi3Get, FOR_BOTH);
    if (!checkReferences(inst, "fmi3GetFloat64", "Float64", Fmi3Float64, vr, nvr, nValues)) return fmi3Error;
    if (nValues > 0 && nullArg(inst, "fmi3GetFloat64", "values[]", values)) return fmi3Error;
    if (!readyToRead(inst, "fmi3GetFloat64", nvr)) return fmi3Error;
    for (k = 0; k < nvr; k++) {
        const Fmi3Variable *v = &modelVariables3[vr[k]];
        switch (v->kind) {
        case Fmi3KindTime:
            values[n++] = inst->s.d.time;
            break;
        case Fmi3KindIndicator:
#if MODEL_HAS_EVENTS && N_EVENT_INDICATORS > 0
            if (!indicators) {
                modelEventIndicators(&inst->s.d, inst->zNew);
                indicators = true;
            }
            values[n++] = inst->zNew[v->first];
#else
            values[n++] = 0.0;
#endif
            break;
        default:
            for (e = 0; e < v->count; e++) values[n++] = inst->s.d.r[modelElements3[v->first + e]];
        }
    }
    (void)indicators;
    return fmi3OK;
}

#define DEFINE_INTEGER_GETTER(T, type, wanted)                                                     \
    fmi3Status fmi3Get##T(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,        \
                          fmi3##T values[], size_t nValues) {                                      \
        size_t k, e, n = 0;                                                                        \
        BEGIN(fmi3Get##T, MASK_fmi3Get, FOR_BOTH);                                                 \
        if (!checkReferences(inst, "fmi3Get" #T, #T, (wanted), vr, nvr, nValues)) return fmi3Error; \
        if (nValues > 0 && nullArg(inst, "fmi3Get" #T, "values[]", values)) return fmi3Error;     \
        if (!readyToRead(inst, "fmi3Get" #T, nvr)) return fmi3Error;                               \
        for (k = 0; k < nvr; k++) {                                                                \
            const Fmi3Variable *v = &modelVariables3[vr[k]];                                       \
            for (e = 0; e < v->count; e++)                                                         \
                values[n++] = (type)inst->s.d.i[modelElements3[v->first + e]];                     \
        }                                                                                          \
        return fmi3OK;                                                                             \
    }

DEFINE_INTEGER_GETTER(Int32, fmi3Int32, Fmi3Int32)
DEFINE_INTEGER_GETTER(Int64, fmi3Int64, Fmi3Enumeration)   /* Enumerations, FMI 3.0 2.2.6.2 */

fmi3Status fmi3GetBoolean(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                          fmi3Boolean values[], size_t nValues) {
    size_t k, e, n = 0;
    BEGIN(fmi3GetBoolean, MASK_fmi3Get, FOR_BOTH);
    if (!checkReferences(inst, "fmi3GetBoolean", "Boolean", Fmi3Boolean, vr, nvr, nValues)) return fmi3Error;
    if (nValues > 0 && nullArg(inst, "fmi3GetBoolean", "values[]", values)) return fmi3Error;
    if (!readyToRead(inst, "fmi3GetBoolean", nvr)) return fmi3Error;
    for (k = 0; k < nvr; k++) {
        const Fmi3Variable *v = &modelVariables3[vr[k]];
        for (e = 0; e < v->count; e++)
            values[n++] = inst->s.d.b[modelElements3[v->first + e]] ? fmi3True : fmi3False;
    }
    return fmi3OK;
}

/* The FMI 3.0 types this FMU has no variables of: every value reference is refused. */
#define DEFINE_ABSENT_GETTER(T)                                                                 \
    fmi3Status fmi3Get##T(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,     \
                          fmi3##T values[], size_t nValues) {                                   \
        BEGIN(fmi3Get##T, MASK_fmi3Get, FOR_BOTH);                                              \
        (void)values;                                                                           \
        return checkReferences(inst, "fmi3Get" #T, #T, -1, vr, nvr, nValues) ? fmi3OK : fmi3Error; \
    }

DEFINE_ABSENT_GETTER(Float32)
DEFINE_ABSENT_GETTER(Int8)
DEFINE_ABSENT_GETTER(UInt8)
DEFINE_ABSENT_GETTER(Int16)
DEFINE_ABSENT_GETTER(UInt16)
DEFINE_ABSENT_GETTER(UInt32)
DEFINE_ABSENT_GETTER(UInt64)
DEFINE_ABSENT_GETTER(String)

fmi3Status fmi3GetBinary(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                         size_t valueSizes[], fmi3Binary values[], size_t nValues) {
    BEGIN(fmi3GetBinary, MASK_fmi3Get, FOR_BOTH);
    (void)valueSizes; (void)values;
    return checkReferences(inst, "fmi3GetBinary", "Binary", -1, vr, nvr, nValues) ? fmi3OK : fmi3Error;
}

/* ------------------------------------------------------------------------- */
/* Setters                                                                    */
/* ------------------------------------------------------------------------- */

static bool isState(fmi2ValueReference vr) {
#if N_STATES > 0
    size_t k;
    for (k = 0; k < N_STATES; k++)
        if (modelStateVR[k] == vr) return true;
#else
    (void)vr;
#endif
    return false;
}

/* May this element be set in the current state?  (FMI 3.0, 2.3: Instantiated, Initialization
 * Mode and Event Mode; 3.2.1 Continuous-Time Mode; 4.2.1 Step Mode.) */
static bool settable(ModelInstance *inst, const char *fn, fmi3ValueReference vr,
                     const Fmi3Variable *var, const VariableInfo *v, bool state) {
    int allowed = 0;
    const char *never = NULL;
    if (v->variability == VariabilityConstant) never = "it is a constant";
    else if (v->causality == CausalityCalculatedParameter) never = "it is a calculated parameter";
    else if (v->causality == CausalityParameter)
        allowed = Instantiated | InitializationMode
                  | (v->variability == VariabilityTunable ? (EventMode | StepComplete) : 0);
    else if (v->causality == CausalityInput)
        allowed = Instantiated | InitializationMode | EventMode | StepComplete
                  | (v->variability == VariabilityContinuous ? ContinuousTimeMode : 0);
    else if (state && v->initial == InitialCalculated)
        never = "its start value is calculated from parameters (initial=\"calculated\")";
    else if (state)   /* its start; in ME, the state itself (a reinit() state not in Event Mode) */
        allowed = Instantiated | InitializationMode
                  | (inst->type == fmi2ModelExchange ? ContinuousTimeMode | (var->reinit ? 0 : EventMode) : 0);
    else
        never = "it is computed by the model";
    if (never) {
        logError(inst, "%s: cannot set %s (value reference %u, causality %s, variability %s): %s", fn,
                 v->name, (unsigned)vr, hexlowCausalityName(v->causality),
                 hexlowVariabilityName(v->variability), never);
        return false;
    }
    if (!(inst->s.state & allowed)) {
        logError(inst, "%s: cannot set %s (value reference %u, causality %s, variability %s) in "
                 "state %s", fn, v->name, (unsigned)vr, hexlowCausalityName(v->causality),
                 hexlowVariabilityName(v->variability), stateName3(inst->s.state));
        return false;
    }
    return true;
}

/* Finite and within [min, max]; otherwise logged and refused. */
static bool acceptable(ModelInstance *inst, const char *fn, fmi3ValueReference vr,
                       const VariableInfo *v, double x) {
    if (!isfinite(x)) {
        logError(inst, "%s: %s (value reference %u) = %.16g is not finite; value not set", fn,
                 v->name, (unsigned)vr, x);
        return false;
    }
    if (x < v->min || x > v->max) {
        logError(inst, "%s: %s (value reference %u) = %.16g is outside [%.16g, %.16g]; value not "
                 "set", fn, v->name, (unsigned)vr, x, v->min, v->max);
        return false;
    }
    return true;
}

/* The set functions validate the whole call (every element) before storing anything, so a
 * refused call leaves every value as it was. */
#define SETTER_BODY(T, wanted, info, array, stateCheck, store, discrete)                          \
    size_t k, e, n;                                                                               \
    BEGIN(fmi3Set##T, MASK_fmi3Set, FOR_BOTH);                                                    \
    if (!checkReferences(inst, "fmi3Set" #T, #T, (wanted), vr, nvr, nValues)) return fmi3Error;   \
    if (nValues > 0 && nullArg(inst, "fmi3Set" #T, "values[]", values)) return fmi3Error;        \
    for (k = 0, n = 0; k < nvr; k++) {                                                            \
        const Fmi3Variable *var = &modelVariables3[vr[k]];                                        \
        for (e = 0; e < var->count; e++, n++) {                                                   \
            const fmi2ValueReference s = var->kind == Fmi3KindModel ? modelElements3[var->first + e] : 0; \
            const VariableInfo *v = &info[s];                                                     \
            if (var->kind != Fmi3KindModel) {                                                     \
                logError(inst, "fmi3Set" #T ": cannot set %s (value reference %u): %s", var->name, \
                         (unsigned)vr[k], var->kind == Fmi3KindTime                               \
                         ? "it is the independent variable (fmi3EnterInitializationMode, "        \
                           "fmi3SetTime and fmi3DoStep set it)"                                    \
                         : "it is an event indicator, computed by the model");                    \
                return fmi3Error;                                                                 \
            }                                                                                     \
            if (!settable(inst, "fmi3Set" #T, vr[k], var, v, stateCheck)                          \
                || !acceptable(inst, "fmi3Set" #T, vr[k], v, (double)values[n]))                  \
                return fmi3Error;                                                                 \
        }                                                                                         \
    }                                                                                             \
    for (k = 0, n = 0; k < nvr; k++) {                                                            \
        const Fmi3Variable *var = &modelVariables3[vr[k]];                                        \
        for (e = 0; e < var->count; e++, n++) {                                                   \
            const fmi2ValueReference s = modelElements3[var->first + e];                          \
            if (info[s].causality == CausalityInput && inst->s.d.array[s] != (store)) {          \
                inst->s.inputsChanged = true;                                                     \
                if (discrete) inst->s.discreteInputsChanged = true;                               \
            }                                                                                     \
            inst->s.d.array[s] = (store);                                                         \
        }                                                                                         \
    }                                                                                             \
    if (nvr > 0) inst->s.isDirtyValues = true;                                                    \
    return fmi3OK

fmi3Status fmi3SetFloat64(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                          const fmi3Float64 values[], size_t nValues) {
    SETTER_BODY(Float64, Fmi3Float64, modelRealInfo, r, isState(s), values[n], false);
}

fmi3Status fmi3SetInt32(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                        const fmi3Int32 values[], size_t nValues) {
    SETTER_BODY(Int32, Fmi3Int32, modelIntegerInfo, i, false, (fmi2Integer)values[n], true);
}

fmi3Status fmi3SetInt64(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                        const fmi3Int64 values[], size_t nValues) {
    /* Enumerations: within [min, max] (acceptable), which lies within Int32 */
    SETTER_BODY(Int64, Fmi3Enumeration, modelIntegerInfo, i, false, (fmi2Integer)values[n], true);
}

fmi3Status fmi3SetBoolean(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                          const fmi3Boolean values[], size_t nValues) {
    SETTER_BODY(Boolean, Fmi3Boolean, modelBooleanInfo, b, false,
                (values[n] ? fmi2True : fmi2False), true);
}

#define DEFINE_ABSENT_SETTER(T)                                                                 \
    fmi3Status fmi3Set##T(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,     \
                          const fmi3##T values[], size_t nValues) {                             \
        BEGIN(fmi3Set##T, MASK_fmi3Set, FOR_BOTH);                                              \
        (void)values;                                                                           \
        return checkReferences(inst, "fmi3Set" #T, #T, -1, vr, nvr, nValues) ? fmi3OK : fmi3Error; \
    }

DEFINE_ABSENT_SETTER(Float32)
DEFINE_ABSENT_SETTER(Int8)
DEFINE_ABSENT_SETTER(UInt8)
DEFINE_ABSENT_SETTER(Int16)
DEFINE_ABSENT_SETTER(UInt16)
DEFINE_ABSENT_SETTER(UInt32)
DEFINE_ABSENT_SETTER(UInt64)
DEFINE_ABSENT_SETTER(String)

fmi3Status fmi3SetBinary(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                         const size_t valueSizes[], const fmi3Binary values[], size_t nValues) {
    BEGIN(fmi3SetBinary, MASK_fmi3Set, FOR_BOTH);
    (void)valueSizes; (void)values;
    return checkReferences(inst, "fmi3SetBinary", "Binary", -1, vr, nvr, nValues) ? fmi3OK : fmi3Error;
}

/* ------------------------------------------------------------------------- */
/* Clocks                                                                     */
/* ------------------------------------------------------------------------- */

static bool checkClocks(ModelInstance *inst, const char *fn, const fmi3ValueReference vr[],
                        size_t nvr) {
    return checkReferences(inst, fn, "Clock", Fmi3Clock, vr, nvr, nvr);
}

fmi3Status fmi3GetClock(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                        fmi3Clock values[]) {
    size_t k;
    BEGIN(fmi3GetClock, MASK_fmi3GetClock, FOR_BOTH);
    if (!checkClocks(inst, "fmi3GetClock", vr, nvr)) return fmi3Error;
    if (nvr > 0 && nullArg(inst, "fmi3GetClock", "values[]", values)) return fmi3Error;
    for (k = 0; k < nvr; k++) {
#if N_SAMPLES > 0
        values[k] = inst->s.d.sampleActive[modelVariables3[vr[k]].first] ? fmi3ClockActive
                                                                          : fmi3ClockInactive;
#else
        values[k] = fmi3ClockInactive;
#endif
    }
    return fmi3OK;
}

fmi3Status fmi3SetClock(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                        const fmi3Clock values[]) {
    size_t k;
    BEGIN(fmi3SetClock, MASK_fmi3SetClock, FOR_BOTH);
    if (!checkClocks(inst, "fmi3SetClock", vr, nvr)) return fmi3Error;
    if (nvr > 0 && nullArg(inst, "fmi3SetClock", "values[]", values)) return fmi3Error;
#if N_SAMPLES > 0
    for (k = 0; k < nvr; k++) {   /* every one checked before any is activated */
        const size_t j = modelVariables3[vr[k]].first;
        const double tick = nextTick(&inst->s.d, j), t = inst->s.d.time;
        if (values[k] && fabs(t - tick) > clockTolerance(tick)) {
            logError(inst, "fmi3SetClock: %s (value reference %u, sample(%.16g, %.16g)) activated "
                     "at t = %.16g, but its next tick is at t = %.16g", modelVariables3[vr[k]].name,
                     (unsigned)vr[k], inst->s.d.sampleStart[j], inst->s.d.sampleInterval[j], t, tick);
            return fmi3Error;
        }
        if (!values[k] && inst->s.d.sampleActive[j]) {
            logError(inst, "fmi3SetClock: %s (value reference %u) cannot be deactivated "
                     "(canBeDeactivated is false)", modelVariables3[vr[k]].name, (unsigned)vr[k]);
            return fmi3Error;
        }
    }
    for (k = 0; k < nvr; k++)
        if (values[k]) {
            inst->s.d.sampleActive[modelVariables3[vr[k]].first] = fmi2True;
            w->clockPending = true;
            inst->s.isDirtyValues = true;
            logEvent(inst, "fmi3SetClock: %s active at t = %.16g", modelVariables3[vr[k]].name,
                     inst->s.d.time);
        }
#else
    (void)k;
#endif
    return fmi3OK;
}

fmi3Status fmi3GetIntervalDecimal(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                                  fmi3Float64 intervals[], fmi3IntervalQualifier qualifiers[]) {
    size_t k;
    BEGIN(fmi3GetIntervalDecimal, MASK_fmi3Clocks, FOR_BOTH);
    if (!checkClocks(inst, "fmi3GetIntervalDecimal", vr, nvr)) return fmi3Error;
    if (nvr > 0 && (nullArg(inst, "fmi3GetIntervalDecimal", "intervals[]", intervals)
                    || nullArg(inst, "fmi3GetIntervalDecimal", "qualifiers[]", qualifiers)))
        return fmi3Error;
    /* the intervals are parameter expressions, computed with the calculated parameters */
    if (!readyToRead(inst, "fmi3GetIntervalDecimal", nvr)) return fmi3Error;
    for (k = 0; k < nvr; k++) {
#if N_SAMPLES > 0
        intervals[k] = inst->s.d.sampleInterval[modelVariables3[vr[k]].first];
#else
        intervals[k] = 0.0;
#endif
        /* fixed: known from Initialization Mode on, and unchanged after it */
        qualifiers[k] = inst->s.state == InitializationMode ? fmi3IntervalChanged
                                                            : fmi3IntervalUnchanged;
    }
    return fmi3OK;
}

fmi3Status fmi3GetShiftDecimal(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                               fmi3Float64 shifts[]) {
    size_t k;
    BEGIN(fmi3GetShiftDecimal, MASK_fmi3Clocks, FOR_BOTH);
    if (!checkClocks(inst, "fmi3GetShiftDecimal", vr, nvr)) return fmi3Error;
    if (nvr > 0 && nullArg(inst, "fmi3GetShiftDecimal", "shifts[]", shifts)) return fmi3Error;
    if (!readyToRead(inst, "fmi3GetShiftDecimal", nvr)) return fmi3Error;
    for (k = 0; k < nvr; k++) {
#if N_SAMPLES > 0
        /* the first tick at or after the start time (as hexlowInitialize schedules it) */
        const size_t j = modelVariables3[vr[k]].first;
        const double start = inst->s.d.sampleStart[j], interval = inst->s.d.sampleInterval[j];
        double n = ceil((inst->s.startTime - start) / interval - 1e-9);
        if (!(n > 0.0)) n = 0.0;
        shifts[k] = start + n * interval - inst->s.startTime;
#else
        shifts[k] = 0.0;
#endif
    }
    return fmi3OK;
}

#define FIXED_CLOCKS "the clocks' intervals and first ticks are fixed by the model's parameters " \
                     "(intervalVariability fixed, no intervalDecimal): read them with " \
                     "fmi3GetIntervalDecimal and fmi3GetShiftDecimal"

fmi3Status fmi3GetIntervalFraction(fmi3Instance instance, const fmi3ValueReference vr[],
                                   size_t nvr, fmi3UInt64 counters[], fmi3UInt64 resolutions[],
                                   fmi3IntervalQualifier qualifiers[]) {
    BEGIN(fmi3GetIntervalFraction, MASK_fmi3Unsupported, FOR_BOTH);
    (void)vr; (void)nvr; (void)counters; (void)resolutions; (void)qualifiers;
    return notSupported(inst, "fmi3GetIntervalFraction", "supportsFraction is false: use "
                        "fmi3GetIntervalDecimal");
}

fmi3Status fmi3GetShiftFraction(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                                fmi3UInt64 counters[], fmi3UInt64 resolutions[]) {
    BEGIN(fmi3GetShiftFraction, MASK_fmi3Unsupported, FOR_BOTH);
    (void)vr; (void)nvr; (void)counters; (void)resolutions;
    return notSupported(inst, "fmi3GetShiftFraction", "supportsFraction is false: use "
                        "fmi3GetShiftDecimal");
}

fmi3Status fmi3SetIntervalDecimal(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                                  const fmi3Float64 intervals[]) {
    BEGIN(fmi3SetIntervalDecimal, MASK_fmi3Unsupported, FOR_BOTH);
    (void)vr; (void)nvr; (void)intervals;
    return notSupported(inst, "fmi3SetIntervalDecimal", FIXED_CLOCKS);
}

fmi3Status fmi3SetIntervalFraction(fmi3Instance instance, const fmi3ValueReference vr[],
                                   size_t nvr, const fmi3UInt64 counters[],
                                   const fmi3UInt64 resolutions[]) {
    BEGIN(fmi3SetIntervalFraction, MASK_fmi3Unsupported, FOR_BOTH);
    (void)vr; (void)nvr; (void)counters; (void)resolutions;
    return notSupported(inst, "fmi3SetIntervalFraction", FIXED_CLOCKS);
}

fmi3Status fmi3SetShiftDecimal(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                               const fmi3Float64 shifts[]) {
    BEGIN(fmi3SetShiftDecimal, MASK_fmi3Unsupported, FOR_BOTH);
    (void)vr; (void)nvr; (void)shifts;
    return notSupported(inst, "fmi3SetShiftDecimal", FIXED_CLOCKS);
}

fmi3Status fmi3SetShiftFraction(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                                const fmi3UInt64 counters[], const fmi3UInt64 resolutions[]) {
    BEGIN(fmi3SetShiftFraction, MASK_fmi3Unsupported, FOR_BOTH);
    (void)vr; (void)nvr; (void)counters; (void)resolutions;
    return notSupported(inst, "fmi3SetShiftFraction", FIXED_CLOCKS);
}

fmi3Status fmi3ActivateModelPartition(fmi3Instance instance, fmi3ValueReference clockReference,
                                      fmi3Float64 activationTime) {
    BEGIN(fmi3ActivateModelPartition, MASK_fmi3Unsupported, FOR_BOTH);
    (void)clockReference; (void)activationTime;
    return notSupported(inst, "fmi3ActivateModelPartition", "Scheduled Execution is not "
                        "implemented");
}

/* ------------------------------------------------------------------------- */
/* Dependencies, derivatives, configuration                                   */
/* ------------------------------------------------------------------------- */

fmi3Status fmi3GetNumberOfVariableDependencies(fmi3Instance instance,
                                               fmi3ValueReference valueReference,
                                               size_t *nDependencies) {
    BEGIN(fmi3GetNumberOfVariableDependencies, MASK_fmi3Unsupported, FOR_BOTH);
    (void)valueReference; (void)nDependencies;
    return notSupported(inst, "fmi3GetNumberOfVariableDependencies", "providesPerElementDependencies "
                        "is false: the dependencies are those of <ModelStructure>");
}

fmi3Status fmi3GetVariableDependencies(fmi3Instance instance, fmi3ValueReference dependent,
                                       size_t elementIndicesOfDependent[],
                                       fmi3ValueReference independents[],
                                       size_t elementIndicesOfIndependents[],
                                       fmi3DependencyKind dependencyKinds[], size_t nDependencies) {
    BEGIN(fmi3GetVariableDependencies, MASK_fmi3Unsupported, FOR_BOTH);
    (void)dependent; (void)elementIndicesOfDependent; (void)independents;
    (void)elementIndicesOfIndependents; (void)dependencyKinds; (void)nDependencies;
    return notSupported(inst, "fmi3GetVariableDependencies", "providesPerElementDependencies is "
                        "false: the dependencies are those of <ModelStructure>");
}

fmi3Status fmi3GetDirectionalDerivative(fmi3Instance instance, const fmi3ValueReference unknowns[],
                                        size_t nUnknowns, const fmi3ValueReference knowns[],
                                        size_t nKnowns, const fmi3Float64 seed[], size_t nSeed,
                                        fmi3Float64 sensitivity[], size_t nSensitivity) {
    BEGIN(fmi3GetDirectionalDerivative, MASK_fmi3Unsupported, FOR_BOTH);
    (void)unknowns; (void)nUnknowns; (void)knowns; (void)nKnowns; (void)seed; (void)nSeed;
    (void)sensitivity; (void)nSensitivity;
    return notSupported(inst, "fmi3GetDirectionalDerivative", "providesDirectionalDerivatives is "
                        "false");
}

fmi3Status fmi3GetAdjointDerivative(fmi3Instance instance, const fmi3ValueReference unknowns[],
                                    size_t nUnknowns, const fmi3ValueReference knowns[],
                                    size_t nKnowns, const fmi3Float64 seed[], size_t nSeed,
                                    fmi3Float64 sensitivity[], size_t nSensitivity) {
    BEGIN(fmi3GetAdjointDerivative, MASK_fmi3Unsupported, FOR_BOTH);
    (void)unknowns; (void)nUnknowns; (void)knowns; (void)nKnowns; (void)seed; (void)nSeed;
    (void)sensitivity; (void)nSensitivity;
    return notSupported(inst, "fmi3GetAdjointDerivative", "providesAdjointDerivatives is false");
}

fmi3Status fmi3EnterConfigurationMode(fmi3Instance instance) {
    BEGIN(fmi3EnterConfigurationMode, MASK_fmi3Unsupported, FOR_BOTH);
    return notSupported(inst, "fmi3EnterConfigurationMode", "the FMU has no structural parameters "
                        "(the model's structural parameters are constants of the FMU)");
}

fmi3Status fmi3ExitConfigurationMode(fmi3Instance instance) {
    BEGIN(fmi3ExitConfigurationMode, MASK_fmi3Unsupported, FOR_BOTH);
    return notSupported(inst, "fmi3ExitConfigurationMode", "the FMU has no Configuration Mode");
}

fmi3Status fmi3EvaluateDiscreteStates(fmi3Instance instance) {
    BEGIN(fmi3EvaluateDiscreteStates, MASK_fmi3Unsupported, FOR_BOTH);
    return notSupported(inst, "fmi3EvaluateDiscreteStates", "providesEvaluateDiscreteStates is "
                        "false: fmi3UpdateDiscreteStates computes them");
}

/* ------------------------------------------------------------------------- */
/* FMU states (cosimulation.c; a byte copy of the instance's data)            */
/* ------------------------------------------------------------------------- */

fmi3Status fmi3GetFMUState(fmi3Instance instance, fmi3FMUState *FMUState) {
    BEGIN(fmi3GetFMUState, MASK_fmi3FMUState, FOR_BOTH);
    if (nullArg(inst, "fmi3GetFMUState", "FMUState", FMUState)) return fmi3Error;
    return (fmi3Status)hexlowGetFMUstate(inst, FMUState);
}

fmi3Status fmi3SetFMUState(fmi3Instance instance, fmi3FMUState FMUState) {
    fmi2Status status;
    BEGIN(fmi3SetFMUState, MASK_fmi3FMUState, FOR_BOTH);
    status = hexlowSetFMUstate(inst, FMUState);
    if (status == fmi2OK) {   /* the Event Mode bookkeeping is not in the state: as converged */
        startEventMode(w);
        w->passes = 1;
        w->eventPending = false;
    }
    return (fmi3Status)status;
}

fmi3Status fmi3FreeFMUState(fmi3Instance instance, fmi3FMUState *FMUState) {
    BEGIN(fmi3FreeFMUState, MASK_fmi3FMUState, FOR_BOTH);
    if (nullArg(inst, "fmi3FreeFMUState", "FMUState", FMUState)) return fmi3Error;
    return (fmi3Status)hexlowFreeFMUstate(inst, FMUState);
}

fmi3Status fmi3SerializedFMUStateSize(fmi3Instance instance, fmi3FMUState FMUState, size_t *size) {
    BEGIN(fmi3SerializedFMUStateSize, MASK_fmi3FMUState, FOR_BOTH);
    if (nullArg(inst, "fmi3SerializedFMUStateSize", "FMUState", FMUState)
        || nullArg(inst, "fmi3SerializedFMUStateSize", "size", size))
        return fmi3Error;
    *size = hexlowSerializedSize();
    return fmi3OK;
}

fmi3Status fmi3SerializeFMUState(fmi3Instance instance, fmi3FMUState FMUState,
                                 fmi3Byte serializedState[], size_t size) {
    BEGIN(fmi3SerializeFMUState, MASK_fmi3FMUState, FOR_BOTH);
    if (nullArg(inst, "fmi3SerializeFMUState", "serializedState", serializedState)) return fmi3Error;
    return (fmi3Status)hexlowSerializeFMUstate(inst, FMUState, (fmi2Byte *)serializedState, size);
}

fmi3Status fmi3DeserializeFMUState(fmi3Instance instance, const fmi3Byte serializedState[],
                                   size_t size, fmi3FMUState *FMUState) {
    BEGIN(fmi3DeserializeFMUState, MASK_fmi3FMUState, FOR_BOTH);
    if (nullArg(inst, "fmi3DeserializeFMUState", "serializedState", serializedState)
        || nullArg(inst, "fmi3DeserializeFMUState", "FMUState", FMUState))
        return fmi3Error;
    return (fmi3Status)hexlowDeSerializeFMUstate(inst, (const fmi2Byte *)serializedState, size,
                                                 FMUState);
}

/* ------------------------------------------------------------------------- */
/* Event Mode (Model Exchange, and Co-Simulation with eventModeUsed)          */
/* ------------------------------------------------------------------------- */

fmi3Status fmi3UpdateDiscreteStates(fmi3Instance instance, fmi3Boolean *discreteStatesNeedUpdate,
                                    fmi3Boolean *terminateSimulation,
                                    fmi3Boolean *nominalsOfContinuousStatesChanged,
                                    fmi3Boolean *valuesOfContinuousStatesChanged,
                                    fmi3Boolean *nextEventTimeDefined, fmi3Float64 *nextEventTime) {
    bool changed, moved;
    double next;
    BEGIN(fmi3UpdateDiscreteStates, MASK_fmi3UpdateDiscreteStates, FOR_BOTH);
    /* One pass of the event iteration per call; the importer calls again while
     * discreteStatesNeedUpdate.  A clock active in the pass is deactivated after it. */
    if (hexlowEventPass(inst, "fmi3UpdateDiscreteStates", &changed, &moved) != fmi2OK)
        return fmi3Error;
    deactivateClocks(w);
    w->passes++;
    w->needUpdate = changed;
    w->clockPending = false;
    w->reinitInEvent = w->reinitInEvent || moved;
    /* also where only discrete variables changed: the right-hand side jumps (as fmi2Functions.c) */
    inst->statesChangedInEvent = inst->statesChangedInEvent || moved || changed;
    /* time events; the clocks' ticks are announced by their intervals and shifts, not here */
#if MODEL_HAS_EVENTS
    next = inst->clocked ? modelNextTimeEvent(&inst->s.d) : hexlowNextEventTime(inst);
#else
    next = hexlowNextEventTime(inst);
#endif
    if (discreteStatesNeedUpdate) *discreteStatesNeedUpdate = changed ? fmi3True : fmi3False;
    if (terminateSimulation) *terminateSimulation = inst->s.terminateRequested ? fmi3True : fmi3False;
    if (nominalsOfContinuousStatesChanged) *nominalsOfContinuousStatesChanged = fmi3False;
    if (valuesOfContinuousStatesChanged)
        *valuesOfContinuousStatesChanged = inst->statesChangedInEvent ? fmi3True : fmi3False;
    if (nextEventTimeDefined) *nextEventTimeDefined = isfinite(next) ? fmi3True : fmi3False;
    if (nextEventTime) *nextEventTime = isfinite(next) ? next : 0.0;
    if (moved) logEvent(inst, "fmi3UpdateDiscreteStates: states reinitialized at t = %.16g",
                        inst->s.d.time);
    return fmi3OK;
}

fmi3Status fmi3EnterContinuousTimeMode(fmi3Instance instance) {
    BEGIN(fmi3EnterContinuousTimeMode, MASK_fmi3EnterContinuousTimeMode, FOR_ME);
    if (w->passes == 0 || w->needUpdate || w->clockPending) {
        logError(inst, "fmi3EnterContinuousTimeMode: illegal call sequence: the event iteration "
                 "at t = %.16g has not converged (call fmi3UpdateDiscreteStates until "
                 "discreteStatesNeedUpdate = fmi3False%s)", inst->s.d.time,
                 w->clockPending ? "; a clock was activated after its last call" : "");
        return fmi3Error;
    }
    if (tickDueNotActivated(w, "fmi3EnterContinuousTimeMode")) return fmi3Error;
    hexlowEndEvent(inst);   /* relations freeze; samples move on */
    inst->s.state = ContinuousTimeMode;
    return fmi3OK;
}

/* ------------------------------------------------------------------------- */
/* Model Exchange                                                             */
/* ------------------------------------------------------------------------- */

fmi3Status fmi3CompletedIntegratorStep(fmi3Instance instance, fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                                       fmi3Boolean *enterEventMode, fmi3Boolean *terminateSimulation) {
    (void)noSetFMUStatePriorToCurrentPoint;
    {
        BEGIN(fmi3CompletedIntegratorStep, MASK_fmi3CompletedIntegratorStep, FOR_ME);
        if (nullArg(inst, "fmi3CompletedIntegratorStep", "enterEventMode", enterEventMode)
            || nullArg(inst, "fmi3CompletedIntegratorStep", "terminateSimulation", terminateSimulation))
            return fmi3Error;
        *enterEventMode = fmi3False;
        *terminateSimulation = fmi3False;
        if (tickMissed(w, "fmi3CompletedIntegratorStep", inst->s.d.time)) return fmi3Error;
        /* an accepted step is where model assertions are checked in ME, and where each delay()
         * takes a sample */
        if (hexlowEnsureEvaluated(inst, "fmi3CompletedIntegratorStep") != fmi2OK)
            return (fmi3Status)hexlowFailedStep(inst, "fmi3CompletedIntegratorStep");
        HX_DELAY_RECORD(&inst->s.d);
        return fmi3OK;
    }
}

fmi3Status fmi3SetTime(fmi3Instance instance, fmi3Float64 time) {
    BEGIN(fmi3SetTime, MASK_fmi3SetTime, FOR_ME);
    if (!isfinite(time)) {
        logError(inst, "fmi3SetTime: time = %.16g is not finite", time);
        return fmi3Error;
    }
    /* no value past a clock's tick that was not activated may be computed */
    if (tickMissed(w, "fmi3SetTime", time)) return fmi3Error;
    inst->s.d.time = time;
    inst->s.isDirtyValues = true;
    return fmi3OK;
}

fmi3Status fmi3SetContinuousStates(fmi3Instance instance, const fmi3Float64 x[], size_t nx) {
    size_t k;
    BEGIN(fmi3SetContinuousStates, MASK_fmi3SetContinuousStates, FOR_ME);
    if (wrongSize(inst, "fmi3SetContinuousStates", "nContinuousStates", nx, N_STATES)) return fmi3Error;
    if (nx > 0 && nullArg(inst, "fmi3SetContinuousStates", "continuousStates[]", x)) return fmi3Error;
    inst->s.nonfiniteStates = false;
    for (k = 0; k < nx; k++)
        if (!isfinite(x[k])) {   /* after NaN derivatives (see fmi2SetContinuousStates) */
            hexlowLog(inst, fmi2Warning, LogStatusWarning, "fmi3SetContinuousStates: %s = %.16g "
                      "is not finite at t = %.16g", modelRealInfo[modelStateVR[k]].name, x[k],
                      inst->s.d.time);
            inst->s.nonfiniteStates = true;
        }
    for (k = 0; k < nx; k++) inst->s.d.r[modelStateVR[k]] = x[k];
    if (nx > 0) inst->s.isDirtyValues = true;
    return inst->s.nonfiniteStates ? fmi3Warning : fmi3OK;
}

fmi3Status fmi3GetContinuousStateDerivatives(fmi3Instance instance, fmi3Float64 derivatives[],
                                             size_t nx) {
    size_t k;
    fmi2Status status;
    BEGIN(fmi3GetContinuousStateDerivatives, MASK_fmi3GetContinuousStateDerivatives, FOR_ME);
    if (wrongSize(inst, "fmi3GetContinuousStateDerivatives", "nContinuousStates", nx, N_STATES))
        return fmi3Error;
    if (nx > 0 && nullArg(inst, "fmi3GetContinuousStateDerivatives", "derivatives[]", derivatives))
        return fmi3Error;
    status = hexlowEnsureEvaluated(inst, "fmi3GetContinuousStateDerivatives");
    if (status > fmi2Warning) return fmi3Error;
    for (k = 0; k < nx; k++) derivatives[k] = inst->s.d.r[modelDerivativeVR[k]];
    return (fmi3Status)status;   /* fmi3Warning: a loop failed, some derivatives are NaN */
}

fmi3Status fmi3GetEventIndicators(fmi3Instance instance, fmi3Float64 eventIndicators[], size_t ni) {
    BEGIN(fmi3GetEventIndicators, MASK_fmi3GetEventIndicators, FOR_ME);
    if (wrongSize(inst, "fmi3GetEventIndicators", "nEventIndicators", ni, N_EVENT_INDICATORS))
        return fmi3Error;
    if (ni > 0 && nullArg(inst, "fmi3GetEventIndicators", "eventIndicators[]", eventIndicators))
        return fmi3Error;
    return (fmi3Status)hexlowEventIndicators(inst, "fmi3GetEventIndicators", eventIndicators);
}

fmi3Status fmi3GetContinuousStates(fmi3Instance instance, fmi3Float64 x[], size_t nx) {
    size_t k;
    BEGIN(fmi3GetContinuousStates, MASK_fmi3GetContinuousStates, FOR_ME);
    if (wrongSize(inst, "fmi3GetContinuousStates", "nContinuousStates", nx, N_STATES)) return fmi3Error;
    if (nx > 0 && nullArg(inst, "fmi3GetContinuousStates", "continuousStates[]", x)) return fmi3Error;
    /* in initialization mode states with calculated start values depend on parameters that
     * may just have been set */
    if (hexlowEnsureEvaluated(inst, "fmi3GetContinuousStates") > fmi2Warning) return fmi3Error;
    for (k = 0; k < nx; k++) x[k] = inst->s.d.r[modelStateVR[k]];
    return fmi3OK;
}

fmi3Status fmi3GetNominalsOfContinuousStates(fmi3Instance instance, fmi3Float64 nominals[],
                                             size_t nx) {
    size_t k;
    BEGIN(fmi3GetNominalsOfContinuousStates, MASK_fmi3GetNominalsOfContinuousStates, FOR_ME);
    if (wrongSize(inst, "fmi3GetNominalsOfContinuousStates", "nContinuousStates", nx, N_STATES))
        return fmi3Error;
    if (nx > 0 && nullArg(inst, "fmi3GetNominalsOfContinuousStates", "nominals[]", nominals))
        return fmi3Error;
    for (k = 0; k < nx; k++) nominals[k] = modelStateNominal[k];
    return fmi3OK;
}

fmi3Status fmi3GetNumberOfEventIndicators(fmi3Instance instance, size_t *nEventIndicators) {
    BEGIN(fmi3GetNumberOfEventIndicators, MASK_fmi3GetNumbers, FOR_ME);
    if (nullArg(inst, "fmi3GetNumberOfEventIndicators", "nEventIndicators", nEventIndicators))
        return fmi3Error;
    *nEventIndicators = N_EVENT_INDICATORS;
    return fmi3OK;
}

fmi3Status fmi3GetNumberOfContinuousStates(fmi3Instance instance, size_t *nContinuousStates) {
    BEGIN(fmi3GetNumberOfContinuousStates, MASK_fmi3GetNumbers, FOR_ME);
    if (nullArg(inst, "fmi3GetNumberOfContinuousStates", "nContinuousStates", nContinuousStates))
        return fmi3Error;
    *nContinuousStates = N_STATES;
    return fmi3OK;
}

/* ------------------------------------------------------------------------- */
/* Co-Simulation                                                              */
/* ------------------------------------------------------------------------- */

fmi3Status fmi3EnterStepMode(fmi3Instance instance) {
    BEGIN(fmi3EnterStepMode, MASK_fmi3EnterStepMode, FOR_CS);
    if (tickDueNotActivated(w, "fmi3EnterStepMode")) return fmi3Error;
    if (w->passes == 0 || w->needUpdate || w->clockPending) {
        /* the importer left the event iteration before it converged: the FMU's own integrator
         * starts afresh after it, so it is completed here (as without Event Mode) */
        bool moved;
        if (hexlowEventIteration(inst, "fmi3EnterStepMode", &moved) != fmi2OK) return fmi3Error;
        deactivateClocks(w);
        w->reinitInEvent = w->reinitInEvent || moved;
    }
    hexlowEndEvent(inst);
    inst->s.inputsChanged = false;
    inst->s.discreteInputsChanged = false;
    if (w->eventPending || w->reinitInEvent) {   /* after a state or time event, or a reinit() */
        inst->s.hNext = 0.0;
        inst->s.jacValid = false;
    }
    w->eventPending = false;
    inst->s.state = StepComplete;
    return fmi3OK;
}

fmi3Status fmi3GetOutputDerivatives(fmi3Instance instance, const fmi3ValueReference vr[],
                                    size_t nvr, const fmi3Int32 orders[], fmi3Float64 values[],
                                    size_t nValues) {
    BEGIN(fmi3GetOutputDerivatives, MASK_fmi3GetOutputDerivatives, FOR_CS);
    (void)vr; (void)orders; (void)values; (void)nValues;
    if (nvr == 0) return fmi3OK;
    return notSupported(inst, "fmi3GetOutputDerivatives", "maxOutputDerivativeOrder is 0");
}

fmi3Status fmi3DoStep(fmi3Instance instance, fmi3Float64 currentCommunicationPoint,
                      fmi3Float64 communicationStepSize, fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                      fmi3Boolean *eventHandlingNeeded, fmi3Boolean *terminateSimulation,
                      fmi3Boolean *earlyReturn, fmi3Float64 *lastSuccessfulTime) {
    double t, end, reached;
    bool pending;
    StepEvents mode;
    fmi2Status status;
    (void)noSetFMUStatePriorToCurrentPoint;   /* states are cheap copies anyway */
    {
        BEGIN(fmi3DoStep, MASK_fmi3DoStep, FOR_CS);
        if (nullArg(inst, "fmi3DoStep", "eventHandlingNeeded", eventHandlingNeeded)
            || nullArg(inst, "fmi3DoStep", "terminateSimulation", terminateSimulation)
            || nullArg(inst, "fmi3DoStep", "earlyReturn", earlyReturn)
            || nullArg(inst, "fmi3DoStep", "lastSuccessfulTime", lastSuccessfulTime))
            return fmi3Error;
        t = inst->s.d.time;
        if (!isfinite(communicationStepSize) || communicationStepSize <= 0.0) {
            logError(inst, "fmi3DoStep: communicationStepSize = %.16g must be positive and finite",
                     communicationStepSize);
            return fmi3Error;
        }
        if (!(fabs(currentCommunicationPoint - t) <= 1e-9 * fmax(1.0, fabs(t)))) {
            logError(inst, "fmi3DoStep: currentCommunicationPoint = %.16g differs from the FMU's "
                     "time t = %.16g", currentCommunicationPoint, t);
            return fmi3Error;
        }
        end = currentCommunicationPoint + communicationStepSize;
        if (inst->s.stopTimeDefined && end > inst->s.stopTime + 1e-9 * fmax(1.0, fabs(inst->s.stopTime))) {
            logError(inst, "fmi3DoStep: step to t = %.16g goes beyond stopTime = %.16g", end,
                     inst->s.stopTime);
            return fmi3Error;
        }
        if (w->eventPending) {
            logError(inst, "fmi3DoStep: the event at t = %.16g (eventHandlingNeeded = fmi3True) "
                     "was not handled: call fmi3EnterEventMode, fmi3UpdateDiscreteStates and "
                     "fmi3EnterStepMode first", w->pendingTime);
            return fmi3Error;
        }
        if (tickMissed(w, "fmi3DoStep", t) || (inst->clocked && tickDueNotActivated(w, "fmi3DoStep")))
            return fmi3Error;
        /* with Event Mode and early return, at an event; early return alone, after it */
        mode = w->earlyReturnAllowed ? (w->eventModeUsed ? ReturnAtEvent : ReturnAfterEvent)
                                     : StepThroughEvents;
        status = hexlowStep(inst, currentCommunicationPoint, communicationStepSize, mode, &pending,
                            &reached);
        if (status != fmi2OK) return (fmi3Status)status;
        w->eventPending = pending;
        w->pendingTime = reached;
        *eventHandlingNeeded = pending ? fmi3True : fmi3False;
        *terminateSimulation = inst->s.terminateRequested ? fmi3True : fmi3False;
        *earlyReturn = reached < end - 1e-12 * fmax(1.0, fabs(end)) ? fmi3True : fmi3False;
        *lastSuccessfulTime = reached;
        if (pending || *earlyReturn)
            logEvent(inst, "fmi3DoStep: returns at t = %.16g%s", reached,
                     pending ? ", an event to handle in Event Mode" : ", after an event");
        return fmi3OK;
    }
}
