/*
 * VolMR segmented ray casting over one brick.
 *
 * One work-item per pixel of the brick's screen footprint. The host gives each ray the
 * brick-local voxel coordinates of its first lattice sample inside the brick (posBrick) and the
 * number of lattice samples the brick owns (count); samples are stepBrick apart. Brick-local
 * coordinates put the brick's first stored voxel (ghosts included) at 0.
 *
 * Build options (-D), chosen per scene:
 *   VOLMR_MIP | VOLMR_MINIP | VOLMR_AVERAGE | VOLMR_SUM | VOLMR_DVR | VOLMR_ISO   blend mode
 *   VOLMR_NEAREST | VOLMR_TRILINEAR | VOLMR_CUBIC  sampler (cubic: Catmull-Rom, 2 ghost voxels)
 *   VOLMR_FP64                       positions in double (exact lattice; needs cl_khr_fp64)
 *   VOLMR_IMAGE                      voxels in a 3D image read with the device's sampler (nearest or
 *                                    linear filtering in hardware on GPUs) instead of a buffer
 *   VOLMR_SAFE_LERP                  trilinear and cubic interpolation that cannot overflow (values near FLT_MAX;
 *                                    cubic overshoot saturates at +-FLT_MAX)
 *   VOLMR_PER_RAY_STEP               each ray has its own step (perspective): stepRay holds, per ray,
 *                                    the brick-local step and the ratio of its length to the lattice
 *                                    step, which scales opacity correction and ray sums
 *   VOLMR_EDGE_WEIGHTS               (average, sum, DVR) edge holds, per ray, the extra weight in steps
 *                                    of the brick's first and last sample (non-zero where they end the
 *                                    ray's chord through the volume), so that the samples' weights add
 *                                    up to the chord length (org.volmr.render.FrameGeometry.edgeWeights)
 *   VOLMR_VOXEL_T                    voxels in their stored type (uchar, char, ushort or short: 8- and 16-bit
 *                                    integers whose stored numbers are their values), converted to float as
 *                                    they are read; a quarter or half of a float brick's bytes
 *   VOLMR_PREINT                     (DVR) pre-integrated classification (org.volmr.render.PreIntegration): the
 *                                    segment between consecutive samples takes the transfer function's means
 *                                    along a linear ramp of values from a table (preTable: preN x preN float4
 *                                    entries, kBar r, g, b and tauBar, for front value node i and back node j at
 *                                    i + preN * j; value v at node (v - preLo) * preScale), bilinear between
 *                                    nodes. With VOLMR_EDGE_WEIGHTS edge then holds, per ray, the length in steps
 *                                    of the entry segment before the ray's first sample in the volume (negative:
 *                                    the ray has a sample before this brick, read one step back through the
 *                                    ghosts) and of the exit segment after its last (negative: not in this brick).
 *   VOLMR_TILED                      2D work-groups of square screen tiles instead of 1D runs of rays
 *   VOLMR_SKIP                       (MIP, MinIP, DVR; nearest or trilinear) empty-space skipping over a
 *                                    coarse grid of cells of VOLMR_CELL^3 voxels (org.volmr.volume.CellRanges):
 *                                    cellKey holds per cell an upper bound of any sample in it (MIP), a lower
 *                                    bound (MinIP) or 1 where every sample maps to zero opacity (DVR); a ray
 *                                    leaps a cell that cannot raise its maximum, lower its minimum or add
 *                                    opacity. The skipped samples would not have changed the result, so the
 *                                    image is the same bit for bit.
 *   VOLMR_PACKET=W                   (MIP, MinIP, average, sum, DVR; nearest or trilinear buffer sampling; not with
 *                                    VOLMR_TILED) each work-item casts a packet of W (8 or 16) neighbouring rays
 *                                    with W-wide vector arithmetic, the rays of a packet stepping together and each
 *                                    lane masked once its own ray is done. CPU devices (PoCL) run one work-item's
 *                                    code scalar, not across work-items, when the kernel loops a per-ray number of
 *                                    times; the packet puts the SIMD lanes to work. Each lane computes exactly what
 *                                    the scalar kernel computes for its ray (same operations in the same order), so
 *                                    images are the same (DVR within float rounding of the vector exp, log1p and
 *                                    expm1). A packet is a block of VOLMR_PACKET_W x (W / VOLMR_PACKET_W) neighbouring
 *                                    pixels of the raysWide-pixel-wide rectangle of rays, and the packets go tile by
 *                                    tile (tiles of VOLMR_PACKET_TILE pixels square, row by row; a tile's blocks row
 *                                    by row), so the packets that run one after another sample a compact bundle of
 *                                    the brick and find its voxels in cache; lanes outside the rectangle cast
 *                                    nothing; the host launches ClBrickKernel.packetCount work-items. With VOLMR_SKIP (MIP,
 *                                    MinIP, DVR) a packet leaps blocks of 8 samples at once, when the cells around
 *                                    all its running lanes' positions in the block may be leapt (lane by lane, as
 *                                    one ray does, was measured slower on PoCL: lanes leave their cells at
 *                                    different samples); MIP and MinIP first take every 8th sample for a bound.
 */
#ifdef VOLMR_FP64
#pragma OPENCL EXTENSION cl_khr_fp64 : enable
typedef double real_t;
#else
typedef float real_t;
#endif

#if !defined(VOLMR_MIP) && !defined(VOLMR_MINIP) && !defined(VOLMR_AVERAGE) && !defined(VOLMR_SUM) && !defined(VOLMR_DVR) \
    && !defined(VOLMR_ISO)
#error "define one blend mode: VOLMR_MIP, VOLMR_MINIP, VOLMR_AVERAGE, VOLMR_SUM, VOLMR_DVR or VOLMR_ISO"
#endif

/* Isosurface light model: a headlight (light along the view ray), two-sided Blinn-Phong. Its constants
   come from org.volmr.render.LightModel as build options, so the kernel and the reference share them. */
#if defined(VOLMR_ISO) && (!defined(ISO_AMBIENT) || !defined(ISO_DIFFUSE) || !defined(ISO_SPECULAR) || !defined(ISO_SHININESS))
#error "VOLMR_ISO needs ISO_AMBIENT, ISO_DIFFUSE, ISO_SPECULAR and ISO_SHININESS (org.volmr.render.LightModel.defines())"
#endif
/* Post-classified DVR (not pre-integrated) ends a ray that turns opaque enough with the block of
   ERT_EVERY of the brick's samples in which it did, in both kernels: the packet kernels recompute
   exp(-tau) from their compensated sums only at block ends */
#define ERT_EVERY 8

#if !defined(VOLMR_NEAREST) && !defined(VOLMR_TRILINEAR) && !defined(VOLMR_CUBIC)
#error "define VOLMR_NEAREST, VOLMR_TRILINEAR or VOLMR_CUBIC"
#endif

#ifdef VOLMR_IMAGE
#define VOX_PARAM __read_only image3d_t vox
#elif defined(VOLMR_VOXEL_T)
#define VOX_PARAM __global const VOLMR_VOXEL_T* vox
#else
#define VOX_PARAM __global const float* vox
#endif

#define VOXEL(vox, x, y, z) ((float)(vox)[(size_t)(x) + (size_t)nx * ((size_t)(y) + (size_t)ny * (size_t)(z))])

#ifdef VOLMR_CUBIC
/* Catmull-Rom weights of the taps at -1, 0, 1, 2 for fraction t in [0, 1). */
static void catmullRom(float t, float* w)
{
    float t2 = t * t;
    float t3 = t2 * t;
    w[0] = 0.5f * (-t3 + 2.0f * t2 - t);
    w[1] = 0.5f * (3.0f * t3 - 5.0f * t2 + 2.0f);
    w[2] = 0.5f * (-3.0f * t3 + 4.0f * t2 + t);
    w[3] = 0.5f * (t3 - t2);
}
#endif

#if defined(VOLMR_TRILINEAR) && !defined(VOLMR_IMAGE)
#ifdef VOLMR_SAFE_LERP
/* Linear interpolation that cannot overflow, for volumes whose values come within a factor 4 of
   FLT_MAX (the host decides from volume.json's value range): mix(a, b, t) = a + (b - a) * t
   overflows to Inf (and Inf * 0 to NaN) once b - a exceeds FLT_MAX, e.g. for neighbours -3e38 and
   3e38. Each product here is at most max(|a|, |b|); the clamp keeps the rounded sum inside
   [min(a, b), max(a, b)]. It costs about 40% of a trilinear MIP on PoCL, so other volumes skip it. */
static float lerpSafe(float a, float b, float t)
{
    return clamp((1.0f - t) * a + t * b, fmin(a, b), fmax(a, b));
}
#else
/* |a|, |b| <= FLT_MAX / 4: b - a and a + (b - a) * t stay finite. */
#define lerpSafe(a, b, t) mix((a), (b), (t))
#endif
#endif

