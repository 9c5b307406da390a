/* cosimulation.h -- the HexLow model instance and the services the FMI layer
 * (fmi2Functions.c) builds on: instance lifecycle, logging, evaluation with
 * result checks, FMU-state snapshots and the fixed-step Co-Simulation solver.
 *
 * Generic: nothing here knows a variable name; everything model-specific comes
 * from model.h / config.h. */
#ifndef HEXLOW_COSIMULATION_H
#define HEXLOW_COSIMULATION_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "model.h"

/* Array length that stays legal C when a count is 0. */
#define HEXLOW_DIM(n) ((n) > 0 ? (n) : 1)

/* The FMI function a message names: FMI 2.0's, or FMI 3.0's in the FMI 3.0 build. */
#if defined(FMI_VERSION) && FMI_VERSION == 3
#define HEXLOW_FMI(name2, name3) name3
#else
#define HEXLOW_FMI(name2, name3) name2
#endif

/* FMI 2.0 states (union of the ME and CS state machines).  Bit flags so that
 * each FMI function can declare the set of states it may be called in.
 * StepInProgress exists in the spec only for asynchronous fmi2DoStep, which
 * this framework does not support: no instance is ever in that state. */
typedef enum {
    StartAndEnd        = 1 << 0,
    Instantiated       = 1 << 1,
    InitializationMode = 1 << 2,
    EventMode          = 1 << 3,  /* ME */
    ContinuousTimeMode = 1 << 4,  /* ME */
    StepComplete       = 1 << 5,  /* CS */
    StepInProgress     = 1 << 6,  /* CS, never entered */
    StepFailed         = 1 << 7,  /* CS */
    StepCanceled       = 1 << 8,  /* CS */
    Terminated         = 1 << 9,
    Error              = 1 << 10,
    Fatal              = 1 << 11
} ModelState;

/* Log categories, in the order of <LogCategories> in modelDescription.xml. */
typedef enum {
    LogEvents,
    LogStatusWarning,
    LogStatusError,
    LogAll,
    N_LOG_CATEGORIES
} LogCategory;

extern const char *const hexlowLogCategoryNames[N_LOG_CATEGORIES];

/* Everything that defines the instance's behaviour, and nothing else (no
 * pointers): an FMU state is a byte copy of this struct, which is what makes
 * get/set and serialize/deserialize reproduce a trajectory bit for bit. */
typedef struct {
    ModelData d;
    ModelState state;
    bool isDirtyValues;        /* inputs/parameters/time/states changed since the last evaluation */
    bool nonfiniteStates;      /* ME: the importer set a NaN state (after NaN derivatives) */
    double startTime;
    bool stopTimeDefined;
    double stopTime;
    bool toleranceDefined;
    double tolerance;
    uint64_t nSteps;           /* CS: number of successful fmi2DoStep calls */
    double lastSuccessfulTime; /* CS: end of the last successful communication step */
    double hNext;              /* CS adaptive integrator: the step it would take next (0: none yet) */
    bool inputsChanged;        /* an input got a new value since the last event or step */
    bool discreteInputsChanged; /* an Integer or Boolean one */
    bool terminateRequested;   /* a terminate() or failed event iteration asked to stop */
    uint64_t nEvents;          /* events handled (state, time and step events) */
    uint64_t nIntegratorSteps; /* CS: accepted steps of the integrator */
    uint64_t nRejectedSteps;   /* CS: rejected attempts of the adaptive integrator */
    uint64_t nJacobians;       /* CS: Jacobians of the adaptive integrator */
    /* CS adaptive integrator: df/dx (column-major), kept from step to step while Newton
     * converges with it; part of the FMU state, so that a restored state steps the same */
    bool jacValid;
    double jac[HEXLOW_DIM(N_STATES) * HEXLOW_DIM(N_STATES)];
} InstanceData;

