/* fmi3Variables.h -- the contract between fmi3Functions.c and the generated fmi3Variables.c.
 *
 * FMI 3.0 numbers the variables of an FMU across all types, and a variable may be an array.
 * The model code (model.c) keeps FMI 2.0's storage: every scalar in ModelData.r, .i or .b at
 * its FMI 2.0 value reference.  fmi3Variables.c, generated per model, lists the FMI 3.0
 * variables by value reference (the table's index) and, for each, the storage of its elements
 * in row-major order; the FMI 3.0 layer validates calls against it and copies element by
 * element.  Besides the model's own variables there are the independent variable (value
 * reference 0), one variable per event indicator and one input clock per sample(). */
#ifndef HEXLOW_FMI3_VARIABLES_H
#define HEXLOW_FMI3_VARIABLES_H

#include <stddef.h>

#include "model.h"

typedef enum {
    Fmi3Float64,
    Fmi3Int32,
    Fmi3Boolean,
    Fmi3Enumeration,   /* stored as an Integer (ModelData.i), got and set as fmi3Int64 */
    Fmi3Clock
} Fmi3Type;

typedef enum {
    Fmi3KindTime,       /* the independent variable: d->time */
    Fmi3KindModel,      /* elements in ModelData.r (Float64), .i (Int32, Enumeration), .b */
    Fmi3KindIndicator,  /* event indicator `first` of modelEventIndicators */
    Fmi3KindClock       /* the input clock of sample() number `first` */
} Fmi3Kind;

typedef struct {
    const char *name;
    Fmi3Type type;
    Fmi3Kind kind;
    size_t first;   /* Fmi3KindModel: index of the first element in fmi3Elements; else the slot */
    size_t count;   /* number of elements (1 for a scalar) */
    int reinit;     /* a continuous state that a reinit() changes (reinit="true") */
} Fmi3Variable;

/* with FMI3_FUNCTION_PREFIX, prefixed as model.h prefixes the other generated names */
#ifdef FMI2_FUNCTION_PREFIX
#define modelVariables3   fmi2FullName(modelVariables3)
#define modelNVariables3  fmi2FullName(modelNVariables3)
#define modelElements3    fmi2FullName(modelElements3)
#endif

/* By FMI 3.0 value reference. */
extern const Fmi3Variable modelVariables3[];
extern const size_t modelNVariables3;
/* The FMI 2.0 value reference (the storage index in ModelData.r/.i/.b) of each element. */
extern const fmi2ValueReference modelElements3[];

#endif /* HEXLOW_FMI3_VARIABLES_H */