static float sampleBrick(VOX_PARAM, const int nx, const int ny, const int nz,
                         real_t px, real_t py, real_t pz)
{
#if defined(VOLMR_IMAGE)
    /* texel centres at i + 0.5; clamp-to-edge equals clamping the position to [0, n - 1] */
#ifdef VOLMR_NEAREST
    const sampler_t smp = CLK_NORMALIZED_COORDS_FALSE | CLK_ADDRESS_CLAMP_TO_EDGE | CLK_FILTER_NEAREST;
#else
    const sampler_t smp = CLK_NORMALIZED_COORDS_FALSE | CLK_ADDRESS_CLAMP_TO_EDGE | CLK_FILTER_LINEAR;
#endif
    return read_imagef(vox, smp, (float4)((float)(px + (real_t)0.5), (float)(py + (real_t)0.5), (float)(pz + (real_t)0.5), 0.0f)).x;
#elif defined(VOLMR_NEAREST)
    int ix = clamp((int)floor(px + (real_t)0.5), 0, nx - 1);
    int iy = clamp((int)floor(py + (real_t)0.5), 0, ny - 1);
    int iz = clamp((int)floor(pz + (real_t)0.5), 0, nz - 1);
    return VOXEL(vox, ix, iy, iz);
#elif defined(VOLMR_CUBIC)
    real_t cx = clamp(px, (real_t)0, (real_t)(nx - 1));
    real_t cy = clamp(py, (real_t)0, (real_t)(ny - 1));
    real_t cz = clamp(pz, (real_t)0, (real_t)(nz - 1));
    int x0 = (int)floor(cx);
    int y0 = (int)floor(cy);
    int z0 = (int)floor(cz);
    float wx[4], wy[4], wz[4];
    catmullRom((float)(cx - (real_t)x0), wx);
    catmullRom((float)(cy - (real_t)y0), wy);
    catmullRom((float)(cz - (real_t)z0), wz);
#ifdef VOLMR_SAFE_LERP
    /* values near FLT_MAX: taps summed at a quarter (|weights| add up to at most 1.25 an axis, so no
       partial sum overflows), the overshoot past float's range saturating at +-FLT_MAX */
    const float tapScale = 0.25f;
#else
    const float tapScale = 1.0f;
#endif
    float acc = 0.0f;
    for (int k = 0; k < 4; k++) {
        int z = clamp(z0 - 1 + k, 0, nz - 1);
        float plane = 0.0f;
        for (int j = 0; j < 4; j++) {
            int y = clamp(y0 - 1 + j, 0, ny - 1);
            float row = 0.0f;
            for (int i = 0; i < 4; i++) {
                row += wx[i] * (tapScale * VOXEL(vox, clamp(x0 - 1 + i, 0, nx - 1), y, z));
            }
            plane += wy[j] * row;
        }
        acc += wz[k] * plane;
    }
#ifdef VOLMR_SAFE_LERP
    return clamp(acc * 4.0f, -FLT_MAX, FLT_MAX);
#else
    return acc;
#endif
#else
    real_t cx = clamp(px, (real_t)0, (real_t)(nx - 1));
    real_t cy = clamp(py, (real_t)0, (real_t)(ny - 1));
    real_t cz = clamp(pz, (real_t)0, (real_t)(nz - 1));
    int x0 = (int)floor(cx);
    int y0 = (int)floor(cy);
    int z0 = (int)floor(cz);
    int x1 = min(x0 + 1, nx - 1);
    int y1 = min(y0 + 1, ny - 1);
    int z1 = min(z0 + 1, nz - 1);
    float fx = (float)(cx - (real_t)x0);
    float fy = (float)(cy - (real_t)y0);
    float fz = (float)(cz - (real_t)z0);
    float c00 = lerpSafe(VOXEL(vox, x0, y0, z0), VOXEL(vox, x1, y0, z0), fx);
    float c10 = lerpSafe(VOXEL(vox, x0, y1, z0), VOXEL(vox, x1, y1, z0), fx);
    float c01 = lerpSafe(VOXEL(vox, x0, y0, z1), VOXEL(vox, x1, y0, z1), fx);
    float c11 = lerpSafe(VOXEL(vox, x0, y1, z1), VOXEL(vox, x1, y1, z1), fx);
    return lerpSafe(lerpSafe(c00, c10, fy), lerpSafe(c01, c11, fy), fz);
#endif
}

#ifdef VOLMR_SKIP
#ifndef VOLMR_CELL
#error "VOLMR_SKIP needs VOLMR_CELL (org.volmr.volume.CellRanges.CELL)"
#endif
/* How many samples from position p (in cell c) until the ray may leave the cell: samples k < span lie
   inside the cell's box (up to rounding, which the cell ranges' one-voxel apron covers); a sample on a
   face counts as outside, which only skips less. At least 1. */
static int cellSpan(real_t px, real_t py, real_t pz, real_t sx, real_t sy, real_t sz, int cx, int cy, int cz)
{
    real_t t = (real_t)1e30f;
    if (sx > (real_t)0) t = fmin(t, ((real_t)((cx + 1) * VOLMR_CELL) - px) / sx);
    else if (sx < (real_t)0) t = fmin(t, ((real_t)(cx * VOLMR_CELL) - px) / sx);
    if (sy > (real_t)0) t = fmin(t, ((real_t)((cy + 1) * VOLMR_CELL) - py) / sy);
    else if (sy < (real_t)0) t = fmin(t, ((real_t)(cy * VOLMR_CELL) - py) / sy);
    if (sz > (real_t)0) t = fmin(t, ((real_t)((cz + 1) * VOLMR_CELL) - pz) / sz);
    else if (sz < (real_t)0) t = fmin(t, ((real_t)(cz * VOLMR_CELL) - pz) / sz);
    real_t k = ceil(t);
    return k < (real_t)1 ? 1 : (k > (real_t)1073741824 ? 1073741824 : (int)k);
}

/* At sample s (position px, py, pz): when s enters a new cell, find where the cell ends (cellEnd,
   at most n) and, when SKIPPABLE(key) holds for the cell's key, leap to it. */
#define CELL_LEAP(SKIPPABLE)                                                                            \
    if (s >= cellEnd) {                                                                                 \
        const real_t inv = (real_t)1 / (real_t)VOLMR_CELL;                                              \
        int cx = clamp((int)(px * inv), 0, gx - 1);                                                     \
        int cy = clamp((int)(py * inv), 0, gy - 1);                                                     \
        int cz = clamp((int)(pz * inv), 0, gz - 1);                                                     \
        cellEnd = min(n, s + cellSpan(px, py, pz, stepX, stepY, stepZ, cx, cy, cz));                    \
        const float key = cellKey[cx + gx * (cy + gy * cz)];                                            \
        if (SKIPPABLE(key)) { leapt += cellEnd - s; s = cellEnd - 1; continue; }                        \
    }
#define MIP_SKIPPABLE(key) ((key) <= m)
#define MINIP_SKIPPABLE(key) ((key) >= m)
#define MIP_SKIPPABLE_BY(key, bound) ((key) <= (bound))
#define MINIP_SKIPPABLE_BY(key, bound) ((key) >= (bound))
#define DVR_SKIPPABLE(key) ((key) > 0.0f)
#else
#define CELL_LEAP(SKIPPABLE)
#endif

#ifdef VOLMR_DVR
/* Piecewise-linear transfer function over tfCount control points; constant outside. tfValue holds
   the points' values, then per segment j the inverse of its span (0 where the span is 0, infinite
   where the inverse passes float's range: such a segment divides), so that a sample's weight in its
   segment is a product, not a division */
static float4 transfer(__global const float* tfValue, __global const float4* tfColor, const int tfCount, float v)
{
    if (v <= tfValue[0]) return tfColor[0];
    if (v >= tfValue[tfCount - 1]) return tfColor[tfCount - 1];
    int j = 0;
    while (j + 1 < tfCount && tfValue[j + 1] <= v) j++;
    const float inv = tfValue[tfCount + j];
    float t = inv > 0.0f ? (isinf(inv) ? (v - tfValue[j]) / (tfValue[j + 1] - tfValue[j]) : (v - tfValue[j]) * inv) : 1.0f;
    return tfColor[j] + (tfColor[j + 1] - tfColor[j]) * t;
}
#ifdef VOLMR_PREINT
/* preLookupP for one ray */
static float4 preLookup(__global const float* t, const int n, const float lo, const float scale, const float a, const float b)
{
    const float ua = clamp((a - lo) * scale, 0.0f, (float)(n - 1));
    const float ub = clamp((b - lo) * scale, 0.0f, (float)(n - 1));
    const int ia = min((int)ua, n - 2), ib = min((int)ub, n - 2);
    const float fa = ua - (float)ia, fb = ub - (float)ib;
    const int k00 = 4 * (ia + n * ib), k10 = k00 + 4, k01 = k00 + 4 * n, k11 = k01 + 4;
    return mix(mix(vload4(0, t + k00), vload4(0, t + k10), fa), mix(vload4(0, t + k01), vload4(0, t + k11), fa), fb);
}
#endif
#endif