typedef struct {
    InstanceData s;
    fmi2Type type;
    char *instanceName;
    fmi2CallbackFunctions cb;  /* a copy: the environment's struct may be temporary */
    void *fmuStates;           /* the FMU states this instance made, freed with it */
    void *nextLive;            /* the library's list of live instances (fmi2FreeInstance) */
    bool logOn[N_LOG_CATEGORIES];
    bool statesChangedInEvent;  /* ME: a reinit() or a discrete change in the current event */
    /* CS solver workspace (not part of the FMU state) */
    double rkXStart[HEXLOW_DIM(N_STATES)];  /* states at the communication point */
    double rkX0[HEXLOW_DIM(N_STATES)];      /* states at the start of a (sub)step */
    double rkK[4][HEXLOW_DIM(N_STATES)];    /* RK4 stages; TR-BDF2 stage values and slopes */
    double wsF0[HEXLOW_DIM(N_STATES)];      /* TR-BDF2: f at the step start */
    double wsF1[HEXLOW_DIM(N_STATES)];      /* scratch: Jacobian columns, interpolated states */
    double wsF2[HEXLOW_DIM(N_STATES)];      /* f in Newton's iterations */
    double wsEst[HEXLOW_DIM(N_STATES)];     /* the local error estimate */
    double wsX[HEXLOW_DIM(N_STATES)];       /* the step's new states; perturbed states */
    double wsDx[HEXLOW_DIM(N_STATES)];      /* Newton's corrections */
    double wsW[HEXLOW_DIM(N_STATES) * HEXLOW_DIM(N_STATES)];  /* LU of I - h*d*J */
    int wsPivot[HEXLOW_DIM(N_STATES)];
    double zNew[HEXLOW_DIM(N_EVENT_INDICATORS)];  /* event indicators at a trial point */
    /* FMI 3.0 (fmi3Functions.c): each sample() is an input clock that the importer activates
     * (fmi3SetClock) in Event Mode, not a time event of the FMU's own */
    bool clocked;
} ModelInstance;

/* Names of states and base-type attributes, for messages. */
const char *hexlowStateName(ModelState state);
const char *hexlowCausalityName(Causality c);
const char *hexlowVariabilityName(Variability v);

/* Instance lifecycle.  hexlowCreateInstance logs through `functions` and
 * returns NULL if anything is wrong. */
ModelInstance *hexlowCreateInstance(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                                    const fmi2CallbackFunctions *functions, fmi2Boolean loggingOn);
void hexlowFreeInstance(ModelInstance *inst);
/* Start values, time 0, no experiment set up: the state after fmi2Instantiate. */
void hexlowResetInstance(ModelInstance *inst);

/* Logging.  Safe with a NULL logger.  Errors and warnings are reported under
 * logStatusError / logStatusWarning, events under logEvents, chatter only
 * under logAll. */
void hexlowLog(const ModelInstance *inst, fmi2Status status, LogCategory category,
               const char *fmt, ...)
#if defined(__MINGW32__)   /* gnu_printf with __USE_MINGW_ANSI_STDIO (%zu), else ms_printf */
    __attribute__((format(__MINGW_PRINTF_FORMAT, 4, 5)))
#elif defined(__GNUC__)
    __attribute__((format(printf, 4, 5)))
#endif
    ;
#define logError(inst, ...) hexlowLog((inst), fmi2Error, LogStatusError, __VA_ARGS__)
#define logEvent(inst, ...) hexlowLog((inst), fmi2OK, LogEvents, __VA_ARGS__)
#define logDebug(inst, ...) hexlowLog((inst), fmi2OK, LogAll, __VA_ARGS__)

fmi2Status hexlowSetDebugLogging(ModelInstance *inst, fmi2Boolean loggingOn,
                                 size_t nCategories, const fmi2String categories[]);

/* Evaluation: modelCalculateParameters (initialization mode only), then
 * modelEvaluate, then the non-finite check and modelCheck.  On failure the
 * instance moves to Error and fmi2Error is returned; `caller` names the FMI
 * function in messages. */
fmi2Status hexlowEvaluate(ModelInstance *inst, const char *caller);
/* Evaluate only if something changed since the last evaluation, and never in
 * Error (there the last values stay readable as they are). */
fmi2Status hexlowEnsureEvaluated(ModelInstance *inst, const char *caller);
/* fmi2Error if a Real output/local/calculated parameter or a derivative is
 * not finite (logged with name, value and time). */
fmi2Status hexlowCheckFinite(ModelInstance *inst, const char *caller);
fmi2Status hexlowRunModelCheck(ModelInstance *inst, const char *caller);

