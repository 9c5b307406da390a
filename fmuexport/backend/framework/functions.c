/* functions.c -- the run-time of compiled Modelica functions (see functions.h): the arena and
 * its slots, errors that jump back to the protected model callback, strings, external objects.
 *
 * No mutable static data but the thread's current run-time (hxCurrent), which only
 * ModelicaUtilities.c reads: two instances share nothing. */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "functions.h"

#if defined(_MSC_VER)
#define HX_THREAD_LOCAL __declspec(thread)
#elif defined(__GNUC__) || defined(__clang__)
#define HX_THREAD_LOCAL __thread
#else
#define HX_THREAD_LOCAL   /* a compiler without threads: one instance at a time */
#endif

static HX_THREAD_LOCAL HxRuntime *current = NULL;

HxRuntime *hxCurrent(void) { return current; }

/* ------------------------------------------------------------------------- */
/* Memory from the host                                                       */
/* ------------------------------------------------------------------------- */

static void *hostAllocate(const HxRuntime *rt, size_t bytes) {
    return rt->host.allocate ? rt->host.allocate(1, bytes) : calloc(1, bytes);
}

static void hostRelease(const HxRuntime *rt, void *p) {
    if (!p) return;
    if (rt->host.release) rt->host.release(p);
    else free(p);
}

/* ------------------------------------------------------------------------- */
/* Messages and errors                                                        */
/* ------------------------------------------------------------------------- */

void hxVLog(HxRuntime *rt, HxSeverity severity, const char *format, va_list args) {
    char buffer[2048];
    size_t n;
    vsnprintf(buffer, sizeof buffer, format, args);
    n = strlen(buffer);
    if (n > 0 && buffer[n - 1] == '\n') buffer[n - 1] = '\0';   /* the logger makes the lines */
    if (rt->host.log) rt->host.log(rt->host.instance, severity, buffer);
}

void hxLog(HxRuntime *rt, HxSeverity severity, const char *format, ...) {
    va_list args;
    va_start(args, format);
    hxVLog(rt, severity, format, args);
    va_end(args);
}

void hxWarning(HxRuntime *rt, const char *format, ...) {
    va_list args;
    va_start(args, format);
    hxVLog(rt, HxSeverityWarning, format, args);
    va_end(args);
}

void hxError(HxRuntime *rt, const char *format, ...) {
    va_list args;
    size_t n;
    va_start(args, format);
    vsnprintf(rt->message, sizeof rt->message, format, args);
    va_end(args);
    n = strlen(rt->message);
    if (n > 0 && rt->message[n - 1] == '\n') rt->message[n - 1] = '\0';
    if (rt->host.log && !rt->quiet) rt->host.log(rt->host.instance, HxSeverityError, rt->message);
    if (rt->guard) longjmp(rt->guard->jump, 1);
    /* not reached: every call into model code is protected (hxProtect) */
    fprintf(stderr, "HexLow FMU: error outside a protected call: %s\n", rt->message);
    abort();
}

const char *hxErrorMessage(const HxRuntime *rt) { return rt->message; }

int hxIndexError(HxRuntime *rt, const char *what, int index, int dimension, int size) {
    if (dimension > 0)
        hxError(rt, "%s: subscript %d of dimension %d is out of range 1..%d", what, index, dimension, size);
    hxError(rt, "%s: subscript %d is out of range 1..%d", what, index, size);
}

void hxSizeError(HxRuntime *rt, const char *what, int dimension, int size, int expected) {
    if (dimension <= 0)
        hxError(rt, "%s: size %d is negative", what, size);
    hxError(rt, "%s: size %d of dimension %d differs from %d", what, size, dimension, expected);
}

/* The guard's fields live in memory (its address is taken), so that they keep their values
 * across the long jump. */
typedef struct {
    HxGuard guard;
    HxRuntime *previous;
    HxMark mark;
    volatile int failed;
} Protection;

int hxProtect(HxRuntime *rt, void (*body)(void *), void *data) {
    Protection p;
    p.previous = current;
    p.mark = hxMark(rt);
    p.failed = 0;
    p.guard.previous = rt->guard;
    rt->guard = &p.guard;
    current = rt;
    if (setjmp(p.guard.jump) == 0) body(data);
    else p.failed = 1;
    rt->guard = p.guard.previous;
    current = p.previous;
    hxRelease(rt, p.mark);
    return p.failed;
}

/* ------------------------------------------------------------------------- */
/* The arena                                                                  */
/* ------------------------------------------------------------------------- */