#ifdef VOLMR_PACKET
#if defined(VOLMR_TILED) || defined(VOLMR_IMAGE) || defined(VOLMR_CUBIC) || defined(VOLMR_ISO)
#error "VOLMR_PACKET takes MIP, MinIP, average, sum or DVR with nearest or trilinear buffer sampling, without VOLMR_TILED"
#endif
#if defined(VOLMR_SKIP) && !defined(VOLMR_MIP) && !defined(VOLMR_MINIP) && !defined(VOLMR_DVR)
#error "VOLMR_PACKET with VOLMR_SKIP takes MIP, MinIP or DVR"
#endif
#if VOLMR_PACKET != 8 && VOLMR_PACKET != 16
#error "VOLMR_PACKET is 8 or 16"
#endif
/* a packet's block of pixels (VOLMR_PACKET_W wide) and the tiles the blocks go by, from the host
   (org.volmr.cl.ClBrickKernel.packetOptions), which launches as many work-items: tiles over the
   rectangle times blocks per tile */
#if !defined(VOLMR_PACKET_W) || !defined(VOLMR_PACKET_TILE)
#error "VOLMR_PACKET needs VOLMR_PACKET_W and VOLMR_PACKET_TILE (org.volmr.cl.ClBrickKernel.packetOptions)"
#endif
#define PACKET_W VOLMR_PACKET_W
#define PACKET_H (VOLMR_PACKET / PACKET_W)
#define PACKET_TILE VOLMR_PACKET_TILE
#define PACKET_BLOCKS_PER_TILE ((PACKET_TILE / PACKET_W) * (PACKET_TILE / PACKET_H))
#if defined(VOLMR_PREINT) && defined(VOLMR_SKIP)
#error "VOLMR_PREINT takes no VOLMR_SKIP (a segment's ramp may cross values its two cells do not hold)"
#endif
#if VOLMR_PACKET == 8
typedef float8 floatP;
typedef int8 intP;
#define PACKED(f) f##8
#define GATHER_P(idx) ((floatP)(VOX1(idx.s0), VOX1(idx.s1), VOX1(idx.s2), VOX1(idx.s3), \
                                VOX1(idx.s4), VOX1(idx.s5), VOX1(idx.s6), VOX1(idx.s7)))
#elif VOLMR_PACKET == 16
typedef float16 floatP;
typedef int16 intP;
#define PACKED(f) f##16
#define GATHER_P(idx) ((floatP)(VOX1(idx.s0), VOX1(idx.s1), VOX1(idx.s2), VOX1(idx.s3), \
                                VOX1(idx.s4), VOX1(idx.s5), VOX1(idx.s6), VOX1(idx.s7), \
                                VOX1(idx.s8), VOX1(idx.s9), VOX1(idx.sa), VOX1(idx.sb), \
                                VOX1(idx.sc), VOX1(idx.sd), VOX1(idx.se), VOX1(idx.sf)))
#else
#error "VOLMR_PACKET must be 8 or 16"
#endif
#define VOX1(k) ((float)vox[(k)])
#define ARR_GATHER_P(arr, idx, c) ARR_GATHER_P_T(floatP, arr, idx, c)
#define ARR_GATHER_P_T(T, arr, idx, c) ((T)(arr[idx.s0 + c], arr[idx.s1 + c], arr[idx.s2 + c], arr[idx.s3 + c], \
                                             arr[idx.s4 + c], arr[idx.s5 + c], arr[idx.s6 + c], arr[idx.s7 + c] \
                                             ARR_GATHER_HI(arr, idx, c)))
#if VOLMR_PACKET == 16
#define ARR_GATHER_HI(arr, idx, c) , arr[idx.s8 + c], arr[idx.s9 + c], arr[idx.sa + c], arr[idx.sb + c], \
                                   arr[idx.sc + c], arr[idx.sd + c], arr[idx.se + c], arr[idx.sf + c]
#else
#define ARR_GATHER_HI(arr, idx, c)
#endif
#ifdef VOLMR_FP64
typedef PACKED(double) realP;
#else
typedef floatP realP;
#endif
#define convert_intP PACKED(convert_int)
#define convert_floatP PACKED(convert_float)
#define vloadP PACKED(vload)
#define vstoreP PACKED(vstore)
#if defined(VOLMR_VOXEL_T) && defined(VOLMR_VOXEL_BITS) && VOLMR_VOXEL_BITS < 32
/* 8- and 16-bit voxels (on a little-endian device, in a buffer of whole words) are gathered as the
   aligned 32-bit words that hold them, then shifted out: a word gather is one vector instruction on
   CPUs, a byte or short gather is one load per lane; the values are the same */
#if VOLMR_PACKET == 16
typedef uint16 uintP;
#else
typedef uint8 uintP;
#endif
#if VOLMR_VOXEL_BITS == 8
#define VOXELS_PER_WORD_LOG2 2
#else
#define VOXELS_PER_WORD_LOG2 1
#endif
static floatP gatherWordsP(__global const VOLMR_VOXEL_T* vox, const intP idx)
{
    __global const uint* w = (__global const uint*)vox;
    const intP wi = idx >> VOXELS_PER_WORD_LOG2;
    const uintP words = ARR_GATHER_P_T(uintP, w, wi, 0);
    const uintP shift = PACKED(convert_uint)((idx & ((1 << VOXELS_PER_WORD_LOG2) - 1)) * VOLMR_VOXEL_BITS);
#ifdef VOLMR_VOXEL_SIGNED
    /* the voxel's bits to the top, then an arithmetic shift down sign-extends them */
    return convert_floatP(PACKED(as_int)(words << ((uintP)(32 - VOLMR_VOXEL_BITS) - shift)) >> (32 - VOLMR_VOXEL_BITS));
#else
    return convert_floatP((words >> shift) & (uintP)((1u << VOLMR_VOXEL_BITS) - 1u));
#endif
}
#undef GATHER_P
#define GATHER_P(idx) gatherWordsP(vox, (idx))
#endif

#if defined(VOLMR_TRILINEAR) && defined(VOLMR_SAFE_LERP)
#define LERP_P(a, b, t) clamp((1.0f - (t)) * (a) + (t) * (b), fmin((a), (b)), fmax((a), (b)))
#elif defined(VOLMR_TRILINEAR)
#define LERP_P(a, b, t) mix((a), (b), (t))
#endif

#ifndef VOLMR_NEAREST
/* the trilinear blend of the 8 voxels from corner (x0, y0, z0), which the caller keeps inside the brick; the far
   corner held at the brick's last voxel on each axis */
static floatP trilerpP(VOX_PARAM, const int nx, const int ny, const int nz, const intP x0, const intP y0, const intP z0,
                       const floatP fx, const floatP fy, const floatP fz)
{
    intP dx = min(x0 + 1, nx - 1) - x0;
    intP dy = (min(y0 + 1, ny - 1) - y0) * nx;
    intP dz = (min(z0 + 1, nz - 1) - z0) * (nx * ny);
    intP k000 = x0 + nx * (y0 + ny * z0);
    intP k100 = k000 + dx, k010 = k000 + dy, k110 = k100 + dy;
    floatP c00 = LERP_P(GATHER_P(k000), GATHER_P(k100), fx);
    floatP c10 = LERP_P(GATHER_P(k010), GATHER_P(k110), fx);
    floatP c01 = LERP_P(GATHER_P((k000 + dz)), GATHER_P((k100 + dz)), fx);
    floatP c11 = LERP_P(GATHER_P((k010 + dz)), GATHER_P((k110 + dz)), fx);
    return LERP_P(LERP_P(c00, c10, fy), LERP_P(c01, c11, fy), fz);
}
#endif

/* sampleBrick for a packet of positions, lane by lane the same operations (the host keeps a packet
   brick's voxel count below 2^31, so int indices are exact) */
static floatP sampleP(VOX_PARAM, const int nx, const int ny, const int nz, realP px, realP py, realP pz)
{
#ifdef VOLMR_NEAREST
    intP ix = clamp(convert_intP(floor(px + (real_t)0.5)), 0, nx - 1);
    intP iy = clamp(convert_intP(floor(py + (real_t)0.5)), 0, ny - 1);
    intP iz = clamp(convert_intP(floor(pz + (real_t)0.5)), 0, nz - 1);
    intP k = ix + nx * (iy + ny * iz);
    return GATHER_P(k);
#else
    realP cx = clamp(px, (real_t)0, (real_t)(nx - 1));
    realP cy = clamp(py, (real_t)0, (real_t)(ny - 1));
    realP cz = clamp(pz, (real_t)0, (real_t)(nz - 1));
    realP fx0 = floor(cx), fy0 = floor(cy), fz0 = floor(cz);
    intP x0 = convert_intP(fx0), y0 = convert_intP(fy0), z0 = convert_intP(fz0);
    floatP fx = convert_floatP(cx - fx0), fy = convert_floatP(cy - fy0), fz = convert_floatP(cz - fz0);
    return trilerpP(vox, nx, ny, nz, x0, y0, z0, fx, fy, fz);
#endif
}

#if defined(VOLMR_FP64) && defined(VOLMR_TRILINEAR) && (defined(VOLMR_DVR) || defined(VOLMR_SUM) || defined(VOLMR_AVERAGE))
/* Block-relative positions for trilinear packets that integrate (DVR, ray sum, average): every
   POS_BLOCK samples a lane's position is computed in double, as sampleP's caller does, and split
   into an integer voxel and a float fraction; the samples in between add k steps in float to that
   fraction (k < POS_BLOCK, so the offset stays small and its float error below 2e-6 of a voxel at
   steps up to 2). The block's first sample is the double path's (but where its fraction rounds up
   to 1 in float); the others differ by that error, a value error far inside these modes' bounds
   (1e-5), at half the double arithmetic per sample. MIP, MinIP and slices keep double positions throughout: their images are the same
   bits whatever the bricking (blocks start at each brick's first sample, so another bricking
   would round the float offsets differently). */