/* FMU states: an opaque heap blob holding a tag and an InstanceData copy. */
fmi2Status hexlowGetFMUstate(ModelInstance *inst, fmi2FMUstate *FMUstate);
fmi2Status hexlowSetFMUstate(ModelInstance *inst, fmi2FMUstate FMUstate);
fmi2Status hexlowFreeFMUstate(ModelInstance *inst, fmi2FMUstate *FMUstate);
size_t hexlowSerializedSize(void);
fmi2Status hexlowSerializeFMUstate(ModelInstance *inst, fmi2FMUstate FMUstate,
                                   fmi2Byte serializedState[], size_t size);
fmi2Status hexlowDeSerializeFMUstate(ModelInstance *inst, const fmi2Byte serializedState[],
                                     size_t size, fmi2FMUstate *FMUstate);
/* Every FMU state the instance still owns, freed (fmi2FreeInstance). */
void hexlowFreeAllFMUstates(ModelInstance *inst);

/* Events.  hexlowBeginEvent marks the samples due at the current time;
 * hexlowEventPass runs one event-iteration pass (pre := current, equations,
 * when clauses) and says whether a discrete variable changed (another pass is
 * needed) and whether a reinit() changed the states; hexlowEventIteration
 * repeats passes until nothing changes; hexlowEndEvent advances the samples
 * and freezes the relations for continuous time.  hexlowNextEventTime is the
 * next time event after the current time, INFINITY if none. */
/* ME: the error at a completed integrator step whose evaluation failed (hexlowEnsureEvaluated
 * not fmi2OK: an algebraic loop's warning, in continuous time, is an error there). */
fmi2Status hexlowFailedStep(ModelInstance *inst, const char *caller);
void hexlowBeginEvent(ModelInstance *inst);
fmi2Status hexlowEventPass(ModelInstance *inst, const char *caller, bool *changed,
                           bool *statesChanged);
fmi2Status hexlowEventIteration(ModelInstance *inst, const char *caller, bool *statesChanged);
void hexlowEndEvent(ModelInstance *inst);
double hexlowNextEventTime(const ModelInstance *inst);
/* Whether a frozen relation differs from its indicator at the current (evaluated) point: an
 * indicator that left exactly zero without changing sign (a stuck friction element's velocity
 * starting to move) is no zero crossing an importer's root finder sees; ME asks for an event at
 * the next completed step instead. */
bool hexlowRelationsCrossed(ModelInstance *inst);
/* Initialization: the equations and the when clauses with initial() true,
 * iterated to a fixed point; then the samples are set to their first instant. */
fmi2Status hexlowInitialize(ModelInstance *inst, const char *caller);
/* Event indicators at the current values (relations frozen). */
fmi2Status hexlowEventIndicators(ModelInstance *inst, const char *caller, double z[]);

/* Co-Simulation: one communication step, with the adaptive TR-BDF2
 * integrator (default) or the fixed-step RK4, events handled inside. */
fmi2Status hexlowDoStep(ModelInstance *inst, double currentCommunicationPoint,
                        double communicationStepSize);

/* FMI 3.0 Co-Simulation: what a step does at an event in (tc, tc + h]. */
typedef enum {
    StepThroughEvents,  /* handle each event and step on to tc + h (hexlowDoStep, FMI 2.0) */
    ReturnAfterEvent,   /* handle the first event, then return at its time (early return) */
    ReturnAtEvent       /* return at the first event before handling it: the importer's Event Mode
                         * handles it (early return with Event Mode) */
} StepEvents;

/* hexlowDoStep with a choice at events.  *reached: the time the step ended at (tc + h, or the
 * event it returned at); *eventPending: an event there is left for the importer's Event Mode
 * (mode ReturnAtEvent, or, with clocks, a clock's tick at the step's end).  With clocks, a tick
 * inside the step is an error unless mode is ReturnAtEvent. */
fmi2Status hexlowStep(ModelInstance *inst, double currentCommunicationPoint,
                      double communicationStepSize, StepEvents mode, bool *eventPending,
                      double *reached);

#endif /* HEXLOW_COSIMULATION_H */
