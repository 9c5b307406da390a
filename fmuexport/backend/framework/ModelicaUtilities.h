/* ModelicaUtilities.h -- the functions a Modelica tool provides to external C code (Modelica
 * Language Specification 3.6, section 12.9.6), as HexLow FMUs provide them (ModelicaUtilities.c):
 * messages and warnings go to the FMU's logger, an error ends the model call that led to it with
 * fmi2Error and its message logged, and strings are allocated in the calling instance's memory,
 * valid until the Modelica statement (or equation) that called the external function is done. */
#ifndef MODELICA_UTILITIES_H
#define MODELICA_UTILITIES_H

#include <stdarg.h>
#include <stddef.h>

#if defined(__cplusplus)
extern "C" {
#endif

#if defined(__STDC_VERSION__) && __STDC_VERSION__ >= 201112L
#define MODELICA_NORETURN _Noreturn
#elif defined(__GNUC__) || defined(__clang__)
#define MODELICA_NORETURN __attribute__((noreturn))
#elif defined(_MSC_VER)
#define MODELICA_NORETURN __declspec(noreturn)
#else
#define MODELICA_NORETURN
#endif

#if defined(__GNUC__) || defined(__clang__)
#define MODELICA_FORMATATTR_PRINTF __attribute__((format(printf, 1, 2)))
#define MODELICA_FORMATATTR_VPRINTF __attribute__((format(printf, 1, 0)))
#else
#define MODELICA_FORMATATTR_PRINTF
#define MODELICA_FORMATATTR_VPRINTF
#endif

/* The message, logged (FMI category logAll, status fmi2OK). */
void ModelicaMessage(const char *string);
void ModelicaFormatMessage(const char *format, ...) MODELICA_FORMATATTR_PRINTF;
void ModelicaVFormatMessage(const char *format, va_list args) MODELICA_FORMATATTR_VPRINTF;

/* The warning, logged (logStatusWarning, fmi2Warning); the call goes on. */
void ModelicaWarning(const char *string);
void ModelicaFormatWarning(const char *format, ...) MODELICA_FORMATATTR_PRINTF;
void ModelicaVFormatWarning(const char *format, va_list args) MODELICA_FORMATATTR_VPRINTF;

/* The error, logged (logStatusError, fmi2Error); never returns: the FMI function that called
 * into the model returns fmi2Error, the instance in its Error state. */
MODELICA_NORETURN void ModelicaError(const char *string);
MODELICA_NORETURN void ModelicaFormatError(const char *format, ...) MODELICA_FORMATATTR_PRINTF;
MODELICA_NORETURN void ModelicaVFormatError(const char *format, va_list args) MODELICA_FORMATATTR_VPRINTF;

/* len + 1 bytes for a String result (the NUL at [len] set); an error if there is no memory
 * (the WithErrorReturn forms return NULL instead). */
char *ModelicaAllocateString(size_t len);
char *ModelicaAllocateStringWithErrorReturn(size_t len);
char *ModelicaDuplicateString(const char *str);
char *ModelicaDuplicateStringWithErrorReturn(const char *str);

#undef MODELICA_NORETURN
#undef MODELICA_FORMATATTR_PRINTF
#undef MODELICA_FORMATATTR_VPRINTF

#if defined(__cplusplus)
}
#endif

#endif /* MODELICA_UTILITIES_H */