#define VOLMR_BLOCK_POS
#define POS_BLOCK 8
typedef struct {
    int u0;
    intP ix, iy, iz;
    floatP fx, fy, fz;
} BlockPos;

static void blockPosAt(BlockPos* b, const realP X0, const realP Y0, const realP Z0, const realP SX, const realP SY,
                       const realP SZ, const int u)
{
    b->u0 = u & ~(POS_BLOCK - 1);
    const realP ru = (realP)((real_t)b->u0);
    const realP bx = X0 + ru * SX, by = Y0 + ru * SY, bz = Z0 + ru * SZ;
    const realP flx = floor(bx), fly = floor(by), flz = floor(bz);
    b->ix = convert_intP(flx);
    b->iy = convert_intP(fly);
    b->iz = convert_intP(flz);
    b->fx = convert_floatP(bx - flx);
    b->fy = convert_floatP(by - fly);
    b->fz = convert_floatP(bz - flz);
}

/* one axis of sampleP's clamp for a position (integer i, float offset c): below 0 voxel 0, at or
   past n - 1 voxel n - 1, both with fraction 0 */
#define SPLIT_AXIS(i, c, n, x0, f)                                  \
    {                                                                \
        const floatP fl = floor(c);                                  \
        x0 = (i) + convert_intP(fl);                                 \
        f = select((c) - fl, (floatP)0.0f, (x0 < 0) | (x0 >= (n) - 1)); \
        x0 = clamp(x0, 0, (n) - 1);                                  \
    }

/* sampleP at sample u of the lanes' rays, through the block positions in b */
static floatP sampleAtP(VOX_PARAM, const int nx, const int ny, const int nz, BlockPos* b, const realP X0,
                        const realP Y0, const realP Z0, const realP SX, const realP SY, const realP SZ,
                        const floatP SXf, const floatP SYf, const floatP SZf, const int u)
{
    if (u < b->u0 || u >= b->u0 + POS_BLOCK) blockPosAt(b, X0, Y0, Z0, SX, SY, SZ, u);
    const float k = (float)(u - b->u0);
    intP x0, y0, z0;
    floatP fx, fy, fz;
    SPLIT_AXIS(b->ix, b->fx + k * SXf, nx, x0, fx)
    SPLIT_AXIS(b->iy, b->fy + k * SYf, ny, y0, fy)
    SPLIT_AXIS(b->iz, b->fz + k * SZf, nz, z0, fz)
    return trilerpP(vox, nx, ny, nz, x0, y0, z0, fx, fy, fz);
}
#define POS_SETUP                                                                   \
    BlockPos bpos;                                                                  \
    bpos.u0 = INT_MIN / 2;                                                          \
    const floatP SXf = convert_floatP(SX), SYf = convert_floatP(SY), SZf = convert_floatP(SZ);
#define SAMPLE_AT(u) sampleAtP(vox, nx, ny, nz, &bpos, X0, Y0, Z0, SX, SY, SZ, SXf, SYf, SZf, (u))
#else
#define POS_SETUP
#define SAMPLE_AT(u) sampleP(vox, nx, ny, nz, X0 + (realP)((real_t)(u)) * SX, Y0 + (realP)((real_t)(u)) * SY, \
                             Z0 + (realP)((real_t)(u)) * SZ)
#endif

#ifdef VOLMR_DVR
/* transfer() for a packet of values, branch-free: the segment is found by selects over the control
   points (the scalar search's j is the number of inner points at or below v), then interpolated
   with the same formula; outside the points the end colours hold */
static void transferP(__global const float* tfValue, __global const float4* tfColor, const int tfCount, const bool divides,
                      const floatP v, floatP* r, floatP* g, floatP* b, floatP* a)
{
    const int second = min(1, tfCount - 1);
    floatP v0 = (floatP)tfValue[0], v1 = (floatP)tfValue[second], inv = (floatP)tfValue[tfCount];
    const float4 first = tfColor[0], last = tfColor[tfCount - 1], c1 = tfColor[second];
    floatP r0 = (floatP)first.x, g0 = (floatP)first.y, b0 = (floatP)first.z, a0 = (floatP)first.w;
    floatP r1 = (floatP)c1.x, g1 = (floatP)c1.y, b1 = (floatP)c1.z, a1 = (floatP)c1.w;
    for (int k = 1; k + 1 < tfCount; k++) {
        const intP at = (floatP)tfValue[k] <= v;
        const float4 ck = tfColor[k], cn = tfColor[k + 1];
        v0 = select(v0, (floatP)tfValue[k], at);
        v1 = select(v1, (floatP)tfValue[k + 1], at);
        inv = select(inv, (floatP)tfValue[tfCount + k], at);
        r0 = select(r0, (floatP)ck.x, at);
        g0 = select(g0, (floatP)ck.y, at);
        b0 = select(b0, (floatP)ck.z, at);
        a0 = select(a0, (floatP)ck.w, at);
        r1 = select(r1, (floatP)cn.x, at);
        g1 = select(g1, (floatP)cn.y, at);
        b1 = select(b1, (floatP)cn.z, at);
        a1 = select(a1, (floatP)cn.w, at);
    }
    /* segments whose inverse span passes float's range (subnormal spans; divides: the transfer
       function has one) divide, as the scalar transfer(); the other lanes take the product either way */
    const floatP q = divides ? select((v - v0) * inv, (v - v0) / (v1 - v0), isinf(inv)) : (v - v0) * inv;
    const floatP t = select((floatP)1.0f, q, inv > 0.0f);
    const intP below = v <= tfValue[0];
    const intP above = v >= tfValue[tfCount - 1];
    *r = select(select(r0 + (r1 - r0) * t, (floatP)last.x, above), (floatP)first.x, below);
    *g = select(select(g0 + (g1 - g0) * t, (floatP)last.y, above), (floatP)first.y, below);
    *b = select(select(b0 + (b1 - b0) * t, (floatP)last.z, above), (floatP)first.z, below);
    *a = select(select(a0 + (a1 - a0) * t, (floatP)last.w, above), (floatP)first.w, below);
}

#ifdef VOLMR_PREINT
/* The pre-integration table's means for front values a and back values b, bilinear between nodes */
static void preLookupP(__global const float* t, const int n, const float lo, const float scale, const floatP a,
                       const floatP b, floatP* kr, floatP* kg, floatP* kb, floatP* tb)
{
    const floatP ua = clamp((a - lo) * scale, 0.0f, (float)(n - 1));
    const floatP ub = clamp((b - lo) * scale, 0.0f, (float)(n - 1));
    const intP ia = min(convert_intP(ua), n - 2), ib = min(convert_intP(ub), n - 2);
    const floatP fa = ua - convert_floatP(ia), fb = ub - convert_floatP(ib);
    const intP k00 = 4 * (ia + n * ib), k10 = k00 + 4, k01 = k00 + 4 * n, k11 = k01 + 4;
#define PRE_BILERP(c) mix(mix(ARR_GATHER_P(t, k00, c), ARR_GATHER_P(t, k10, c), fa), \
                          mix(ARR_GATHER_P(t, k01, c), ARR_GATHER_P(t, k11, c), fa), fb)
    *kr = PRE_BILERP(0);
    *kg = PRE_BILERP(1);
    *kb = PRE_BILERP(2);
    *tb = PRE_BILERP(3);
#undef PRE_BILERP
}
#endif
#endif

#ifdef VOLMR_SKIP
/* the smallest or largest lane of a packet, by halves */
#ifdef VOLMR_FP64
typedef double8 real8_t;
typedef double4 real4_t;
typedef double2 real2_t;
#else
typedef float8 real8_t;
typedef float4 real4_t;
typedef float2 real2_t;
#endif
#if VOLMR_PACKET == 16
#define LANES_TO_8(f, v) f((v).lo, (v).hi)
#else
#define LANES_TO_8(f, v) (v)
#endif
#define LANE_REDUCTION(name, T, T8, T4, T2, P, f)   \
    static T name(const P v)                         \
    {                                                \
        const T8 a = LANES_TO_8(f, v);               \
        const T4 b = f(a.lo, a.hi);                  \
        const T2 c = f(b.lo, b.hi);                  \
        return f(c.s0, c.s1);                        \
    }
LANE_REDUCTION(minLaneR, real_t, real8_t, real4_t, real2_t, realP, fmin)
LANE_REDUCTION(maxLaneR, real_t, real8_t, real4_t, real2_t, realP, fmax)
LANE_REDUCTION(minLaneF, float, float8, float4, float2, floatP, fmin)
LANE_REDUCTION(maxLaneF, float, float8, float4, float2, floatP, fmax)
#endif

/* the largest lane of an int packet */
static int maxLane(intP v)
{
    int a[VOLMR_PACKET];
    vstoreP(v, 0, a);
    int m = a[0];
    for (int l = 1; l < VOLMR_PACKET; l++) m = max(m, a[l]);
    return m;
}

