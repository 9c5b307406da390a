/* Rows of doubles as CSV text, every value exactly as printf's and Python's "%.17g" write it.
 *
 * results.csv holds every recorded value with 17 significant digits (it reads back as the
 * same double).  printf and Python get those digits with multi-precision arithmetic, about
 * 1 us a value; here, for 1e-16 <= |x| < 1e17 (nearly every recorded value), they come
 * from one 128-bit product: x = m 2^e, and N = m 2^e 10^q rounded half to even, the 17
 * digits, is m 5^q shifted by q + e bits.  Other values (tiny, huge, subnormal, infinite)
 * go to snprintf.  A test compares the two with Python's formatting value by value.
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

typedef unsigned __int128 u128;

#define DIGITS 17
#define MAX_VALUE_CHARS 32 /* "-1.2345678901234567e-308" is 24 */

static const uint64_t FIVE[28] = { /* 5^0 .. 5^27, the largest power of five below 2^64 */
    1ULL, 5ULL, 25ULL, 125ULL,
    625ULL, 3125ULL, 15625ULL, 78125ULL,
    390625ULL, 1953125ULL, 9765625ULL, 48828125ULL,
    244140625ULL, 1220703125ULL, 6103515625ULL, 30517578125ULL,
    152587890625ULL, 762939453125ULL, 3814697265625ULL, 19073486328125ULL,
    95367431640625ULL, 476837158203125ULL, 2384185791015625ULL, 11920928955078125ULL,
    59604644775390625ULL, 298023223876953125ULL, 1490116119384765625ULL, 7450580596923828125ULL};
static const uint64_t TEN16 = 10000000000000000ULL, TEN17 = 100000000000000000ULL;

/* N = round_half_even(m 2^e 10^q) for 0 <= q <= 32, and its floor; 0 if it does not fit (the caller
 * falls back). */
static uint64_t scaled(uint64_t m, int e, int q, uint64_t *floor_n) {
    u128 p = (u128)m * FIVE[q < 27 ? q : 27]; /* m 5^q < 2^53 2^74.3: no overflow */
    if (q > 27) p *= FIVE[q - 27];
    int shift = q + e;
    u128 n, lower;
    if (shift >= 0) { /* an integer already */
        if (shift > 63 || (p >> (127 - shift)) != 0) return 0;
        n = lower = p << shift;
    } else {
        int r = -shift;
        if (r >= 127) return 0;
        u128 rest = p & ((((u128)1) << r) - 1), half = ((u128)1) << (r - 1);
        n = lower = p >> r;
        if (rest > half || (rest == half && (n & 1))) n += 1;
    }
    if (n >> 64) return 0;
    *floor_n = (uint64_t)lower;
    return (uint64_t)n;
}

/* The 17 digits of |x| (N in [10^16, 10^17)) and the decimal exponent; 0 when x is outside the fast range. */
static int digits17(double x, uint64_t *digits, int *exponent) {
    uint64_t bits;
    memcpy(&bits, &x, sizeof bits);
    int biased = (int)((bits >> 52) & 0x7ff);
    if (biased == 0 || biased == 0x7ff) return 0; /* subnormal, infinite, NaN */
    uint64_t m = (bits & ((1ULL << 52) - 1)) | (1ULL << 52);
    int e = biased - 1075;
    int k = (int)floor(log10(x)); /* may be one off near a power of ten: corrected below */
    for (int attempt = 0; attempt < 3; attempt++) {
        int q = DIGITS - 1 - k;
        if (q < 0 || q > 32) return 0;
        uint64_t lower, n = scaled(m, e, q, &lower);
        if (n == 0) return 0;
        if (lower >= TEN17) k++; /* the exact value decides the exponent, */
        else if (lower < TEN16) k--;
        else if (n == TEN17) { *digits = TEN16; *exponent = k + 1; return 1; } /* unless it rounds up to 10^17 */
        else { *digits = n; *exponent = k; return 1; }
    }
    return 0;
}

/* One value as "%.17g"; returns the characters written (no terminator). */
static int format_g17(double x, char *out) {
    char *p = out;
    if (isnan(x)) { memcpy(out, "nan", 3); return 3; } /* Python's, never "-nan" */
    if (x == 0) {
        if (signbit(x)) *p++ = '-';
        *p++ = '0';
        return (int)(p - out);
    }
    uint64_t n;
    int exponent;
    if (!digits17(fabs(x), &n, &exponent)) return snprintf(out, MAX_VALUE_CHARS, "%.17g", x);
    char d[DIGITS];
    for (int k = DIGITS - 1; k >= 0; k--) { d[k] = (char)('0' + n % 10); n /= 10; }
    int last = DIGITS - 1; /* %g drops trailing zeros of the fraction */
    while (last > 0 && d[last] == '0') last--;
    if (x < 0) *p++ = '-';
    if (exponent < -4 || exponent >= DIGITS) { /* d.ddde+XX */
        *p++ = d[0];
        if (last > 0) { *p++ = '.'; memcpy(p, d + 1, (size_t)last); p += last; }
        *p++ = 'e';
        *p++ = exponent < 0 ? '-' : '+';
        int a = exponent < 0 ? -exponent : exponent;
        if (a >= 100) *p++ = (char)('0' + a / 100);
        *p++ = (char)('0' + a / 10 % 10);
        *p++ = (char)('0' + a % 10);
    } else if (exponent >= 0) { /* ddd.ddd */
        int whole = exponent + 1;
        memcpy(p, d, (size_t)whole); p += whole;
        if (last >= whole) { *p++ = '.'; memcpy(p, d + whole, (size_t)(last - whole + 1)); p += last - whole + 1; }
    } else { /* 0.000ddd */
        *p++ = '0'; *p++ = '.';
        for (int k = 0; k < -exponent - 1; k++) *p++ = '0';
        memcpy(p, d, (size_t)(last + 1)); p += last + 1;
    }
    return (int)(p - out);
}

/* The most characters a value and its separator take. */
long hexlow_csv_value_chars(void) { return MAX_VALUE_CHARS + 1; }

/* rows x columns values (row-major) as CSV lines ending in eol, into out, which holds at
 * least rows * (columns * hexlow_csv_value_chars() + strlen(eol)) characters; returns the length. */

long hexlow_csv_rows(const double *values, long rows, long columns, const char *eol, char *out) {
    size_t eol_length = strlen(eol);
    char *p = out;
    for (long r = 0; r < rows; r++) {
        const double *row = values + r * columns;
        for (long c = 0; c < columns; c++) {
            if (c) *p++ = ',';
            p += format_g17(row[c], p);
        }
        memcpy(p, eol, eol_length);
        p += eol_length;
    }
    return (long)(p - out);
}
