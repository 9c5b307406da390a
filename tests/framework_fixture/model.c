/* model.c -- hand-written fixture for the HexLow framework tests.
 *
 * Van der Pol oscillator with an input and a few extra variables that
 * exercise every corner of the framework:
 *
 *   der(x0) = x1
 *   der(x1) = mu*(1 - x0^2)*x1 - x0 + (flag ? u : 0)
 *   mu2     = 2*mu                 (calculated parameter)
 *   big     = x0 > 1               (Boolean output)
 *   assert(mu <= 100)              (modelCheck)
 *
 * Value references (one space per base type, each starting at 0) must match
 * modelDescription.xml. */
#include <math.h>

#include "model.h"

/* Fault injection for the harness's tests (tests/test_harness_faults.py), off by default:
 * build with -DFIXTURE_FAULT_AT=0.5 -DFIXTURE_FAULT=<statement> for an FMU that misbehaves
 * (hangs, crashes, exits) once its time reaches FIXTURE_FAULT_AT. */
#ifdef FIXTURE_FAULT_AT
#include <signal.h>
#include <stdlib.h>
#include <unistd.h>
void fixtureSpin(void);
void fixtureSpin(void) {   /* -DFIXTURE_FAULT=fixtureSpin(): a slow FMU, not a hung one */
    volatile long i;
    for (i = 0; i < 1000000; i++) {}
}
#endif

/* Real value references */
enum { VR_x0, VR_der_x0, VR_x1, VR_der_x1, VR_mu, VR_mu2, VR_u, VR_step };
/* Integer and Boolean value references */
enum { VR_n };
enum { VR_flag, VR_big };

#define UNBOUNDED -INFINITY, INFINITY

const VariableInfo modelRealInfo[N_REALS] = {
    { "x0",               CausalityOutput,              VariabilityContinuous, InitialExact, 2.0,  UNBOUNDED },
    { "der(x0)",          CausalityLocal,               VariabilityContinuous, InitialCalculated, 0.0,  UNBOUNDED },
    { "x1",               CausalityOutput,              VariabilityContinuous, InitialExact, 0.0,  UNBOUNDED },
    { "der(x1)",          CausalityLocal,               VariabilityContinuous, InitialCalculated, 0.0,  UNBOUNDED },
    { "mu",               CausalityParameter,           VariabilityFixed,      InitialExact, 1.0,  0.0, INFINITY },
    { "mu2",              CausalityCalculatedParameter, VariabilityFixed,      InitialCalculated, 0.0,  UNBOUNDED },
    { "u",                CausalityInput,               VariabilityContinuous, InitialNone, 0.0,  UNBOUNDED },
    { "internalStepSize", CausalityParameter,           VariabilityTunable,    InitialExact, DEFAULT_INTERNAL_STEP, 1e-12, INFINITY },
};

const VariableInfo modelIntegerInfo[N_INTEGERS] = {
    { "n", CausalityParameter, VariabilityFixed, InitialExact, 3.0, 0.0, 10.0 },
};

const VariableInfo modelBooleanInfo[N_BOOLEANS] = {
    { "flag", CausalityParameter, VariabilityTunable,  InitialExact, 1.0, UNBOUNDED },
    { "big",  CausalityOutput,    VariabilityDiscrete, InitialCalculated, 0.0, UNBOUNDED },
};

const fmi2ValueReference modelStateVR[N_STATES]      = { VR_x0, VR_x1 };
const fmi2ValueReference modelDerivativeVR[N_STATES] = { VR_der_x0, VR_der_x1 };
const double modelStateNominal[N_STATES] = { 1.0, 1.0 };

void modelSetStartValues(ModelData *d) {
    size_t k;
    for (k = 0; k < N_REALS; k++)    d->r[k] = modelRealInfo[k].start;
    for (k = 0; k < N_INTEGERS; k++) d->i[k] = (fmi2Integer)modelIntegerInfo[k].start;
    for (k = 0; k < N_BOOLEANS; k++) d->b[k] = modelBooleanInfo[k].start != 0.0;
}

void modelCalculateParameters(ModelData *d) {
    d->r[VR_mu2] = 2.0 * d->r[VR_mu];
}

void modelEvaluate(ModelData *d) {
    const double x0 = d->r[VR_x0], x1 = d->r[VR_x1], mu = d->r[VR_mu];
#ifdef FIXTURE_FAULT_AT
    if (d->time >= FIXTURE_FAULT_AT) { FIXTURE_FAULT; }
#endif
    d->r[VR_der_x0] = x1;
    d->r[VR_der_x1] = mu * (1.0 - x0 * x0) * x1 - x0 + (d->b[VR_flag] ? d->r[VR_u] : 0.0);
    d->b[VR_big] = x0 > 1.0;
}

const char *modelCheck(const ModelData *d) {
    if (!(d->r[VR_mu] <= 100.0)) return "assert(mu <= 100) failed: mu is too large";
    return 0;
}