#ifdef VOLMR_SKIP
#define SKIP_EVERY 8
/* The cells (cx0, cx1, cy0, cy1, cz0, cz1 in c) around the positions of the live lanes over samples
   u0 .. u1: a box from each live lane's first and last position in the block (the lattice is straight,
   so a lane's positions in between lie in that box; the cells' one-voxel apron covers trilinear
   neighbours) */
/* LEAP: whether KEY_LEAPS(key) holds for every cell of box c (from blockCells) */
#define BLOCK_LEAPS(LEAP, c, KEY_LEAPS)                                                         \
    LEAP = true;                                                                                \
    for (int cz = (c)[4]; cz <= (c)[5] && LEAP; cz++) {                                         \
        for (int cy = (c)[2]; cy <= (c)[3] && LEAP; cy++) {                                     \
            for (int cx = (c)[0]; cx <= (c)[1] && LEAP; cx++) {                                 \
                LEAP = KEY_LEAPS(cellKey[cx + gx * (cy + gy * cz)]);                            \
            }                                                                                   \
        }                                                                                       \
    }
static void blockCells(const realP X0, const realP Y0, const realP Z0, const realP SX, const realP SY, const realP SZ,
                       const intP live, const int u0, const int u1, const int gx, const int gy, const int gz, int* c)
{
    const real_t inv = (real_t)1 / (real_t)VOLMR_CELL;
    const realP ra = (realP)((real_t)u0), rb = (realP)((real_t)u1);
    const realP xa = X0 + ra * SX, xb = X0 + rb * SX;
    const realP ya = Y0 + ra * SY, yb = Y0 + rb * SY;
    const realP za = Z0 + ra * SZ, zb = Z0 + rb * SZ;
    const realP big = (realP)((real_t)1e30f);
#ifdef VOLMR_BLOCK_POS
    /* samples between a block's first and last sit within 2e-6 of a voxel of the double lattice:
       the box grows by a margin so that its cells still hold every voxel they read */
    const real_t margin = (real_t)1e-3;
#else
    const real_t margin = (real_t)0;
#endif
#ifdef VOLMR_FP64
    const PACKED(long) liveR = PACKED(convert_long)(live); /* double selects take long masks */
#else
    const intP liveR = live;
#endif
    c[0] = clamp((int)floor((minLaneR(select(big, fmin(xa, xb), liveR)) - margin) * inv), 0, gx - 1);
    c[1] = clamp((int)floor((maxLaneR(select(-big, fmax(xa, xb), liveR)) + margin) * inv), 0, gx - 1);
    c[2] = clamp((int)floor((minLaneR(select(big, fmin(ya, yb), liveR)) - margin) * inv), 0, gy - 1);
    c[3] = clamp((int)floor((maxLaneR(select(-big, fmax(ya, yb), liveR)) + margin) * inv), 0, gy - 1);
    c[4] = clamp((int)floor((minLaneR(select(big, fmin(za, zb), liveR)) - margin) * inv), 0, gz - 1);
    c[5] = clamp((int)floor((maxLaneR(select(-big, fmax(za, zb), liveR)) + margin) * inv), 0, gz - 1);
}
#endif
#endif

