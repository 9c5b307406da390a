/* fmiTypes.h -- in the FMI 3.0 build (-DFMI_VERSION=3), the FMI 2.0 types that the shared
 * framework (model.h, cosimulation.c) and the generated model code (model.c) are written in.
 *
 * The FMI 2.0 FMU takes them from the standard's fmi2Functions.h (model.h).  An FMI 3.0 FMU is
 * compiled against the importer's FMI 3.0 headers only: an FMI 3.0 FMU ships no headers (FMI
 * 3.0, 2.4.10), and an FMI 3.0 importer has no FMI 2.0 ones to offer.  So the few FMI 2.0 types
 * the shared code uses are defined here, with their FMI 2.0 meanings; the status codes OK..Fatal
 * have fmi3Status's values, and fmi3Functions.c converts Booleans, Integers and callbacks at its
 * boundary.  cosimulation.c and model.c are thus the same files in both FMUs.
 *
 * With FMI 3.0, FMI3_FUNCTION_PREFIX prefixes the framework's and the model's external names as
 * FMI2_FUNCTION_PREFIX does in FMI 2.0 (model.h), so that source FMUs link together. */
#ifndef HEXLOW_FMI_TYPES_H
#define HEXLOW_FMI_TYPES_H

#if !defined(FMI_VERSION) || FMI_VERSION != 3
#error "fmiTypes.h is for the FMI 3.0 build (-DFMI_VERSION=3); FMI 2.0 uses fmi2Functions.h"
#endif

#include <stddef.h>

typedef void         *fmi2Component;
typedef void         *fmi2ComponentEnvironment;
typedef void         *fmi2FMUstate;
typedef unsigned int  fmi2ValueReference;
typedef double        fmi2Real;
typedef int           fmi2Integer;
typedef int           fmi2Boolean;
typedef char          fmi2Char;
typedef const char   *fmi2String;
typedef char          fmi2Byte;

#define fmi2True  1
#define fmi2False 0

typedef enum {
    fmi2OK,
    fmi2Warning,
    fmi2Discard,
    fmi2Error,
    fmi2Fatal,
    fmi2Pending
} fmi2Status;

typedef enum {
    fmi2ModelExchange,
    fmi2CoSimulation
} fmi2Type;

typedef void  (*fmi2CallbackLogger)(fmi2ComponentEnvironment componentEnvironment,
                                    fmi2String instanceName, fmi2Status status,
                                    fmi2String category, fmi2String message, ...);
typedef void *(*fmi2CallbackAllocateMemory)(size_t nobj, size_t size);
typedef void  (*fmi2CallbackFreeMemory)(void *obj);
typedef void  (*fmi2StepFinished)(fmi2ComponentEnvironment componentEnvironment, fmi2Status status);

typedef struct {
    fmi2CallbackLogger         logger;
    fmi2CallbackAllocateMemory allocateMemory;
    fmi2CallbackFreeMemory     freeMemory;
    fmi2StepFinished           stepFinished;
    fmi2ComponentEnvironment   componentEnvironment;
} fmi2CallbackFunctions;

#if defined(FMI3_FUNCTION_PREFIX) && !defined(FMI2_FUNCTION_PREFIX)
#define FMI2_FUNCTION_PREFIX FMI3_FUNCTION_PREFIX   /* model.h renames the shared names with it */
#endif

#endif /* HEXLOW_FMI_TYPES_H */
