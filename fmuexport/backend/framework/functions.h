/* functions.h -- the run-time of compiled Modelica functions, shared by every HexLow FMU that
 * calls one (the generated model.c and functions.c, the external C code through
 * ModelicaUtilities.c).  Written once, like the rest of the framework; nothing here knows a model.
 *
 * One HxRuntime per FMU instance holds:
 *   - an arena for arrays and strings whose size is known only at run time: a bump allocator over
 *     chunks that are kept for reuse, with marks (hxMark / hxRelease).  Every statement of a
 *     function that allocates releases what it allocated when it ends, every protected model
 *     callback when it returns; so memory is bounded by one evaluation, and after the first
 *     evaluation no call allocates from the environment any more.
 *   - slots: heap buffers for the values that must outlive the statement that makes them (String
 *     variables, arrays of a size fixed only by an assignment); a slot belongs to the arena
 *     position where it was made and is freed by the release of a mark taken before it.
 *   - the error context: hxProtect runs model code with a setjmp; hxError (and ModelicaError
 *     from external C code) logs the message and long-jumps back to it.
 *   - the external objects (their pointers, how they were made, their destructors).
 *
 * Not part of the FMU state: an FMU state copies ModelData, whose `runtime` pointer the framework
 * points back at the instance's own after every copy.  External objects are shared by every FMU
 * state of the instance: they must not change once made (the MSL tables change only a search
 * cache that does not change any value).
 *
 * Thread safety: an instance is used by one thread at a time (FMI 2.0, 2.1.3); the runtime that
 * ModelicaUtilities.c finds is the calling thread's (hxCurrent), set by hxProtect, so instances
 * on different threads never see each other's messages. */
#ifndef HEXLOW_FUNCTIONS_H
#define HEXLOW_FUNCTIONS_H

#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#if defined(__MINGW32__)
#include <stdio.h>   /* __MINGW_PRINTF_FORMAT: gnu_printf with __USE_MINGW_ANSI_STDIO (%zu) */
#endif
#if defined(__GNUC__)
#define HX_NORETURN __attribute__((noreturn))
#if defined(__MINGW32__)
#define HX_PRINTF(f, a) __attribute__((format(__MINGW_PRINTF_FORMAT, f, a)))
#else
#define HX_PRINTF(f, a) __attribute__((format(printf, f, a)))
#endif
#else
#define HX_NORETURN
#define HX_PRINTF(f, a)
#endif

/* FMI2_FUNCTION_PREFIX (see model.h): the external names of the run-time get it too, so that
 * several source FMUs link into one binary. */
#ifdef FMI2_FUNCTION_PREFIX
#define HX_PASTE(a, b) a##b
#define HX_PASTE_EXPANDED(a, b) HX_PASTE(a, b)
#define HX_NAME(name) HX_PASTE_EXPANDED(FMI2_FUNCTION_PREFIX, name)
#define hxAllocate          HX_NAME(hxAllocate)
#define hxAllocateZero      HX_NAME(hxAllocateZero)
#define hxTryAllocate       HX_NAME(hxTryAllocate)
#define hxConcat            HX_NAME(hxConcat)
#define hxCount             HX_NAME(hxCount)
#define hxIdivisor          HX_NAME(hxIdivisor)
#define hxInteger           HX_NAME(hxInteger)
#define hxRealRangeCount    HX_NAME(hxRealRangeCount)
#define hxTerminate         HX_NAME(hxTerminate)
#define hxCurrent           HX_NAME(hxCurrent)
#define hxError             HX_NAME(hxError)
#define hxErrorMessage      HX_NAME(hxErrorMessage)
#define hxHashBytes         HX_NAME(hxHashBytes)
#define hxHashString        HX_NAME(hxHashString)
#define hxIndexError        HX_NAME(hxIndexError)
#define hxLog               HX_NAME(hxLog)
#define hxObjectDestroyAll  HX_NAME(hxObjectDestroyAll)
#define hxObjectSet         HX_NAME(hxObjectSet)
#define hxProtect           HX_NAME(hxProtect)
#define hxReleaseSlots      HX_NAME(hxReleaseSlots)
#define hxRuntimeCreate     HX_NAME(hxRuntimeCreate)
#define hxRuntimeFree       HX_NAME(hxRuntimeFree)
#define hxRuntimeReset      HX_NAME(hxRuntimeReset)
#define hxRuntimeRestored   HX_NAME(hxRuntimeRestored)
#define hxSizeError         HX_NAME(hxSizeError)
#define hxSlot              HX_NAME(hxSlot)
#define hxSlotReserve       HX_NAME(hxSlotReserve)
#define hxStringBoolean     HX_NAME(hxStringBoolean)
#define hxStringCopy        HX_NAME(hxStringCopy)
#define hxStringFormat      HX_NAME(hxStringFormat)
#define hxStringInteger     HX_NAME(hxStringInteger)
#define hxStringReal        HX_NAME(hxStringReal)
#define hxStringStore       HX_NAME(hxStringStore)
#define hxVLog              HX_NAME(hxVLog)
#define hxWarning           HX_NAME(hxWarning)
#endif

