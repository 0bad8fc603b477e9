/*
 * Ray set-up on the device: the per-ray arrays raycast.cl reads (brick-local start position,
 * lattice samples in the brick, end weights or end segments), computed for the orthographic rays
 * of one rectangle of pixels instead of on the host and copied over.
 *
 * Each work-item is org.volmr.render.BrickRays.compute's orthographic path for one pixel: the
 * same double operations in the same order (FrameGeometry.BoxCut.cut, FrameGeometry.t,
 * FrameGeometry.edgeWeights), so the arrays are the host's bit for bit: a brick's lattice range
 * comes from its face planes alone, and neighbouring bricks meet at the same sample whether the
 * host or the device computed either (DeviceRaySetupTest compares them). That needs doubles
 * rounded as Java rounds them: no contraction into fused multiply-adds, correctly rounded
 * division (OpenCL requires it for double), and Java's conversions (a double's (long) saturates,
 * NaN gives 0, as convert_long_sat does).
 *
 * Options: VOLMR_FP64 writes positions as double (raycast.cl's real_t), else as float
 * (rounded to nearest, as Java's (float) cast).
 *
 * Parameters P (doubles, BrickRays.deviceParams, laid out as BrickRays.P_* says). Per column of the
 * rectangle three origin terms, then per row three (Camera.rayOriginTerms) in TERMS.
 */
#pragma OPENCL EXTENSION cl_khr_fp64 : enable
#pragma OPENCL FP_CONTRACT OFF

#ifdef VOLMR_FP64
typedef double real_t;
#else
typedef float real_t;
#endif

/* where each value of P starts: BrickRays.P_*, passed as build options (BrickRays.deviceParamLayout) */
#if !defined(P_BACK) || !defined(P_DIR) || !defined(P_BRICK_LO) || !defined(P_BRICK_HI) || !defined(P_VOLUME_LO) \
    || !defined(P_VOLUME_HI) || !defined(P_SCALE) || !defined(P_BASE) || !defined(P_DT) || !defined(P_INV_DT) \
    || !defined(P_T_IN_CLIP) || !defined(P_T_OUT_CLIP) || !defined(P_COSINE) || !defined(P_ORIGIN) || !defined(P_INV_SPACING) \
    || !defined(P_SPACING)
#error "build with the P_ layout of BrickRays.deviceParamLayout()"
#endif

/* x / dt, by the multiplication the host uses where dt is a power of two (invDt is then not NaN) */
static double stepsOf(const double x, const double dt, const double invDt)
{
    return invDt == invDt ? x * invDt : x / dt;
}

/* Java's (long) of an integral double: saturated at the ends of long's range, NaN to 0 (what
   convert_long_sat does; as selects, which vectorise where PoCL's convert_long_sat is a call) */
static long toLong(const double x)
{
    return x >= 0x1p63 ? LONG_MAX : (x < -0x1p63 ? LONG_MIN : (x != x ? 0 : (long)x));
}

/* FrameGeometry.ceilIndex */
static long ceilIndex(const double t, __constant const double* P)
{
    return toLong(ceil(stepsOf(t * P[P_SCALE] - P[P_BASE], P[P_DT], P[P_INV_DT])));
}

/* FrameGeometry.aboveIndex: floorIndex + 1, saturated */
static long aboveIndex(const double t, __constant const double* P)
{
    const long f = toLong(floor(stepsOf(t * P[P_SCALE] - P[P_BASE], P[P_DT], P[P_INV_DT])));
    return f == LONG_MAX ? f : f + 1;
}

/* FrameGeometry.t: the ray parameter of lattice index k */
static double tAt(const long k, const int planes, __constant const double* P)
{
    const double t = P[P_BASE] + (double)k * P[P_DT];
    return planes ? t / P[P_COSINE] : t;
}

/* Java's Math.min and Math.max for the clamp of an end weight (NaN stays NaN; signed zeros
   vanish in the weight's - 0.5 after it) */
static double javaMin(const double a, const double b)
{
    return a != a ? a : (b != b ? b : (a <= b ? a : b));
}

static double javaMax(const double a, const double b)
{
    return a != a ? a : (b != b ? b : (a >= b ? a : b));
}

/* One axis of FrameGeometry.BoxCut.cut for the box at P[LO..LO+2], P[HI..HI+2]: the lattice range
   [K0, K1), the chord [TIN, TOUT], and INSIDE cleared where the ray runs parallel to the axis outside
   the box's slab (the host returns "no sample" there). The direction is every work-item's, so the
   branches on it are uniform and the rest is straight-line code the compiler can vectorise across
   work-items. */