#define HX_ALIGN 16
#define HX_FIRST_CHUNK ((size_t)1 << 16)
#define HX_HEADER ((sizeof(HxChunk) + HX_ALIGN - 1) / HX_ALIGN * HX_ALIGN)

static char *chunkData(HxChunk *c) { return (char *)c + HX_HEADER; }

static HxChunk *newChunk(HxRuntime *rt, size_t size) {
    HxChunk *c;
    if (size > (size_t)-1 - HX_HEADER) return NULL;
    c = (HxChunk *)hostAllocate(rt, HX_HEADER + size);
    if (!c) return NULL;
    c->next = NULL;
    c->size = size;
    return c;
}

void *hxTryAllocate(HxRuntime *rt, size_t bytes) {
    HxChunk *c, *fresh;
    size_t size;
    char *p;
    bytes = bytes == 0 ? HX_ALIGN : (bytes + HX_ALIGN - 1) / HX_ALIGN * HX_ALIGN;
    if (bytes == 0) return NULL;   /* overflowed size_t */
    c = rt->chunk;
    if (c && bytes <= c->size - rt->used) {
        p = chunkData(c) + rt->used;
        rt->used += bytes;
        return p;
    }
    if (c && c->next && bytes <= c->next->size) {   /* a chunk kept from before */
        rt->chunk = c->next;
        rt->used = bytes;
        return chunkData(rt->chunk);
    }
    size = c ? 2 * c->size : HX_FIRST_CHUNK;
    if (size < bytes) size = bytes;
    fresh = newChunk(rt, size);
    if (!fresh && size > bytes) fresh = newChunk(rt, size = bytes);
    if (!fresh) return NULL;
    if (c) {
        fresh->next = c->next;
        c->next = fresh;
    } else {
        fresh->next = rt->first;
        rt->first = fresh;
    }
    rt->chunk = fresh;
    rt->used = bytes;
    return chunkData(fresh);
}

void *hxAllocate(HxRuntime *rt, size_t bytes) {
    void *p = hxTryAllocate(rt, bytes);
    if (!p) hxError(rt, "out of memory: %.16g bytes for the arrays and strings of functions", (double)bytes);
    return p;
}

void *hxAllocateZero(HxRuntime *rt, size_t bytes) {
    void *p = hxAllocate(rt, bytes);
    memset(p, 0, bytes);
    return p;
}

HxSlot *hxSlot(HxRuntime *rt) {
    HxSlot *s = (HxSlot *)hxAllocate(rt, sizeof *s);
    s->data = NULL;
    s->capacity = 0;
    s->next = rt->slots;
    rt->slots = s;
    return s;
}

void *hxSlotReserve(HxRuntime *rt, HxSlot *slot, size_t bytes) {
    size_t capacity;
    void *p;
    if (bytes <= slot->capacity) return slot->data;
    capacity = slot->capacity * 2 > bytes ? slot->capacity * 2 : bytes;
    if (capacity < 64) capacity = 64;
    p = hostAllocate(rt, capacity);
    if (!p) hxError(rt, "out of memory: %.16g bytes for a string or array variable", (double)capacity);
    if (slot->capacity) memcpy(p, slot->data, slot->capacity);
    hostRelease(rt, slot->data);
    slot->data = p;
    slot->capacity = capacity;
    return p;
}

void hxReleaseSlots(HxRuntime *rt, HxSlot *until) {
    while (rt->slots && rt->slots != until) {
        HxSlot *s = rt->slots;
        rt->slots = s->next;
        hostRelease(rt, s->data);
        s->data = NULL;
        s->capacity = 0;
    }
}

int hxCount(HxRuntime *rt, const int *dims, int n, const char *what) {
    long long p = 1;
    int k;
    for (k = 0; k < n; k++) {
        if (dims[k] < 0) hxError(rt, "%s: size %d of dimension %d is negative", what, dims[k], k + 1);
        p *= dims[k];
        if (p > 2147483647LL) hxError(rt, "%s: %.16g elements are too many", what, (double)p);
    }
    return (int)p;
}

/* ------------------------------------------------------------------------- */
/* Ranges and arithmetic                                                      */
/* ------------------------------------------------------------------------- */

int hxRealRangeCount(HxRuntime *rt, double first, double step, double last, const char *what) {
    double n;
    if (!(step != 0.0) || !isfinite(first) || !isfinite(step) || !isfinite(last))
        hxError(rt, "%s: the range %.16g:%.16g:%.16g has no finite elements", what, first, step, last);
    n = (last - first) / step;
    n = floor(n + 1e-12 * (fabs(n) > 1.0 ? fabs(n) : 1.0)) + 1.0;
    if (n < 0.0) n = 0.0;
    if (n > 2147483647.0) hxError(rt, "%s: the range %.16g:%.16g:%.16g has too many elements", what, first, step, last);
    return (int)n;
}

