/* config.h -- hand-written fixture for the HexLow framework tests
 * (Van der Pol oscillator).  Mirrors what fmuexport generates per FMU. */
#ifndef HEXLOW_CONFIG_H
#define HEXLOW_CONFIG_H

#define MODEL_IDENTIFIER      VanDerPolFixture
#define INSTANTIATION_TOKEN   "{6f1d2c7e-8a43-4b59-9e21-3c0d5a7b9f10}"

#define N_REALS    8
#define N_INTEGERS 1
#define N_BOOLEANS 2
#define N_REAL_VARIABLES    8
#define N_INTEGER_VARIABLES 1
#define N_BOOLEAN_VARIABLES 2
#define N_STATES   2

#define DEFAULT_INTERNAL_STEP 1e-3
#define VR_INTERNAL_STEP      7

#endif /* HEXLOW_CONFIG_H */
