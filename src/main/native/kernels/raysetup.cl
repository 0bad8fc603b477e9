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
 * Parameters P (doubles, BrickRays.deviceParams): see the P_ indices below. Per column of the
 * rectangle three origin terms, then per row three (Camera.rayOriginTerms) in TERMS.
 */
#pragma OPENCL EXTENSION cl_khr_fp64 : enable
#pragma OPENCL FP_CONTRACT OFF

#ifdef VOLMR_FP64
typedef double real_t;
#else
typedef float real_t;
#endif

#define P_BACK 0
#define P_DIR 3
#define P_BRICK_LO 6
#define P_BRICK_HI 9
#define P_VOLUME_LO 12
#define P_VOLUME_HI 15
#define P_SCALE 18
#define P_BASE 19
#define P_DT 20
#define P_INV_DT 21
#define P_T_IN_CLIP 22
#define P_T_OUT_CLIP 23
#define P_COSINE 24
#define P_ORIGIN 25
#define P_INV_SPACING 28
#define P_SPACING 31

/* x / dt, by the multiplication the host uses where dt is a power of two (invDt is then not NaN) */
static double stepsOf(const double x, const double dt, const double invDt)
{
    return invDt == invDt ? x * invDt : x / dt;
}

/* FrameGeometry.ceilIndex and floorIndex */
static long ceilIndex(const double t, __constant const double* P)
{
    return convert_long_sat(ceil(stepsOf(t * P[P_SCALE] - P[P_BASE], P[P_DT], P[P_INV_DT])));
}

static long floorIndex(const double t, __constant const double* P)
{
    return convert_long_sat(floor(stepsOf(t * P[P_SCALE] - P[P_BASE], P[P_DT], P[P_INV_DT])));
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

/* FrameGeometry.BoxCut.cut for the box at P[lo..lo+2], P[hi..hi+2]: bit 0, the range holds a
   sample; bit 1 (with wantChord), the chord has positive length; range and chord are written
   only where the host writes them */
static int cutBox(const double o0, const double o1, const double o2, __constant const double* P, const int lo, const int hi,
                  const long k0Clip, const long k1Clip, const int wantChord, long* range, double* chord)
{
    long k0 = k0Clip;
    long k1 = k1Clip;
    double tIn = P[P_T_IN_CLIP];
    double tOut = P[P_T_OUT_CLIP];
    for (int a = 0; a < 3; a++) {
        const double da = P[P_DIR + a];
        const double oa = a == 0 ? o0 : (a == 1 ? o1 : o2);
        const double la = P[lo + a];
        const double ha = P[hi + a];
        if (da == 0) {
            if (oa >= la && oa < ha) continue;
            return 0;
        }
        const double t1 = (la - oa) / da;
        const double t2 = (ha - oa) / da;
        double tNear;
        double tFar;
        if (da > 0) {
            tNear = t1;
            tFar = t2;
            k0 = max(k0, ceilIndex(t1, P));
            k1 = min(k1, ceilIndex(t2, P));
        } else {
            tNear = t2;
            tFar = t1;
            k0 = max(k0, floorIndex(t2, P) + 1);
            k1 = min(k1, floorIndex(t1, P) + 1);
        }
        if (wantChord) {
            tIn = tNear > tIn ? tNear : tIn;
            tOut = tFar < tOut ? tFar : tOut;
        }
    }
    range[0] = k0;
    range[1] = k1;
    if (wantChord) {
        chord[0] = tIn;
        chord[1] = tOut;
        return (k1 > k0 ? 1 : 0) | (tOut > tIn ? 2 : 0);
    }
    return k1 > k0 ? 1 : 0;
}

/*
 * One work-item per pixel of the width x (rays / width) rectangle, row by row. count gets -1 where
 * a ray would have more than 2^31 - 1 samples in the brick (the host then fails as it would have).
 * edges: 0 none (MIP, MinIP, slices), 1 end weights (integrals), 2 end segments (pre-integration).
 */
__kernel void raysetup(__constant const double* P, __global const double* terms, const long k0Clip, const long k1Clip,
                       const int ahead, const int planes, const int edges, const int width, const int rays,
                       __global real_t* pos, __global int* count, __global float2* edge)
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
    long range[2];
    double unused[2];
    const int inBrick = ahead && (cutBox(o0, o1, o2, P, P_BRICK_LO, P_BRICK_HI, k0Clip, k1Clip, 0, range, unused) & 1) != 0;
    if (!inBrick) {
        count[i] = 0;
        pos[3 * i] = pos[3 * i + 1] = pos[3 * i + 2] = 0;
        if (edges != 0) edge[i] = (float2)(0.0f, 0.0f);
        return;
    }
    const long k = range[1] - range[0];
    count[i] = k > 2147483647L ? -1 : (int)k;
    const double t = tAt(range[0], planes, P);
    for (int a = 0; a < 3; a++) {
        const double oa = a == 0 ? o0 : (a == 1 ? o1 : o2);
        /* relative to the brick first, as on the host */
        const double rel = (oa - P[P_ORIGIN + a]) + t * P[P_DIR + a];
        const double inv = P[P_INV_SPACING + a];
        pos[3 * i + a] = (real_t)(inv == inv ? rel * inv : rel / P[P_SPACING + a]);
    }
    if (edges == 0) return;
    long whole[2];
    double chord[2];
    const int hit = cutBox(o0, o1, o2, P, P_VOLUME_LO, P_VOLUME_HI, k0Clip, k1Clip, 1, whole, chord);
    const int inVolume = (hit & 1) != 0;
    const int chordOk = inVolume && (hit & 2) != 0;
    double w0 = 0;
    double w1 = 0;
    if (chordOk && (whole[0] == range[0] || whole[1] == range[1])) {
        double first;
        double last;
        if (planes) {
            const double st = P[P_DT] / P[P_COSINE];
            first = (tAt(whole[0], planes, P) - chord[0]) / st;
            last = (chord[1] - tAt(whole[1] - 1, planes, P)) / st;
        } else {
            first = stepsOf(tAt(whole[0], planes, P) - chord[0], P[P_DT], P[P_INV_DT]);
            last = stepsOf(chord[1] - tAt(whole[1] - 1, planes, P), P[P_DT], P[P_INV_DT]);
        }
        w0 = javaMax(0, javaMin(1, first)) - 0.5;
        w1 = javaMax(0, javaMin(1, last)) - 0.5;
    }
    double e0 = 0;
    double e1 = 0;
    if (edges == 2) {
        e0 = !inVolume || whole[0] == range[0] ? w0 + 0.5 : -1;
        e1 = !inVolume || whole[1] == range[1] ? w1 + 0.5 : -1;
    } else if (chordOk) {
        if (whole[0] == range[0]) e0 = w0;
        if (whole[1] == range[1]) e1 = w1;
    }
    edge[i] = (float2)((float)e0, (float)e1);
}