__kernel void raycast(VOX_PARAM, const int nx, const int ny, const int nz,
                      __global const real_t* posBrick, __global const int* count,
#ifdef VOLMR_PER_RAY_STEP
                      __global const real_t* stepRay,
#else
                      const real_t stepUniformX, const real_t stepUniformY, const real_t stepUniformZ,
#endif
                      const int rays,
#if defined(VOLMR_TILED) || defined(VOLMR_PACKET)
                      const int raysWide,
#endif
#ifdef VOLMR_EDGE_WEIGHTS
                      __global const float2* edge,
#endif
#ifdef VOLMR_SKIP
                      __global const float* cellKey, const int gx, const int gy, const int gz,
#endif
#ifdef VOLMR_DVR
                      __global const float* tfValue, __global const float4* tfColor, const int tfCount,
                      const float opacityRatio, const float ertThreshold,
#ifdef VOLMR_PREINT
                      __global const float* preTable, const int preN, const float preLo, const float preScale,
#endif
                      __global float4* outRgba,
#elif defined(VOLMR_SUM)
                      const float sampleLength, const float sumScale,
                      __global float* outValue,
#elif defined(VOLMR_AVERAGE)
                      const float sumScale,
                      __global float* outValue,
#elif defined(VOLMR_ISO)
                      const float isoValue, const float spacingX, const float spacingY, const float spacingZ,
                      __global const int* hasPrevious,
                      __global float2* outHit,
#else
                      __global float* outValue,
#endif
                      __global int* taken)
{
#ifdef VOLMR_PACKET
    /* the packet's block of pixels: lanes row by row, from corner (bx, by); lanes outside the
       rectangle repeat its corner's ray with no samples */
    const int raysHigh = rays / raysWide;
    const int packet = get_global_id(0);
    const int tile = packet / PACKET_BLOCKS_PER_TILE, block = packet - tile * PACKET_BLOCKS_PER_TILE;
    const int tilesWide = (raysWide + PACKET_TILE - 1) / PACKET_TILE;
    const int bx = (tile % tilesWide) * PACKET_TILE + (block % (PACKET_TILE / PACKET_W)) * PACKET_W;
    const int by = (tile / tilesWide) * PACKET_TILE + (block / (PACKET_TILE / PACKET_W)) * PACKET_H;
    if (bx >= raysWide || by >= raysHigh) return;
    int ray[VOLMR_PACKET];
    for (int l = 0; l < VOLMR_PACKET; l++) {
        const int x = bx + l % PACKET_W, y = by + l / PACKET_W;
        ray[l] = x < raysWide && y < raysHigh ? y * raysWide + x : -1;
    }
    int ns[VOLMR_PACKET];
    real_t xs[VOLMR_PACKET], ys[VOLMR_PACKET], zs[VOLMR_PACKET];
#ifdef VOLMR_PER_RAY_STEP
    real_t sxs[VOLMR_PACKET], sys[VOLMR_PACKET], szs[VOLMR_PACKET];
    float lss[VOLMR_PACKET];
#endif
#ifdef VOLMR_EDGE_WEIGHTS
    float ewxs[VOLMR_PACKET], ewys[VOLMR_PACKET];
#endif
    for (int l = 0; l < VOLMR_PACKET; l++) {
        const int r = ray[l] >= 0 ? ray[l] : by * raysWide + bx;
        ns[l] = ray[l] >= 0 ? count[r] : 0;
        xs[l] = posBrick[3 * r];
        ys[l] = posBrick[3 * r + 1];
        zs[l] = posBrick[3 * r + 2];
#ifdef VOLMR_PER_RAY_STEP
        sxs[l] = stepRay[4 * r];
        sys[l] = stepRay[4 * r + 1];
        szs[l] = stepRay[4 * r + 2];
        lss[l] = (float)stepRay[4 * r + 3];
#endif
#ifdef VOLMR_EDGE_WEIGHTS
        const float2 e = edge[r];
        ewxs[l] = e.x;
        ewys[l] = e.y;
#endif
    }
    const intP N = vloadP(0, ns);
    const int nmax = maxLane(N);
    const realP X0 = vloadP(0, xs), Y0 = vloadP(0, ys), Z0 = vloadP(0, zs);
#ifdef VOLMR_PER_RAY_STEP
    const realP SX = vloadP(0, sxs), SY = vloadP(0, sys), SZ = vloadP(0, szs);
    const floatP lengthScale = vloadP(0, lss);
#else
    const realP SX = (realP)stepUniformX, SY = (realP)stepUniformY, SZ = (realP)stepUniformZ;
    const floatP lengthScale = (floatP)1.0f;
#endif
    POS_SETUP
#ifdef VOLMR_EDGE_WEIGHTS
    const floatP EWX = vloadP(0, ewxs), EWY = vloadP(0, ewys);
#define SAMPLE_WEIGHT_P(u) (1.0f + select((floatP)0.0f, EWX, (intP)(u) == (intP)0) + select((floatP)0.0f, EWY, (intP)(u) == N - 1))
#else
#define SAMPLE_WEIGHT_P(u) ((floatP)1.0f)
#endif
    intP done = (intP)0;     /* lanes stopped early (DVR: opaque or early termination) */
    intP stopAt = N;         /* where a stopped lane's ray ended */
#if defined(VOLMR_MIP) || defined(VOLMR_MINIP)
#ifdef VOLMR_MIP
    floatP m = (floatP)(-INFINITY);
#define EXTREME fmax
#else
    floatP m = (floatP)(INFINITY);
#define EXTREME fmin
#endif
#ifdef VOLMR_SKIP
    /* Skipping for a packet, exact. Pass 1: every SKIP_EVERY-th sample gives each lane a bound its
       result reaches (MIP: at least, MinIP: at most). Pass 2, block by block of SKIP_EVERY samples:
       the cells around the positions of the lanes still running (a box from each one's first and
       last position in the block) are looked up; a block whose cells cannot beat the
       weakest bound of the lanes still in it is leapt; else its samples are taken. The result is
       the extreme of pass 1's samples and the samples taken: the extreme of all. */
    for (int u = 0; u < nmax; u += SKIP_EVERY) {
        const intP eval = (intP)(u) < N;
        const floatP v = SAMPLE_AT(u);
        m = select(m, EXTREME(m, v), eval);
    }
    intP leaptLane = (intP)0;
    for (int u0 = 0; u0 < nmax; u0 += SKIP_EVERY) {
        const int u1 = min(u0 + SKIP_EVERY, nmax) - 1;
        const intP live = (intP)(u0) < N;
#ifdef VOLMR_MIP
        const float weakest = minLaneF(select((floatP)INFINITY, m, live));
#else
        const float weakest = maxLaneF(select((floatP)(-INFINITY), m, live));
#endif
        int c[6];
        blockCells(X0, Y0, Z0, SX, SY, SZ, live, u0, u1, gx, gy, gz, c);
#ifdef VOLMR_MIP
#define BLOCK_KEY_LEAPS(key) MIP_SKIPPABLE_BY(key, weakest)
#else
#define BLOCK_KEY_LEAPS(key) MINIP_SKIPPABLE_BY(key, weakest)
#endif
        bool leap;
        BLOCK_LEAPS(leap, c, BLOCK_KEY_LEAPS)
#undef BLOCK_KEY_LEAPS
        if (leap) {
            /* samples of this block the lanes would have taken, less pass 1's one */
            const intP inBlock = max(min(N, (intP)(u1 + 1)) - (intP)(u0), (intP)0);
            leaptLane += max(inBlock - 1, (intP)0);
            continue;
        }
        for (int u = u0; u <= u1; u++) {
            if (u % SKIP_EVERY == 0) continue; /* taken in pass 1 */
            const intP eval = (intP)(u) < N;
            const floatP v = SAMPLE_AT(u);
            m = select(m, EXTREME(m, v), eval);
        }
    }
    stopAt = N - leaptLane; /* taken: the samples evaluated */
#else
    for (int u = 0; u < nmax; u++) {
        const intP eval = (intP)(u) < N;
        const floatP v = SAMPLE_AT(u);
        m = select(m, EXTREME(m, v), eval);
    }
#endif
    float ms[VOLMR_PACKET];
    vstoreP(m, 0, ms);
#elif defined(VOLMR_AVERAGE) || defined(VOLMR_SUM)
    floatP sum = (floatP)0.0f, carry = (floatP)0.0f, weights = (floatP)0.0f;
    for (int u = 0; u < nmax; u++) {
        const intP eval = (intP)(u) < N;
        const floatP w = SAMPLE_WEIGHT_P(u);
        weights = select(weights, weights + w, eval);
        const floatP y = SAMPLE_AT(u) * sumScale * w - carry;
        const floatP t = sum + y;
        carry = select(carry, select((floatP)0.0f, (t - sum) - y, isfinite(t)), eval);
        sum = select(sum, t, eval);
    }
#ifdef VOLMR_SUM
    sum = sum * (sampleLength * lengthScale);
#endif
    float sums[VOLMR_PACKET], ws[VOLMR_PACKET];
    vstoreP(sum, 0, sums);
    vstoreP(weights, 0, ws);
#else
    /* DVR as in the scalar kernel below, lane by lane */
    floatP colR = (floatP)0.0f, colG = (floatP)0.0f, colB = (floatP)0.0f;
    floatP carR = (floatP)0.0f, carG = (floatP)0.0f, carB = (floatP)0.0f;
    floatP tau = (floatP)0.0f, tauCarry = (floatP)0.0f, trans = (floatP)1.0f, alpha = (floatP)0.0f;
    const floatP ratio = opacityRatio * lengthScale;
    const float transStop = 1.0f - ertThreshold;
    /* whether some segment's inverse span passes float's range (transferP then divides there):
       once per work-item, not a lane test per sample */
    bool tfDivides = false;
    for (int k = 0; k + 1 < tfCount; k++) tfDivides |= isinf(tfValue[tfCount + k]);
    /* sum += x with compensation (Kahan), in the lanes of M_ */
#define KAHAN_ADD_P(sum, carry, x, M_)                     \
    {                                                      \
        const floatP y_ = (x) - (carry);                   \
        const floatP t_ = (sum) + y_;                      \
        carry = select(carry, (t_ - (sum)) - y_, (M_));    \
        sum = select(sum, t_, (M_));                       \
    }
#ifdef VOLMR_PREINT
    /* one segment per lane of mask: front values A, back values B, LEN steps long; STOP_AT: where a
       lane that stops here ends */
#define PRE_SEGMENT_P(A, B, LEN, MASK, STOP_AT)                                                       \
    {                                                                                                 \
        floatP kr, kg, kb, tb;                                                                        \
        preLookupP(preTable, preN, preLo, preScale, (A), (B), &kr, &kg, &kb, &tb);                    \
        const intP part = (MASK) & (tb > 0.0f) & ((LEN) > 0.0f);                                      \
        const floatP dtau = ratio * (LEN) * tb;                                                       \
        const floatP w = trans * -expm1(-dtau) / select((floatP)1.0f, tb, part);                      \
        KAHAN_ADD_P(colR, carR, w * kr, part)                                                         \
        KAHAN_ADD_P(colG, carG, w * kg, part)                                                         \
        KAHAN_ADD_P(colB, carB, w * kb, part)                                                         \
        KAHAN_ADD_P(tau, tauCarry, dtau, part)                                                        \
        trans = select(trans, exp(-tau), part);                                                       \
        const intP stop = part & (trans <= transStop);                                                \
        stopAt = select(stopAt, (STOP_AT), stop);                                                     \
        done |= stop;                                                                                 \
    }
    /* the sample one step before the brick (through the ghosts), for lanes whose ray has one */
    floatP prev = SAMPLE_AT(-1);
    floatP lastV = (floatP)0.0f;
    for (int u = 0; u < nmax; u++) {
        const intP eval = ((intP)(u) < N) & ~done;
        if (!any(eval)) break;
        const floatP v = SAMPLE_AT(u);
        /* the entry segment before a ray's first sample, else the one from the sample before */
        const intP entry = (intP)(u == 0 ? -1 : 0) & (EWX >= 0.0f);
        PRE_SEGMENT_P(select(prev, v, entry), v, select((floatP)1.0f, EWX, entry), eval, (intP)(u + 1))
        lastV = select(lastV, v, (intP)(u) == N - 1);
        prev = v;
    }
    /* the exit segment after a ray's last sample */
    const intP exitLanes = ~done & (EWY >= 0.0f) & (N > 0);
    if (any(exitLanes)) PRE_SEGMENT_P(lastV, lastV, EWY, exitLanes, N)
#else
    /* Per block of ERT_EVERY samples (the blocks of the skip test and of the positions): the
       samples' colour weights and optical depths are summed plainly into the block's partial sums,
       which are added to the totals with compensation at the block's end, where the transmittance
       is exp(-tau) again; in between it steps as T (1 - frac), a few roundings that never
       accumulate past a block. Within PacketKernelTest's 2e-6 of the scalar kernel's compensated
       sums and exp per sample, at an eighth of the exp calls and of the compensation. (With double
       positions, samples one unit distance thick in every lane multiply their 1 - a instead, below.) */
    floatP blkR = (floatP)0.0f, blkG = (floatP)0.0f, blkB = (floatP)0.0f, blkTau = (floatP)0.0f;
#ifdef VOLMR_FP64
    /* samples one unit distance thick (in every lane) add their optical depth -log1p(-a) as the
       product of their (1 - a) in double, whose log is taken once at the block's end: no float log1p
       per sample, and a block's depth closer to exact than the sum of rounded log1p terms */
    PACKED(double) blkKeep = (PACKED(double))1.0;
#endif
    /* lanes with samples in their block's partial sums: only they add them, once, so a lane's
       result does not depend on how long the other lanes of its packet run */
    intP pending = (intP)0;
#ifdef VOLMR_FP64
#define BLOCK_TAU PACKED(convert_float)(PACKED(convert_double)(blkTau) - log(blkKeep))
#define BLOCK_KEEP_RESET blkKeep = (PACKED(double))1.0;
#else
#define BLOCK_TAU blkTau
#define BLOCK_KEEP_RESET
#endif
#define DVR_BLOCK_END                                                                  \
    if (any(pending)) {                                                                \
        KAHAN_ADD_P(colR, carR, blkR, pending)                                         \
        KAHAN_ADD_P(colG, carG, blkG, pending)                                         \
        KAHAN_ADD_P(colB, carB, blkB, pending)                                         \
        const floatP blockTau_ = BLOCK_TAU;                                            \
        KAHAN_ADD_P(tau, tauCarry, blockTau_, pending)                                 \
        trans = select(trans, exp(-tau), pending);                                     \
        blkR = blkG = blkB = blkTau = (floatP)0.0f;                                    \
        BLOCK_KEEP_RESET                                                               \
        pending = (intP)0;                                                             \
    }
#ifdef VOLMR_SKIP
    /* blocks of SKIP_EVERY samples whose cells around the running lanes are all transparent add
       nothing: leapt, the same bits */
    intP leaptLane = (intP)0;
#endif
    for (int u = 0; u < nmax; u++) {
        const intP eval = ((intP)(u) < N) & ~done;
        /* lanes end at block ends (early termination is tested there) or, rarely, where a sample is
           opaque: the packet stops at the first block whose lanes have all ended, one lane test per
           block (a lane that has ended adds nothing: every update below is masked by eval) */
        if ((u & (ERT_EVERY - 1)) == 0 && !any(eval)) break;
#ifdef VOLMR_SKIP
        if (u % SKIP_EVERY == 0) {
            const int u1 = min(u + SKIP_EVERY, nmax) - 1;
            int c[6];
            blockCells(X0, Y0, Z0, SX, SY, SZ, eval, u, u1, gx, gy, gz, c);
            bool leap;
            BLOCK_LEAPS(leap, c, DVR_SKIPPABLE)
            if (leap) {
                leaptLane += select((intP)0, max(min(N, (intP)(u1 + 1)) - (intP)(u), (intP)0), eval);
                u = u1;
                continue;
            }
        }
#endif
        floatP cr, cg, cb, ca;
        transferP(tfValue, tfColor, tfCount, tfDivides, SAMPLE_AT(u),
                  &cr, &cg, &cb, &ca);
        const floatP a = clamp(ca, 0.0f, 1.0f);
        /* opaque: the sample takes all the light that is left */
        const intP opaque = eval & (a >= 1.0f);
        const intP part = eval & (a > 0.0f) & (a < 1.0f);
        const floatP thick = ratio * SAMPLE_WEIGHT_P(u);
        /* samples one unit distance thick keep their opacity (as in the scalar kernel); expm1 only
           where a lane needs it */
        const intP unit = thick == 1.0f;
        floatP frac;
#ifdef VOLMR_FP64
        if (all(unit)) {
            blkKeep = select(blkKeep, blkKeep * (1.0 - PACKED(convert_double)(a)), PACKED(convert_long)(part));
            frac = select(a, (floatP)1.0f, opaque);
        } else
#endif
        {
            const floatP dtau = -thick * log1p(-a);
            frac = select(all(unit) ? a : select(-expm1(-dtau), a, unit), (floatP)1.0f, opaque);
            blkTau = select(blkTau, blkTau + dtau, part);
        }
        const floatP w = trans * frac;
        const intP lit = part | opaque;
        pending |= lit;
        blkR = select(blkR, blkR + w * cr, lit);
        blkG = select(blkG, blkG + w * cg, lit);
        blkB = select(blkB, blkB + w * cb, lit);
        /* within the block, T (1 - frac); exp(-tau) again at its end */
        trans = select(trans, trans - w, part);
        alpha = select(alpha, (floatP)1.0f, opaque);
        stopAt = select(stopAt, (intP)(u + 1), opaque);
        done |= opaque;
        if ((u & (ERT_EVERY - 1)) == ERT_EVERY - 1) {
            DVR_BLOCK_END
            /* early termination at the block's end, as the scalar kernel */
            const intP stop = eval & ~opaque & (trans <= transStop);
            stopAt = select(stopAt, (intP)(u + 1), stop);
            done |= stop;
        }
    }
    DVR_BLOCK_END
#ifdef VOLMR_SKIP
    stopAt -= leaptLane; /* taken: the samples evaluated */
#endif
#endif
    alpha = select(alpha, -expm1(-tau), alpha < 1.0f);
    float rs[VOLMR_PACKET], gs[VOLMR_PACKET], bs[VOLMR_PACKET], as[VOLMR_PACKET];
    vstoreP(colR, 0, rs);
    vstoreP(colG, 0, gs);
    vstoreP(colB, 0, bs);
    vstoreP(alpha, 0, as);
#endif
    int takens[VOLMR_PACKET];
    vstoreP(stopAt, 0, takens);
    for (int l = 0; l < VOLMR_PACKET; l++) {
        const int r = ray[l];
        if (r < 0) continue;
#if defined(VOLMR_MIP) || defined(VOLMR_MINIP)
        outValue[r] = ms[l];
#elif defined(VOLMR_SUM)
        outValue[r] = sums[l];
#elif defined(VOLMR_AVERAGE)
        outValue[2 * r] = sums[l];
        outValue[2 * r + 1] = ws[l];
#else
        outRgba[r] = (float4)(rs[l], gs[l], bs[l], as[l]);
#endif
        taken[r] = takens[l];
    }
#else
#ifdef VOLMR_TILED
    /* 2D work-groups over square screen tiles of the brick's footprint (raysWide pixels wide): the
       rays of a group sample neighbouring voxels, which keeps a group's voxels in cache */
    const int rx = get_global_id(0);
    const int ry = get_global_id(1);
    if (rx >= raysWide || ry >= rays / raysWide) return;
    const int i = ry * raysWide + rx;
#else
    const int i = get_global_id(0);
    if (i >= rays) return;
#endif
    const int n = count[i];
    const real_t x0 = posBrick[3 * i];
    const real_t y0 = posBrick[3 * i + 1];
    const real_t z0 = posBrick[3 * i + 2];
#ifdef VOLMR_PER_RAY_STEP
    const real_t stepX = stepRay[4 * i];
    const real_t stepY = stepRay[4 * i + 1];
    const real_t stepZ = stepRay[4 * i + 2];
    const float lengthScale = (float)stepRay[4 * i + 3];
#else
    const real_t stepX = stepUniformX;
    const real_t stepY = stepUniformY;
    const real_t stepZ = stepUniformZ;
    const float lengthScale = 1.0f;
#endif
#ifdef VOLMR_EDGE_WEIGHTS
    const float2 ew = edge[i];
    /* weight of sample s: 1 inside the chord, 1 + ew.x for the first, 1 + ew.y for the last */
#define SAMPLE_WEIGHT(s) (1.0f + ((s) == 0 ? ew.x : 0.0f) + ((s) == n - 1 ? ew.y : 0.0f))
#else
#define SAMPLE_WEIGHT(s) 1.0f
#endif
    int s = 0;
#ifdef VOLMR_SKIP
    int cellEnd = 0;
    int leapt = 0; /* samples leapt over: taken counts only the samples evaluated */
#endif
#ifdef VOLMR_MIP
    float m = -INFINITY;
    for (; s < n; s++) {
        real_t rs = (real_t)s;
        real_t px = x0 + rs * stepX, py = y0 + rs * stepY, pz = z0 + rs * stepZ;
        CELL_LEAP(MIP_SKIPPABLE)
        float v = sampleBrick(vox, nx, ny, nz, px, py, pz);
        m = fmax(m, v);
    }
    outValue[i] = m;
#elif defined(VOLMR_MINIP)
    float m = INFINITY;
    for (; s < n; s++) {
        real_t rs = (real_t)s;
        real_t px = x0 + rs * stepX, py = y0 + rs * stepY, pz = z0 + rs * stepZ;
        CELL_LEAP(MINIP_SKIPPABLE)
        m = fmin(m, sampleBrick(vox, nx, ny, nz, px, py, pz));
    }
    outValue[i] = m;
#elif defined(VOLMR_AVERAGE) || defined(VOLMR_SUM)
    /* compensated (Kahan) summation: float sums of thousands of samples stay near double accuracy */
    float sum = 0.0f;
    float carry = 0.0f;
    float weights = 0.0f;
    for (; s < n; s++) {
        real_t rs = (real_t)s;
        const float w = SAMPLE_WEIGHT(s);
        weights += w;
        /* sumScale (a power of two, 1 unless values near FLT_MAX could overflow the sum) keeps sums finite */
        float y = sampleBrick(vox, nx, ny, nz, x0 + rs * stepX, y0 + rs * stepY, z0 + rs * stepZ) * sumScale * w - carry;
        float t = sum + y;
        /* once the sum overflows (|values| near FLT_MAX) keep it infinite: (Inf - sum) - y would
           make the carry, and from then on the sum, NaN */
        carry = isfinite(t) ? (t - sum) - y : 0.0f;
        sum = t;
    }
#ifdef VOLMR_SUM
    outValue[i] = sum * (sampleLength * lengthScale);
#else
    outValue[2 * i] = sum;
    outValue[2 * i + 1] = weights;
#endif
#elif defined(VOLMR_ISO)
    /* First upward crossing of isoValue between consecutive lattice samples; the sample before the
       brick's first one (in the neighbouring brick, read through the ghost voxels) counts when the
       ray had one inside the volume. Result: fractional sample index of the hit and its shading. */
    float2 hit = (float2)(INFINITY, 0.0f);
    int havePrev = hasPrevious[i];
    float prev = havePrev ? sampleBrick(vox, nx, ny, nz, x0 - stepX, y0 - stepY, z0 - stepZ) : 0.0f;
    for (; s < n; s++) {
        real_t rs = (real_t)s;
        real_t px = x0 + rs * stepX, py = y0 + rs * stepY, pz = z0 + rs * stepZ;
        float v = sampleBrick(vox, nx, ny, nz, px, py, pz);
        if (v >= isoValue && (!havePrev || prev < isoValue)) {
            /* v - prev passes FLT_MAX only for neighbours near +-FLT_MAX: then the halves' fraction */
            const float span = v - prev;
            float idx = havePrev ? (float)(s - 1) + (isfinite(span) ? (isoValue - prev) / span
                : (0.5f * isoValue - 0.5f * prev) / (0.5f * v - 0.5f * prev)) : (float)s;
            /* central differences of the interpolated field, one voxel each way, in world units */
            const float ax = sampleBrick(vox, nx, ny, nz, px + 1, py, pz), bx = sampleBrick(vox, nx, ny, nz, px - 1, py, pz);
            const float ay = sampleBrick(vox, nx, ny, nz, px, py + 1, pz), by = sampleBrick(vox, nx, ny, nz, px, py - 1, pz);
            const float az = sampleBrick(vox, nx, ny, nz, px, py, pz + 1), bz = sampleBrick(vox, nx, ny, nz, px, py, pz - 1);
            float gx = (ax - bx) / (2.0f * spacingX);
            float gy = (ay - by) / (2.0f * spacingY);
            float gz = (az - bz) / (2.0f * spacingZ);
            float3 dirW = (float3)((float)stepX * spacingX, (float)stepY * spacingY, (float)stepZ * spacingZ);
            float q = gx * gx + gy * gy + gz * gz;
            if (!(q >= 0x1p-100f && q <= FLT_MAX)) {
                /* the squares overflow (gradients past about 1.8e19 a voxel), underflow (tiny ones) or a
                   difference overflows (values near +-FLT_MAX): only the direction matters, so take the
                   differences (halved if one overflows), divide by the largest, then by the spacing, and
                   by the largest again */
                float dx = ax - bx, dy = ay - by, dz = az - bz;
                if (!(isfinite(dx) && isfinite(dy) && isfinite(dz))) {
                    dx = 0.5f * ax - 0.5f * bx;
                    dy = 0.5f * ay - 0.5f * by;
                    dz = 0.5f * az - 0.5f * bz;
                }
                float mg = fmax(fabs(dx), fmax(fabs(dy), fabs(dz)));
                gx = gy = gz = 0.0f;
                if (mg > 0.0f) {
                    gx = dx / mg / spacingX;
                    gy = dy / mg / spacingY;
                    gz = dz / mg / spacingZ;
                    mg = fmax(fabs(gx), fmax(fabs(gy), fabs(gz)));
                    gx /= mg;
                    gy /= mg;
                    gz /= mg;
                }
                q = gx * gx + gy * gy + gz * gz;
            }
            float g = sqrt(q);
            float c = 1.0f;
            if (g > 0.0f) {
                c = fabs(gx * dirW.x + gy * dirW.y + gz * dirW.z) / (g * length(dirW));
                c = fmin(c, 1.0f);
            }
            hit = (float2)(idx, ISO_AMBIENT + ISO_DIFFUSE * c + ISO_SPECULAR * pow(c, ISO_SHININESS));
            s++;
            break;
        }
        prev = v;
        havePrev = 1;
    }
    outHit[i] = hit;
#else
    /* Front to back over the optical depth tau = sum of -ratio * log1p(-a) (compensated sum), not
       over a float opacity: acc.w += (1 - acc.w) * a stalls once the increment falls below half an
       ulp of acc.w (at 20000 samples of a = 7e-4 it stopped 4e-5 short of the true opacity), and a
       product of per-sample transmittances near 1 accumulates their rounding. Transmittance is
       exp(-tau), each sample's weight T * (1 - (1 - a)^ratio) = T * -expm1(-dtau), colour summed with
       compensation, opacity -expm1(-tau): accurate from 1e-7 to 1 at any step. */
    float3 col = (float3)(0.0f);
    float3 colCarry = (float3)(0.0f);
    float tau = 0.0f;
    float tauCarry = 0.0f;
    float trans = 1.0f;
    float alpha = 0.0f;
    const float ratio = opacityRatio * lengthScale;
    const float transStop = 1.0f - ertThreshold;
#ifdef VOLMR_PREINT
    /* segments as in the packet kernel: entry (ew.x >= 0) or from the sample before, exit (ew.y >= 0) */
    bool stopped = false;
#define PRE_SEGMENT(A, B, LEN)                                                                        \
    {                                                                                                 \
        const float4 k = preLookup(preTable, preN, preLo, preScale, (A), (B));                        \
        if (k.w > 0.0f && (LEN) > 0.0f) {                                                             \
            const float dtau = ratio * (LEN) * k.w;                                                   \
            const float w = trans * -expm1(-dtau) / k.w;                                              \
            float3 y = w * k.xyz - colCarry;                                                          \
            float3 t3 = col + y;                                                                      \
            colCarry = (t3 - col) - y;                                                                \
            col = t3;                                                                                 \
            float yt = dtau - tauCarry;                                                               \
            float tt = tau + yt;                                                                      \
            tauCarry = (tt - tau) - yt;                                                               \
            tau = tt;                                                                                 \
            trans = exp(-tau);                                                                        \
            stopped = trans <= transStop;                                                             \
        }                                                                                             \
    }
    float prev = sampleBrick(vox, nx, ny, nz, x0 - stepX, y0 - stepY, z0 - stepZ);
    for (; s < n; s++) {
        real_t rs = (real_t)s;
        float v = sampleBrick(vox, nx, ny, nz, x0 + rs * stepX, y0 + rs * stepY, z0 + rs * stepZ);
        const bool entry = s == 0 && ew.x >= 0.0f;
        PRE_SEGMENT(entry ? v : prev, v, entry ? ew.x : 1.0f)
        if (stopped) { s++; break; }
        if (s == n - 1 && ew.y >= 0.0f) {
            PRE_SEGMENT(v, v, ew.y)
        }
        prev = v;
    }
#else
    int end = n;
    for (; s < end; s++) {
        real_t rs = (real_t)s;
        real_t px = x0 + rs * stepX, py = y0 + rs * stepY, pz = z0 + rs * stepZ;
        CELL_LEAP(DVR_SKIPPABLE)
        float v = sampleBrick(vox, nx, ny, nz, px, py, pz);
        float4 c = transfer(tfValue, tfColor, tfCount, v);
        float a = clamp(c.w, 0.0f, 1.0f);
        if (a >= 1.0f) {
            /* opaque: this sample takes all the light that is left */
            float3 y = trans * c.xyz - colCarry;
            col += y;
            alpha = 1.0f;
            s++;
            break;
        }
        if (a <= 0.0f) continue;
        const float thick = ratio * SAMPLE_WEIGHT(s);
        float dtau = -thick * log1p(-a);
        /* a sample exactly one unit distance thick keeps its opacity: 1 - (1 - a)^1 = a, exactly */
        float w = trans * (thick == 1.0f ? a : -expm1(-dtau));
        float3 y = w * c.xyz - colCarry;
        float3 t3 = col + y;
        colCarry = (t3 - col) - y;
        col = t3;
        float yt = dtau - tauCarry;
        float tt = tau + yt;
        tauCarry = (tt - tau) - yt;
        tau = tt;
        trans = exp(-tau);
        /* early termination: the ray ends with the block of ERT_EVERY samples in which it turned
           opaque enough, as in the packet kernels */
        if (trans <= transStop) end = min(end, (s | (ERT_EVERY - 1)) + 1);
    }
#endif
    if (alpha < 1.0f) alpha = -expm1(-tau);
    outRgba[i] = (float4)(col, alpha);
#endif
#ifdef VOLMR_SKIP
    taken[i] = s - leapt;
#else
    taken[i] = s;
#endif
#endif
}