#ifdef __cplusplus
extern "C" {
#endif

/* ------------------------------------------------------------------------- */
/* The host: how the run-time logs and allocates (the FMI layer provides it)  */
/* ------------------------------------------------------------------------- */

typedef enum { HxSeverityInfo, HxSeverityWarning, HxSeverityError } HxSeverity;

typedef struct {
    void *instance;   /* passed back to log */
    void (*log)(void *instance, HxSeverity severity, const char *message);
    void *(*allocate)(size_t nobj, size_t size);   /* calloc-like; NULL: the C library's */
    void (*release)(void *p);                      /* its free */
} HxHost;

/* ------------------------------------------------------------------------- */
/* Arrays: row-major data and the size of each dimension (the number of       */
/* dimensions is known to the generated code).  Integer and Boolean arrays    */
/* are int arrays, as external C functions take them (MLS 12.9.1.2).          */
/* ------------------------------------------------------------------------- */

#define HX_MAX_DIMS 8

typedef struct { double *data; int dims[HX_MAX_DIMS]; } HxRealArray;
typedef struct { int *data; int dims[HX_MAX_DIMS]; } HxIntegerArray;
typedef struct { const char **data; int dims[HX_MAX_DIMS]; } HxStringArray;

/* ------------------------------------------------------------------------- */
/* The run-time                                                               */
/* ------------------------------------------------------------------------- */

typedef struct HxChunk HxChunk;
typedef struct HxSlot HxSlot;
typedef struct HxGuard HxGuard;

struct HxChunk {
    HxChunk *next;
    size_t size;    /* bytes of data after the header */
};

/* A heap buffer owned by an arena position (see hxSlot). */
struct HxSlot {
    HxSlot *next;   /* the slot made before this one */
    void *data;
    size_t capacity;
};

/* A position of the arena: hxRelease goes back to it. */
typedef struct {
    HxChunk *chunk;
    size_t used;
    HxSlot *slots;
} HxMark;

struct HxRuntime;
typedef void (*HxDestructor)(struct HxRuntime *rt, void *object);

typedef struct {
    void *pointer;          /* NULL: not made (or destroyed) */
    uint64_t hash;          /* of the constructor's arguments it was made with */
    unsigned generation;    /* counts the constructions: what objects made from it hash */
    int checked;            /* its arguments were compared since the last FMU state was set */
    HxDestructor destroy;
    const char *name;
} HxObject;

struct HxGuard {
    jmp_buf jump;
    HxGuard *previous;
};

typedef struct HxRuntime {
    HxHost host;
    HxChunk *first, *chunk;   /* the chunks, and the one in use */
    size_t used;              /* bytes used of the chunk in use */
    HxSlot *slots;            /* the slots, newest first */
    HxGuard *guard;           /* where hxError jumps to; NULL outside hxProtect */
    const char *context;      /* the external function being called, for ModelicaError */
    unsigned long stamp;      /* evaluation count: memoized calls of modelEvaluate compare it */
    int terminate;            /* a function called terminate() (the framework reads and clears it) */
    int quiet;                /* errors are not logged (one was already, the instance failed) */
    int nObjects;
    HxObject *objects;
    int nMemos;               /* memoized calls of modelEvaluate: their outputs and when computed */
    void **memo;
    unsigned long *memoStamp;
    char message[2048];       /* the last error */
} HxRuntime;

HxRuntime *hxRuntimeCreate(const HxHost *host, int nObjects, int nMemos);
/* Destroys the external objects (newest first) and frees everything. */
void hxRuntimeFree(HxRuntime *rt);
/* fmi2Reset: the external objects destroyed, the arena emptied (its chunks kept). */
void hxRuntimeReset(HxRuntime *rt);
/* An FMU state was set: every external object is compared with its arguments at its next use. */
void hxRuntimeRestored(HxRuntime *rt);

/* The run-time hxProtect is running on this thread (for ModelicaUtilities.c), else NULL. */
HxRuntime *hxCurrent(void);

/* body(data) with errors caught: 0 when it returned, 1 when it raised an error (logged; the
 * message in hxErrorMessage).  Everything it allocated in the arena is released either way. */
int hxProtect(HxRuntime *rt, void (*body)(void *), void *data);
const char *hxErrorMessage(const HxRuntime *rt);

/* Log; hxError then jumps back to hxProtect. */
HX_NORETURN void hxError(HxRuntime *rt, const char *format, ...) HX_PRINTF(2, 3);
void hxWarning(HxRuntime *rt, const char *format, ...) HX_PRINTF(2, 3);
void hxLog(HxRuntime *rt, HxSeverity severity, const char *format, ...) HX_PRINTF(3, 4);
void hxVLog(HxRuntime *rt, HxSeverity severity, const char *format, va_list args) HX_PRINTF(3, 0);

/* A subscript out of range: `what` names the function and the variable. */
HX_NORETURN int hxIndexError(HxRuntime *rt, const char *what, int index, int dimension, int size);
/* Sizes that differ where they must agree. */
HX_NORETURN void hxSizeError(HxRuntime *rt, const char *what, int dimension, int size, int expected);

/* ------------------------------------------------------------------------- */
/* The arena                                                                  */
/* ------------------------------------------------------------------------- */

static inline HxMark hxMark(const HxRuntime *rt) {
    HxMark m;
    m.chunk = rt->chunk;
    m.used = rt->used;
    m.slots = rt->slots;
    return m;
}

void hxReleaseSlots(HxRuntime *rt, HxSlot *until);

static inline void hxRelease(HxRuntime *rt, HxMark m) {
    if (rt->slots != m.slots) hxReleaseSlots(rt, m.slots);
    rt->chunk = m.chunk;
    rt->used = m.used;
}

/* `bytes` of arena memory (aligned for any type), valid until the release of a mark taken
 * before; hxAllocateZero zeroes them.  Out of memory is an error (hxError). */
void *hxAllocate(HxRuntime *rt, size_t bytes);
void *hxAllocateZero(HxRuntime *rt, size_t bytes);
/* The same, NULL when out of memory. */
void *hxTryAllocate(HxRuntime *rt, size_t bytes);
/* n elements of `size` bytes, the product checked for overflow and n for being negative. */
static inline size_t hxBytes(HxRuntime *rt, long long n, size_t size, const char *what) {
    if (n < 0) hxSizeError(rt, what, 0, (int)n, 0);
    return (size_t)n * size;
}

/* An empty slot, freed by the release of a mark taken before it. */
HxSlot *hxSlot(HxRuntime *rt);
/* At least `bytes` of the slot's buffer (its contents kept). */
void *hxSlotReserve(HxRuntime *rt, HxSlot *slot, size_t bytes);

/* The number of elements of an array with these (valid) sizes. */
static inline int hxNumel(const int *dims, int n) {
    int k, p = 1;
    for (k = 0; k < n; k++) p *= dims[k];
    return p;
}

/* The number of elements of an array with these sizes: each checked not to be negative, the
 * product to fit an int (an error naming `what` otherwise). */
int hxCount(HxRuntime *rt, const int *dims, int n, const char *what);

/* ------------------------------------------------------------------------- */
/* Subscripts, ranges and arithmetic with Modelica's meaning                  */
/* ------------------------------------------------------------------------- */

/* The 0-based index of the 1-based subscript i of a dimension of size n, or an error naming
 * `what` (the function and the variable), the subscript and the dimension (0: a vector). */
#define HX_INDEX(rt, i, n, dim, what) \
    ((unsigned)((i) - 1) < (unsigned)(n) ? (i) - 1 : hxIndexError((rt), (what), (i), (dim), (n)))

/* The number of elements of first:step:last (MLS 3.4.4.3). */
static inline int hxRangeCount(int first, int step, int last) {
    if (step == 0) return 0;
    if (step > 0) return last < first ? 0 : (int)(((long long)last - first) / step + 1);
    return last > first ? 0 : (int)(((long long)first - last) / -step + 1);
}
/* The same for Reals: floor((last - first) / step) + 1, with a relative allowance of a few
 * roundings so that 0:0.1:1 has its 11 elements; step 0 is an error. */
int hxRealRangeCount(HxRuntime *rt, double first, double step, double last, const char *what);

/* min and max that give NaN when either is (the framework then reports it) */
static inline double hxMin(double a, double b) { return (a < b || a != a) ? a : b; }
static inline double hxMax(double a, double b) { return (a > b || a != a) ? a : b; }
static inline int hxImin(int a, int b) { return a < b ? a : b; }
static inline int hxImax(int a, int b) { return a > b ? a : b; }
static inline int hxIabs(int a) { return a < 0 ? -a : a; }
/* div, mod, rem (MLS 3.7.1.1); for Integers a zero divisor is an error, not a crash */
int hxIdivisor(HxRuntime *rt, int b, const char *what);
static inline int hxIdiv(HxRuntime *rt, int a, int b, const char *what) { return a / hxIdivisor(rt, b, what); }
static inline int hxIrem(HxRuntime *rt, int a, int b, const char *what) { return a % hxIdivisor(rt, b, what); }
static inline int hxImod(HxRuntime *rt, int a, int b, const char *what) {
    int r = a % hxIdivisor(rt, b, what);
    return (r != 0 && ((r < 0) != (b < 0))) ? r + b : r;
}
static inline double hxDiv(double a, double b) { double q = a / b; return q < 0 ? -floor(-q) : floor(q); }
static inline double hxMod(double a, double b) { return a - floor(a / b) * b; }
/* integer(x): the largest Integer not above x, an error where there is none */
int hxInteger(HxRuntime *rt, double x, const char *what);

/* terminate(message) in a function: logged; the simulation stops after the current step */
void hxTerminate(HxRuntime *rt, const char *message);

/* ------------------------------------------------------------------------- */
/* Strings (NUL-terminated, UTF-8)                                            */
/* ------------------------------------------------------------------------- */

const char *hxConcat(HxRuntime *rt, const char *a, const char *b);
/* String(r, significantDigits, minimumLength, leftJustified) and String(r, format) */
const char *hxStringReal(HxRuntime *rt, double x, int significantDigits, int minimumLength, int leftJustified);
const char *hxStringFormat(HxRuntime *rt, double x, const char *format);
const char *hxStringInteger(HxRuntime *rt, long long x, int minimumLength, int leftJustified);
const char *hxStringBoolean(HxRuntime *rt, int x, int minimumLength, int leftJustified);
/* A copy in the arena. */
const char *hxStringCopy(HxRuntime *rt, const char *s, size_t length);
/* `s` copied into the slot (a String variable's storage); returns the copy. */
const char *hxStringStore(HxRuntime *rt, HxSlot *slot, const char *s);

/* ------------------------------------------------------------------------- */
/* External objects                                                           */
/* ------------------------------------------------------------------------- */

/* FNV-1a over bytes; hashes the arguments an object was constructed with. */
uint64_t hxHashBytes(uint64_t h, const void *p, size_t n);
#define HX_HASH_SEED 14695981039346656037ULL
static inline uint64_t hxHashDouble(uint64_t h, double x) { return hxHashBytes(h, &x, sizeof x); }
static inline uint64_t hxHashInt(uint64_t h, long long x) { return hxHashBytes(h, &x, sizeof x); }
uint64_t hxHashString(uint64_t h, const char *s);

/* Object k made: the old one (if any) destroyed first. */
void hxObjectSet(HxRuntime *rt, int k, void *pointer, uint64_t hash, HxDestructor destroy, const char *name);
/* Every object destroyed, the newest first. */
void hxObjectDestroyAll(HxRuntime *rt);

#ifdef __cplusplus
}
#endif

#endif /* HEXLOW_FUNCTIONS_H */