int hxIdivisor(HxRuntime *rt, int b, const char *what) {
    if (b == 0) hxError(rt, "%s: division by zero", what);
    return b;
}

int hxInteger(HxRuntime *rt, double x, const char *what) {
    double f = floor(x);
    if (!(f >= -2147483648.0 && f <= 2147483647.0)) hxError(rt, "%s: integer(%.16g) is not an Integer", what, x);
    return (int)f;
}

void hxTerminate(HxRuntime *rt, const char *message) {
    hxLog(rt, HxSeverityInfo, "terminate(): %s", message);
    rt->terminate = 1;
}

/* ------------------------------------------------------------------------- */
/* Strings                                                                    */
/* ------------------------------------------------------------------------- */

const char *hxStringCopy(HxRuntime *rt, const char *s, size_t length) {
    char *p = (char *)hxAllocate(rt, length + 1);
    memcpy(p, s, length);
    p[length] = '\0';
    return p;
}

const char *hxConcat(HxRuntime *rt, const char *a, const char *b) {
    size_t na = strlen(a), nb = strlen(b);
    char *p = (char *)hxAllocate(rt, na + nb + 1);
    memcpy(p, a, na);
    memcpy(p + na, b, nb + 1);
    return p;
}

/* `text` padded with blanks to minimumLength, on the right if leftJustified. */
static const char *padded(HxRuntime *rt, const char *text, int minimumLength, int leftJustified) {
    size_t n = strlen(text), width = minimumLength > 0 ? (size_t)minimumLength : 0;
    char *p;
    if (n >= width) return hxStringCopy(rt, text, n);
    p = (char *)hxAllocate(rt, width + 1);
    if (leftJustified) {
        memcpy(p, text, n);
        memset(p + n, ' ', width - n);
    } else {
        memset(p, ' ', width - n);
        memcpy(p + width - n, text, n);
    }
    p[width] = '\0';
    return p;
}

const char *hxStringReal(HxRuntime *rt, double x, int significantDigits, int minimumLength, int leftJustified) {
    char buffer[64];
    if (significantDigits < 1) significantDigits = 1;
    if (significantDigits > 40) significantDigits = 40;
    snprintf(buffer, sizeof buffer, "%.*g", significantDigits, x);
    return padded(rt, buffer, minimumLength, leftJustified);
}

/* String(r, format = "[flags][width][.precision]conversion"), one double conversion only. */
const char *hxStringFormat(HxRuntime *rt, double x, const char *format) {
    char spec[32], buffer[512];
    const char *f = format;
    size_t n = strlen(format);
    while (*f && strchr("-+ #0", *f)) f++;
    while (*f >= '0' && *f <= '9') f++;
    if (*f == '.') {
        f++;
        while (*f >= '0' && *f <= '9') f++;
    }
    if (n == 0 || n > sizeof spec - 2 || !*f || !strchr("feEgGaA", *f) || f[1] != '\0')
        hxError(rt, "String(r, format = \"%s\"): the format is not [flags][width][.precision] and one of "
                "f, e, E, g, G, a, A", format);
    spec[0] = '%';
    memcpy(spec + 1, format, n + 1);
    snprintf(buffer, sizeof buffer, spec, x);
    return hxStringCopy(rt, buffer, strlen(buffer));
}

const char *hxStringInteger(HxRuntime *rt, long long x, int minimumLength, int leftJustified) {
    char buffer[32];
    snprintf(buffer, sizeof buffer, "%lld", x);
    return padded(rt, buffer, minimumLength, leftJustified);
}

const char *hxStringBoolean(HxRuntime *rt, int x, int minimumLength, int leftJustified) {
    return padded(rt, x ? "true" : "false", minimumLength, leftJustified);
}

const char *hxStringStore(HxRuntime *rt, HxSlot *slot, const char *s) {
    size_t n = strlen(s);
    const char *old = (const char *)slot->data;
    size_t offset = 0;
    int inside = old && s >= old && s < old + slot->capacity;
    char *p;
    if (inside) offset = (size_t)(s - old);
    p = (char *)hxSlotReserve(rt, slot, n + 1);
    memmove(p, inside ? p + offset : s, n + 1);
    return p;
}

/* ------------------------------------------------------------------------- */
/* External objects                                                           */
/* ------------------------------------------------------------------------- */