#define CUT_AXIS(a, oa, LO, HI, K0, K1, TIN, TOUT, INSIDE)                                  \
    {                                                                                      \
        const double da = P[P_DIR + (a)];                                                  \
        const double la = P[(LO) + (a)];                                                   \
        const double ha = P[(HI) + (a)];                                                   \
        if (da == 0) {                                                                     \
            INSIDE = INSIDE && (oa) >= la && (oa) < ha;                                    \
        } else {                                                                           \
            const double t1 = (la - (oa)) / da;                                            \
            const double t2 = (ha - (oa)) / da;                                            \
            if (da > 0) {                                                                  \
                K0 = max(K0, ceilIndex(t1, P));                                            \
                K1 = min(K1, ceilIndex(t2, P));                                            \
                TIN = t1 > TIN ? t1 : TIN;                                                 \
                TOUT = t2 < TOUT ? t2 : TOUT;                                              \
            } else {                                                                       \
                K0 = max(K0, aboveIndex(t2, P));                                           \
                K1 = min(K1, aboveIndex(t1, P));                                           \
                TIN = t2 > TIN ? t2 : TIN;                                                 \
                TOUT = t1 < TOUT ? t1 : TOUT;                                              \
            }                                                                              \
        }                                                                                  \
    }

/* One axis of FrameGeometry.owns for the brick's box: OWN cleared where the point of lattice
   index units U (of parameter tm) lies outside the box's slab on axis a, judged per axis in index
   units, half-open on the side the lattice's ranges are */
#define OWN_AXIS(a, oa, U, OWN)                                                             \
    {                                                                                      \
        const double da = P[P_DIR + (a)];                                                  \
        const double la = P[P_BRICK_LO + (a)];                                             \
        const double ha = P[P_BRICK_HI + (a)];                                             \
        if (da == 0) {                                                                     \
            OWN = OWN && (oa) >= la && (oa) < ha;                                          \
        } else {                                                                           \
            const double u1 = stepsOf((la - (oa)) / da * P[P_SCALE] - P[P_BASE], P[P_DT], P[P_INV_DT]); \
            const double u2 = stepsOf((ha - (oa)) / da * P[P_SCALE] - P[P_BASE], P[P_DT], P[P_INV_DT]); \
            OWN = OWN && (da > 0 ? (u1 <= (U) && (U) < u2) : (u2 < (U) && (U) <= u1));     \
        }                                                                                  \
    }

/*
 * One work-item per pixel of the width x (rays / width) rectangle, row by row. count gets -1 where
 * a ray would have more than 2^31 - 1 samples in the brick (the host then fails as it would have).
 * edges: 0 none (MIP, MinIP, slices), 1 end weights (integrals), 2 end segments (pre-integration);
 * plus 4 where a chord without a lattice sample takes one at its midpoint in the brick owning it
 * (BrickRays.shortChords: FrameGeometry.shortChord, midpoint, owns, shortChordWeights).
 * Every value is computed for every ray and the ray's own are selected, so that work-items do
 * not diverge.
 */