#if defined(VOLMR_LIMIT) && defined(VOLMR_PACKET) && defined(VOLMR_MIP)
/* This machine's limit for a trilinear sample (org.volmr.cl.SampleLimit): each work-item steps one
   packet of parallel rays straight through the brick, sampling with raycast's own sampleP and
   keeping the largest value, and nothing else: no ray set-up, cell tests, end weights or early
   stops. Ray r starts on a grid over the brick's low-y face, column r % across, row r / across. */
__kernel void sampleLimit(VOX_PARAM, const int nx, const int ny, const int nz, const int across,
                          const real_t sx, const real_t sy, const real_t sz, const int steps, __global float* out)
{
    const int g = get_global_id(0);
    int cols[VOLMR_PACKET], rows[VOLMR_PACKET];
    for (int l = 0; l < VOLMR_PACKET; l++) {
        cols[l] = (g * VOLMR_PACKET + l) % across;
        rows[l] = (g * VOLMR_PACKET + l) / across;
    }
    const real_t spread = (real_t)(nx - 3) / (real_t)across;
#ifdef VOLMR_FP64
#define convert_realP PACKED(convert_double)
#else
#define convert_realP PACKED(convert_float)
#endif
    const realP X0 = (real_t)1 + convert_realP(vloadP(0, cols)) * spread;
    const realP Z0 = (real_t)1 + convert_realP(vloadP(0, rows)) * spread;
    const realP Y0 = (realP)((real_t)1);
    const realP SX = (realP)sx, SY = (realP)sy, SZ = (realP)sz;
    POS_SETUP
    floatP m = (floatP)(-INFINITY);
    for (int u = 0; u < steps; u++) {
        m = fmax(m, SAMPLE_AT(u));
    }
    float ms[VOLMR_PACKET];
    vstoreP(m, 0, ms);
    float best = ms[0];
    for (int l = 1; l < VOLMR_PACKET; l++) best = fmax(best, ms[l]);
    out[g] = best;
}
#endif