uint64_t hxHashBytes(uint64_t h, const void *p, size_t n) {
    const unsigned char *b = (const unsigned char *)p;
    size_t k;
    for (k = 0; k < n; k++) {
        h ^= b[k];
        h *= 1099511628211ULL;
    }
    return h;
}

uint64_t hxHashString(uint64_t h, const char *s) {
    return hxHashBytes(h, s, strlen(s) + 1);
}

void hxObjectSet(HxRuntime *rt, int k, void *pointer, uint64_t hash, HxDestructor destroy, const char *name) {
    HxObject *o = &rt->objects[k];
    if (o->pointer) {
        void *old = o->pointer;
        o->pointer = NULL;
        if (o->destroy) o->destroy(rt, old);
    }
    o->pointer = pointer;
    o->hash = hash;
    o->generation++;
    o->checked = 1;
    o->destroy = destroy;
    o->name = name;
}

static void destroyAll(void *data) {
    HxRuntime *rt = (HxRuntime *)data;
    int k;
    for (k = rt->nObjects - 1; k >= 0; k--) {
        HxObject *o = &rt->objects[k];
        if (o->pointer) {
            void *old = o->pointer;
            o->pointer = NULL;
            o->checked = 0;
            if (o->destroy) o->destroy(rt, old);
        }
    }
}

void hxObjectDestroyAll(HxRuntime *rt) {
    /* a destructor that raises an error leaves the rest to be destroyed */
    while (hxProtect(rt, destroyAll, rt)) {}
}

/* ------------------------------------------------------------------------- */
/* Lifecycle                                                                  */
/* ------------------------------------------------------------------------- */

HxRuntime *hxRuntimeCreate(const HxHost *host, int nObjects, int nMemos) {
    HxRuntime *rt;
    void *(*allocate)(size_t, size_t) = host->allocate ? host->allocate : calloc;
    rt = (HxRuntime *)allocate(1, sizeof *rt);
    if (!rt) return NULL;
    memset(rt, 0, sizeof *rt);
    rt->host = *host;
    rt->nObjects = nObjects;
    if (nObjects > 0) {
        rt->objects = (HxObject *)hostAllocate(rt, sizeof(HxObject) * (size_t)nObjects);
        if (!rt->objects) {
            hostRelease(rt, rt);
            return NULL;
        }
        memset(rt->objects, 0, sizeof(HxObject) * (size_t)nObjects);
    }
    rt->nMemos = nMemos;
    if (nMemos > 0) {
        rt->memo = (void **)hostAllocate(rt, sizeof(void *) * (size_t)nMemos);
        rt->memoStamp = (unsigned long *)hostAllocate(rt, sizeof(unsigned long) * (size_t)nMemos);
    }
    rt->first = rt->chunk = newChunk(rt, HX_FIRST_CHUNK);
    if (!rt->first || (nMemos > 0 && (!rt->memo || !rt->memoStamp))) {
        hostRelease(rt, rt->first);
        hostRelease(rt, rt->memo);
        hostRelease(rt, rt->memoStamp);
        hostRelease(rt, rt->objects);
        hostRelease(rt, rt);
        return NULL;
    }
    if (rt->memo) memset(rt->memo, 0, sizeof(void *) * (size_t)nMemos);
    if (rt->memoStamp) memset(rt->memoStamp, 0, sizeof(unsigned long) * (size_t)nMemos);
    rt->stamp = 1;
    return rt;
}

void hxRuntimeReset(HxRuntime *rt) {
    hxObjectDestroyAll(rt);
    hxReleaseSlots(rt, NULL);
    rt->chunk = rt->first;
    rt->used = 0;
    rt->guard = NULL;
    rt->context = NULL;
    rt->terminate = 0;
    rt->message[0] = '\0';
    rt->stamp++;   /* no memoized call outlives a reset */
}

void hxRuntimeRestored(HxRuntime *rt) {
    int k;
    rt->terminate = 0;
    rt->stamp++;
    for (k = 0; k < rt->nObjects; k++) rt->objects[k].checked = 0;
}

void hxRuntimeFree(HxRuntime *rt) {
    HxChunk *c;
    if (!rt) return;
    hxRuntimeReset(rt);
    c = rt->first;
    while (c) {
        HxChunk *next = c->next;
        hostRelease(rt, c);
        c = next;
    }
    hostRelease(rt, rt->objects);
    hostRelease(rt, rt->memo);
    hostRelease(rt, rt->memoStamp);
    hostRelease(rt, rt);
}
