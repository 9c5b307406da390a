/* ModelicaUtilities.c -- the tool side of ModelicaUtilities.h for HexLow FMUs: external C code
 * (the MSL's C libraries, a user's Include code) reports and allocates through the run-time of
 * the instance whose model code called it, found as the calling thread's (hxCurrent): every
 * call into model code runs in hxProtect, which sets it. */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ModelicaUtilities.h"
#include "functions.h"

/* The calling instance's run-time.  Outside model code there is none: external code is only
 * ever called from it, so this is a bug in the caller, reported on stderr. */
static HxRuntime *caller(const char *function) {
    HxRuntime *rt = hxCurrent();
    if (!rt) {
        fprintf(stderr, "HexLow FMU: %s called outside the model code of an FMU instance\n", function);
        abort();
    }
    return rt;
}

void ModelicaMessage(const char *string) {
    hxLog(caller("ModelicaMessage"), HxSeverityInfo, "%s", string);
}

void ModelicaVFormatMessage(const char *format, va_list args) {
    hxVLog(caller("ModelicaVFormatMessage"), HxSeverityInfo, format, args);
}

void ModelicaFormatMessage(const char *format, ...) {
    va_list args;
    va_start(args, format);
    hxVLog(caller("ModelicaFormatMessage"), HxSeverityInfo, format, args);
    va_end(args);
}

void ModelicaWarning(const char *string) {
    HxRuntime *rt = caller("ModelicaWarning");
    if (rt->context) hxLog(rt, HxSeverityWarning, "%s: %s", rt->context, string);
    else hxLog(rt, HxSeverityWarning, "%s", string);
}

void ModelicaVFormatWarning(const char *format, va_list args) {
    char buffer[2048];
    vsnprintf(buffer, sizeof buffer, format, args);
    ModelicaWarning(buffer);
}

void ModelicaFormatWarning(const char *format, ...) {
    va_list args;
    va_start(args, format);
    ModelicaVFormatWarning(format, args);
    va_end(args);
}

void ModelicaError(const char *string) {
    HxRuntime *rt = caller("ModelicaError");
    if (rt->context) hxError(rt, "%s: %s", rt->context, string);
    hxError(rt, "%s", string);
}

void ModelicaVFormatError(const char *format, va_list args) {
    char buffer[2048];
    vsnprintf(buffer, sizeof buffer, format, args);
    ModelicaError(buffer);
}

void ModelicaFormatError(const char *format, ...) {
    char buffer[2048];
    va_list args;
    va_start(args, format);
    vsnprintf(buffer, sizeof buffer, format, args);
    va_end(args);
    ModelicaError(buffer);
}

char *ModelicaAllocateStringWithErrorReturn(size_t len) {
    char *p = len + 1 > len ? (char *)hxTryAllocate(caller("ModelicaAllocateString"), len + 1) : NULL;
    if (p) p[len] = '\0';
    return p;
}

char *ModelicaAllocateString(size_t len) {
    char *p = ModelicaAllocateStringWithErrorReturn(len);
    if (!p) hxError(caller("ModelicaAllocateString"), "ModelicaAllocateString: out of memory for a "
                    "string of %.16g characters", (double)len);
    return p;
}

char *ModelicaDuplicateStringWithErrorReturn(const char *str) {
    size_t n = strlen(str);
    char *p = ModelicaAllocateStringWithErrorReturn(n);
    if (p) memcpy(p, str, n);
    return p;
}

char *ModelicaDuplicateString(const char *str) {
    size_t n = strlen(str);
    char *p = ModelicaAllocateString(n);
    memcpy(p, str, n);
    return p;
}