__kernel void raysetup(__constant const double* restrict P, __global const double* restrict terms, const long k0Clip,
                       const long k1Clip, const int ahead, const int planes, const int edges, const int width, const int rays,
                       __global real_t* restrict pos, __global int* restrict count, __global float2* restrict edge)
{
    const int i = get_global_id(0);
    if (i >= rays) return;
    const int col = i % width;
    const int row = i / width;
    __global const double* ct = terms + 3 * col;
    __global const double* rt = terms + 3 * width + 3 * row;
    const double o0 = (ct[0] + rt[0]) - P[P_BACK];
    const double o1 = (ct[1] + rt[1]) - P[P_BACK + 1];
    const double o2 = (ct[2] + rt[2]) - P[P_BACK + 2];
    /* the brick's range */
    long k0 = k0Clip;
    long k1 = k1Clip;
    double tIn = P[P_T_IN_CLIP];
    double tOut = P[P_T_OUT_CLIP];
    int inside = ahead != 0;
    CUT_AXIS(0, o0, P_BRICK_LO, P_BRICK_HI, k0, k1, tIn, tOut, inside)
    CUT_AXIS(1, o1, P_BRICK_LO, P_BRICK_HI, k0, k1, tIn, tOut, inside)
    CUT_AXIS(2, o2, P_BRICK_LO, P_BRICK_HI, k0, k1, tIn, tOut, inside)
    const int inBrick = inside && k1 > k0;
    const int shortChords = (edges & 4) != 0;
    const int ends = edges & 3;
    /* the volume's range and chord (for end weights and short chords) */
    long w0k = k0Clip;
    long w1k = k1Clip;
    double cIn = P[P_T_IN_CLIP];
    double cOut = P[P_T_OUT_CLIP];
    int inVol = 1;
    if (ends != 0 || shortChords) {
        CUT_AXIS(0, o0, P_VOLUME_LO, P_VOLUME_HI, w0k, w1k, cIn, cOut, inVol)
        CUT_AXIS(1, o1, P_VOLUME_LO, P_VOLUME_HI, w0k, w1k, cIn, cOut, inVol)
        CUT_AXIS(2, o2, P_VOLUME_LO, P_VOLUME_HI, w0k, w1k, cIn, cOut, inVol)
    }
    /* a chord with no lattice sample: its midpoint, where this brick owns it */
    const double tm = cIn + 0.5 * (cOut - cIn);
    const double um = stepsOf(tm * P[P_SCALE] - P[P_BASE], P[P_DT], P[P_INV_DT]);
    int own = shortChords && !inBrick && ahead != 0 && inVol && !(w1k > w0k) && cOut > cIn;
    OWN_AXIS(0, o0, um, own)
    OWN_AXIS(1, o1, um, own)
    OWN_AXIS(2, o2, um, own)
    const long k = k1 - k0;
    count[i] = own ? 1 : (!inBrick ? 0 : (k > 2147483647L ? -1 : (int)k));
    const double t = own ? tm : tAt(k0, planes, P);
    /* relative to the brick first, as on the host */
    const double rel0 = (o0 - P[P_ORIGIN]) + t * P[P_DIR];
    const double rel1 = (o1 - P[P_ORIGIN + 1]) + t * P[P_DIR + 1];
    const double rel2 = (o2 - P[P_ORIGIN + 2]) + t * P[P_DIR + 2];
    const double inv0 = P[P_INV_SPACING], inv1 = P[P_INV_SPACING + 1], inv2 = P[P_INV_SPACING + 2];
    const double p0 = inv0 == inv0 ? rel0 * inv0 : rel0 / P[P_SPACING];
    const double p1 = inv1 == inv1 ? rel1 * inv1 : rel1 / P[P_SPACING + 1];
    const double p2 = inv2 == inv2 ? rel2 * inv2 : rel2 / P[P_SPACING + 2];
    const int sampled = inBrick || own;
    pos[3 * i] = sampled ? (real_t)p0 : (real_t)0;
    pos[3 * i + 1] = sampled ? (real_t)p1 : (real_t)0;
    pos[3 * i + 2] = sampled ? (real_t)p2 : (real_t)0;
    if (ends == 0) return;
    /* the end weights where this brick holds a ray's end */
    const int inVolume = inVol && w1k > w0k;
    const int chordOk = inVolume && cOut > cIn;
    const int holdsFirst = w0k == k0;
    const int holdsLast = w1k == k1;
    double first;
    double last;
    if (planes) {
        const double st = P[P_DT] / P[P_COSINE];
        first = (tAt(w0k, planes, P) - cIn) / st;
        last = (cOut - tAt(w1k - 1, planes, P)) / st;
    } else {
        first = stepsOf(tAt(w0k, planes, P) - cIn, P[P_DT], P[P_INV_DT]);
        last = stepsOf(cOut - tAt(w1k - 1, planes, P), P[P_DT], P[P_INV_DT]);
    }
    const int weigh = chordOk && (holdsFirst || holdsLast);
    const double w0 = weigh ? javaMax(0, javaMin(1, first)) - 0.5 : 0;
    const double w1 = weigh ? javaMax(0, javaMin(1, last)) - 0.5 : 0;
    double e0;
    double e1;
    /* a short chord's sample: its length in steps L, each end L / 2 - 1/2 (end segments: L / 2) */
    const double len = cOut - cIn;
    const double lenSteps = planes ? len / (P[P_DT] / P[P_COSINE]) : stepsOf(len, P[P_DT], P[P_INV_DT]);
    const double endHalf = 0.5 * lenSteps - 0.5;
    if (own) {
        e0 = ends == 2 ? endHalf + 0.5 : endHalf;
        e1 = e0;
    } else if (ends == 2) {
        e0 = !inVolume || holdsFirst ? w0 + 0.5 : -1;
        e1 = !inVolume || holdsLast ? w1 + 0.5 : -1;
    } else {
        e0 = chordOk && holdsFirst ? w0 : 0;
        e1 = chordOk && holdsLast ? w1 : 0;
    }
    edge[i] = sampled ? (float2)((float)e0, (float)e1) : (float2)(0.0f, 0.0f);
}
