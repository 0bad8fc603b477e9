/*
 * raycast.cl, piece 6 (VOLMR_PACKET): the packet kernels' W-lane building blocks: the packet's
 * vector types and gathers (8- and 16-bit voxels gathered as the words that hold them), sampling
 * (sampleP; trilinear packets that integrate step in float from double block positions), DVR's
 * transfer function and pre-integration lookup per lane, shading and gradient opacity per lane
 * (gradientP, gradientOpacityP, shadeP: shading.cl's rule), and the block leaps of skipping
 * (blockCells, BLOCK_LEAPS). Each lane computes what the one-ray pieces compute for its ray.
 */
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
   (org.volmr.cl.RaycastProgram.packetOptions), which launches as many work-items
   (org.volmr.cl.RaycastLaunch.packetCount): tiles over the rectangle times blocks per tile */
#if !defined(VOLMR_PACKET_W) || !defined(VOLMR_PACKET_TILE)
#error "VOLMR_PACKET needs VOLMR_PACKET_W and VOLMR_PACKET_TILE (org.volmr.cl.RaycastProgram.packetOptions)"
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

/* VOLMR_PREFETCH (CPU devices, where the host's calibration found it faster: org.volmr.cl.DeviceTuning):
   each sample first asks the cache for the voxels PREFETCH_AHEAD samples further along the packet's
   first and last rays, so that the lines its gathers will read are on their way from the outer caches
   while this sample's gathers wait for theirs (a brick of 128^3 float voxels is 8 MiB: most lines
   come from L3). A prefetch never faults and changes no value: the same bits with or without. The
   address goes through an integer because the builtin takes a pointer of the private space, which
   on a CPU device is the same memory. */
#ifdef VOLMR_PREFETCH
#define PREFETCH_AHEAD 8
#if VOLMR_PACKET == 16
#define LAST_LANE(v) ((v).sf)
#else
#define LAST_LANE(v) ((v).s7)
#endif
#define PREFETCH_VOXEL(i) __builtin_prefetch((const void*)(ulong)(vox + (i)), 0, 3)
/* the voxel index (x, y, z truncated towards zero) a lane's position is near; any index is safe */
#define PREFETCH_AT(x, y, z) PREFETCH_VOXEL((int)(x) + nx * ((int)(y) + ny * (int)(z)))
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
#ifdef VOLMR_PREFETCH
    {
        const float ka = k + (float)PREFETCH_AHEAD;
        PREFETCH_AT(b->ix.s0 + (b->fx.s0 + ka * SXf.s0), b->iy.s0 + (b->fy.s0 + ka * SYf.s0),
                    b->iz.s0 + (b->fz.s0 + ka * SZf.s0));
        PREFETCH_AT(LAST_LANE(b->ix) + (LAST_LANE(b->fx) + ka * LAST_LANE(SXf)),
                    LAST_LANE(b->iy) + (LAST_LANE(b->fy) + ka * LAST_LANE(SYf)),
                    LAST_LANE(b->iz) + (LAST_LANE(b->fz) + ka * LAST_LANE(SZf)));
    }
#endif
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
#if defined(VOLMR_SHADE) || defined(VOLMR_GRADIENT_OPACITY)
/* sampleAtP at sample u moved by whole voxels (dx, dy, dz): the block's integer voxel moved, the
   fraction the same, so the position is the sample's plus the offset, exactly (the gradient's) */
static floatP sampleNearP(VOX_PARAM, const int nx, const int ny, const int nz, BlockPos* b, const realP X0,
                          const realP Y0, const realP Z0, const realP SX, const realP SY, const realP SZ,
                          const floatP SXf, const floatP SYf, const floatP SZf, const int u, const int dx, const int dy,
                          const int dz)
{
    if (u < b->u0 || u >= b->u0 + POS_BLOCK) blockPosAt(b, X0, Y0, Z0, SX, SY, SZ, u);
    const float k = (float)(u - b->u0);
    intP x0, y0, z0;
    floatP fx, fy, fz;
    SPLIT_AXIS(b->ix + dx, b->fx + k * SXf, nx, x0, fx)
    SPLIT_AXIS(b->iy + dy, b->fy + k * SYf, ny, y0, fy)
    SPLIT_AXIS(b->iz + dz, b->fz + k * SZf, nz, z0, fz)
    return trilerpP(vox, nx, ny, nz, x0, y0, z0, fx, fy, fz);
}
#define SAMPLE_NEAR(u, dx, dy, dz) sampleNearP(vox, nx, ny, nz, &bpos, X0, Y0, Z0, SX, SY, SZ, SXf, SYf, SZf, (u), \
                                               (dx), (dy), (dz))
#endif
#else
#define POS_SETUP
#ifdef VOLMR_PREFETCH
/* sampleP at sample u, after the prefetch of sample u + PREFETCH_AHEAD's voxels on the first and last rays */
static floatP sampleAheadP(VOX_PARAM, const int nx, const int ny, const int nz, const realP X0, const realP Y0,
                           const realP Z0, const realP SX, const realP SY, const realP SZ, const int u)
{
    const real_t ua = (real_t)(u + PREFETCH_AHEAD);
    PREFETCH_AT(X0.s0 + ua * SX.s0, Y0.s0 + ua * SY.s0, Z0.s0 + ua * SZ.s0);
    PREFETCH_AT(LAST_LANE(X0) + ua * LAST_LANE(SX), LAST_LANE(Y0) + ua * LAST_LANE(SY),
                LAST_LANE(Z0) + ua * LAST_LANE(SZ));
    const realP ru = (realP)((real_t)(u));
    return sampleP(vox, nx, ny, nz, X0 + ru * SX, Y0 + ru * SY, Z0 + ru * SZ);
}
#define SAMPLE_AT(u) sampleAheadP(vox, nx, ny, nz, X0, Y0, Z0, SX, SY, SZ, (u))
#else
#define SAMPLE_AT(u) sampleP(vox, nx, ny, nz, X0 + (realP)((real_t)(u)) * SX, Y0 + (realP)((real_t)(u)) * SY, \
                             Z0 + (realP)((real_t)(u)) * SZ)
#endif
/* SAMPLE_AT moved by whole voxels, as the one-ray kernel's gradient moves its position */
#define SAMPLE_NEAR(u, dx, dy, dz) sampleP(vox, nx, ny, nz, X0 + (realP)((real_t)(u)) * SX + (real_t)(dx), \
                                           Y0 + (realP)((real_t)(u)) * SY + (real_t)(dy), \
                                           Z0 + (realP)((real_t)(u)) * SZ + (real_t)(dz))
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
    const floatP va = (a - lo) * scale, vb = (b - lo) * scale;
    const floatP ua = clamp(va, 0.0f, (float)(n - 1));
    const floatP ub = clamp(vb, 0.0f, (float)(n - 1));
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
#ifdef VOLMR_CUBIC
    /* beyond the table's ends: as preLookup */
    const floatP u0 = fmin(va, vb), u1 = fmax(va, vb), top = (floatP)(float)(n - 1);
    const floatP below = fmin(u1, 0.0f) - fmin(u0, 0.0f), above = fmax(u1, top) - fmax(u0, top);
    const intP out = below + above > 0.0f;
    if (any(out)) {
        const floatP d = select((floatP)1.0f, u1 - u0, out), inside = d - below - above;
        const int last = 4 * (n - 1 + n * (n - 1));
        *kr = select(*kr, (*kr * inside + below * t[0] + above * t[last]) / d, out);
        *kg = select(*kg, (*kg * inside + below * t[1] + above * t[last + 1]) / d, out);
        *kb = select(*kb, (*kb * inside + below * t[2] + above * t[last + 2]) / d, out);
        *tb = select(*tb, (*tb * inside + below * t[3] + above * t[last + 3]) / d, out);
    }
#endif
}
#endif
#endif

#ifdef VOLMR_SKIP
/* the smallest or largest lane of a packet, by halves */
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
LANE_REDUCTION(minLaneF, float, float8, float4, float2, floatP, fmin)
LANE_REDUCTION(maxLaneF, float, float8, float4, float2, floatP, fmax)
LANE_REDUCTION(minLaneI, int, int8, int4, int2, intP, min)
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
/* MIP and MinIP without VOLMR_SKIP_ONE_PASS (the fixed choice skips in one pass; the bound pass is the
   device's calibrated alternative, org.volmr.cl.DeviceTuning) take every SKIP_EVERY-th sample first, for a
   bound; the leap test is per block of
   SKIP_BLOCK samples (a divisor of SKIP_EVERY and of ERT_EVERY): the box around a shorter stretch
   of the lanes' rays holds fewer cells, so fewer blocks touch one that is not empty */
#define SKIP_EVERY 8
#ifdef VOLMR_SKIP_BLOCK
/* the device's calibrated block (org.volmr.cl.DeviceTuning): 4 or 8, the same bits */
#define SKIP_BLOCK VOLMR_SKIP_BLOCK
#else
#define SKIP_BLOCK 4
#endif
#if SKIP_EVERY % SKIP_BLOCK != 0 || ERT_EVERY % SKIP_BLOCK != 0
#error "SKIP_BLOCK must divide SKIP_EVERY and ERT_EVERY"
#endif
/* The cells (cx0, cx1, cy0, cy1, cz0, cz1 in c) around the positions of the live lanes over samples
   u0 .. u1: a box from each live lane's first and last position in the block (the lattice is straight,
   so a lane's positions in between lie in that box; the cells' one-voxel apron covers trilinear
   neighbours) */
/* float positions against the kernel's: the margin of a voxel by which the cell tests' boxes grow
   and the distances' cubes shrink */
#define DIST_MARGIN 1e-3f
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
static void blockCells(const floatP X0, const floatP Y0, const floatP Z0, const floatP SX, const floatP SY, const floatP SZ,
                       const intP live, const int u0, const int u1, const int gx, const int gy, const int gz, int* c)
{
    /* in float (DIST_SETUP's positions), the box grown by DIST_MARGIN of a voxel: far more than
       the float positions' distance from the kernel's double or block-stepped ones (under 1e-4 of
       a voxel), so the box's cells still hold every voxel the samples read */
    const float inv = 1.0f / (float)VOLMR_CELL;
    const floatP ra = (floatP)((float)u0), rb = (floatP)((float)u1);
    const floatP xa = X0 + ra * SX, xb = X0 + rb * SX;
    const floatP ya = Y0 + ra * SY, yb = Y0 + rb * SY;
    const floatP za = Z0 + ra * SZ, zb = Z0 + rb * SZ;
    const floatP big = (floatP)1e30f;
    c[0] = clamp((int)floor((minLaneF(select(big, fmin(xa, xb), live)) - DIST_MARGIN) * inv), 0, gx - 1);
    c[1] = clamp((int)floor((maxLaneF(select(-big, fmax(xa, xb), live)) + DIST_MARGIN) * inv), 0, gx - 1);
    c[2] = clamp((int)floor((minLaneF(select(big, fmin(ya, yb), live)) - DIST_MARGIN) * inv), 0, gy - 1);
    c[3] = clamp((int)floor((maxLaneF(select(-big, fmax(ya, yb), live)) + DIST_MARGIN) * inv), 0, gy - 1);
    c[4] = clamp((int)floor((minLaneF(select(big, fmin(za, zb), live)) - DIST_MARGIN) * inv), 0, gz - 1);
    c[5] = clamp((int)floor((maxLaneF(select(-big, fmax(za, zb), live)) + DIST_MARGIN) * inv), 0, gz - 1);
}

/* Leaps by the cells' distances (org.volmr.volume.CellDistances, after the n keys in cellKey; then
   the level a MIP or MinIP packet's bound must reach for them to hold, then whether packets leap
   so): a cell at distance d >= 1 is the centre of a cube of 2d - 1 cells a ray may leap whole. How
   many samples from u every live lane's ray stays inside its own cell's cube, shrunk by
   DIST_MARGIN of a voxel (which covers the float positions here against the kernel's double or
   block-stepped ones, under 1e-4 of a voxel apart): 0 where a live lane's cell has d = 0 or its
   position lies outside its cube's margin; DIST_FAR where no lane is live. The samples leapt keep
   their lattice: a leap is a whole number of steps. */
#define DIST_FAR (1 << 24)
/* after a run that found no leap, the samples until the next try: a lane in a cell that is not
   leapable stays there for a few samples */
#define DIST_RETRY 8
#define CELL_LEAPS_ON(n) (cellKey[2 * (n) + 1] > 0.0f)
#define CELL_LEAP_LEVEL(n) (cellKey[2 * (n)])
static int distanceRun(__global const float* cellKey, const int gx, const int gy, const int gz, const floatP x0,
                       const floatP y0, const floatP z0, const floatP sx, const floatP sy, const floatP sz,
                       const floatP isx, const floatP isy, const floatP isz, const intP live, const int u)
{
    const int n = gx * gy * gz;
    const floatP fu = (floatP)((float)u);
    const floatP px = x0 + fu * sx, py = y0 + fu * sy, pz = z0 + fu * sz;
    const float inv = 1.0f / (float)VOLMR_CELL;
    const intP cx = clamp(convert_intP(px * inv), 0, gx - 1);
    const intP cy = clamp(convert_intP(py * inv), 0, gy - 1);
    const intP cz = clamp(convert_intP(pz * inv), 0, gz - 1);
    const intP k = cx + gx * (cy + gy * cz);
    const intP d = convert_intP(ARR_GATHER_P(cellKey, k, n));
    const floatP far = (floatP)INFINITY;
    /* the cube's faces; open where it reaches the grid's edge (samples beyond read the edge cells) */
#define DIST_AXIS(c, g, p, s, is, t, in)                                                               \
    {                                                                                                  \
        const floatP lo = select(convert_floatP(((c) - d + 1) * VOLMR_CELL) + DIST_MARGIN, -far, (c) - d + 1 <= 0); \
        const floatP hi = select(convert_floatP(((c) + d) * VOLMR_CELL) - DIST_MARGIN, far, (c) + d >= (g)); \
        in = ((p) >= lo) & ((p) <= hi);                                                                \
        t = select(select(lo - (p), hi - (p), (s) > 0.0f) * (is), far, (s) == 0.0f);                  \
    }
    floatP tx, ty, tz;
    intP inx, iny, inz;
    DIST_AXIS(cx, gx, px, sx, isx, tx, inx)
    DIST_AXIS(cy, gy, py, sy, isy, ty, iny)
    DIST_AXIS(cz, gz, pz, sz, isz, tz, inz)
#undef DIST_AXIS
    const floatP t = fmin(fmin(tx, ty), fmin(tz, (floatP)(float)DIST_FAR));
    const intP inside = inx & iny & inz & (d > 0);
    const intP run = select(select((intP)0, convert_intP(ceil(t)), inside), (intP)DIST_FAR, ~live);
    return minLaneI(run);
}
/* the float positions and steps distanceRun takes, once per packet */
#define DIST_SETUP                                                                                     \
    const floatP FX0 = convert_floatP(X0), FY0 = convert_floatP(Y0), FZ0 = convert_floatP(Z0);        \
    const floatP FSX = convert_floatP(SX), FSY = convert_floatP(SY), FSZ = convert_floatP(SZ);        \
    const floatP FISX = 1.0f / FSX, FISY = 1.0f / FSY, FISZ = 1.0f / FSZ;                             \
    const int cellsN = gx * gy * gz;                                                                   \
    const bool cellLeaps = CELL_LEAPS_ON(cellsN);                                                      \
    const float cellLevel = CELL_LEAP_LEVEL(cellsN);
#define DIST_RUN(live, u) distanceRun(cellKey, gx, gy, gz, FX0, FY0, FZ0, FSX, FSY, FSZ, FISX, FISY, FISZ, (live), (u))
#endif
#if defined(VOLMR_DVR) && (defined(VOLMR_SHADE) || defined(VOLMR_GRADIENT_OPACITY))
/* gradientAt for a packet, from the six samples one voxel each way: the magnitude, the unit
   direction into (ux, uy, uz); lanes whose squares overflow or underflow take the halves, as there */
static floatP gradientP(const floatP ax, const floatP bx, const floatP ay, const floatP by, const floatP az,
                        const floatP bz, const float3 sp, floatP* ux, floatP* uy, floatP* uz)
{
    const floatP gx = (ax - bx) / (2.0f * sp.x), gy = (ay - by) / (2.0f * sp.y), gz = (az - bz) / (2.0f * sp.z);
    const floatP q = gx * gx + gy * gy + gz * gz;
    const intP fast = (q >= 0x1p-100f) & (q <= FLT_MAX);
    floatP m = sqrt(q);
    *ux = gx / m;
    *uy = gy / m;
    *uz = gz / m;
    if (!all(fast)) {
        const floatP dx = 0.5f * ax - 0.5f * bx, dy = 0.5f * ay - 0.5f * by, dz = 0.5f * az - 0.5f * bz;
        floatP hx = dx / sp.x, hy = dy / sp.y, hz = dz / sp.z;
        const floatP mg = fmax(fabs(hx), fmax(fabs(hy), fabs(hz)));
        const intP zero = ~(mg > 0.0f);
        const intP inf = isinf(mg);
        hx /= mg;
        hy /= mg;
        hz /= mg;
        const floatP l = sqrt(hx * hx + hy * hy + hz * hz);
        floatP vx = hx / l, vy = hy / l, vz = hz / l, vm = mg * l;
        if (any(inf)) {
            const floatP dm = fmax(fabs(dx), fmax(fabs(dy), fabs(dz)));
            floatP ex = dx / dm / sp.x, ey = dy / dm / sp.y, ez = dz / dm / sp.z;
            const floatP em = fmax(fabs(ex), fmax(fabs(ey), fabs(ez)));
            ex /= em;
            ey /= em;
            ez /= em;
            const floatP el = sqrt(ex * ex + ey * ey + ez * ez);
            vx = select(vx, ex / el, inf);
            vy = select(vy, ey / el, inf);
            vz = select(vz, ez / el, inf);
            vm = select(vm, (floatP)INFINITY, inf);
        }
        vx = select(vx, (floatP)0.0f, zero);
        vy = select(vy, (floatP)0.0f, zero);
        vz = select(vz, (floatP)0.0f, zero);
        vm = select(vm, (floatP)0.0f, zero);
        *ux = select(vx, *ux, fast);
        *uy = select(vy, *uy, fast);
        *uz = select(vz, *uz, fast);
        m = select(vm, m, fast);
    }
    return m;
}
#endif

#if defined(VOLMR_DVR) && defined(VOLMR_GRADIENT_OPACITY)
/* gradientOpacity for a packet, branch-free: lane by lane the segment the scalar search finds */
static floatP gradientOpacityP(__global const float* goTable, const int goCount, const floatP m)
{
    __global const float* op = goTable + 2 * goCount - 1;
    floatP out = (floatP)op[0];
    for (int j = 0; j + 1 < goCount; j++) {
        const float m0 = goTable[j], m1 = goTable[j + 1], inv = goTable[goCount + j];
        const floatP t = isinf(inv) ? (m - m0) / (m1 - m0) : (m - m0) * inv;
        const intP in = (j == 0 ? (m > m0) : (m >= m0)) & (m < m1);
        out = select(out, op[j] + (op[j + 1] - op[j]) * t, in);
    }
    return select(out, (floatP)op[goCount - 1], (m >= goTable[goCount - 1]) & (m > goTable[0]));
}
#endif

#if defined(VOLMR_DVR) && defined(VOLMR_SHADE)
/* shade for a packet: the colours (r, g, b) lit in place */
static void shadeP(floatP* r, floatP* g, floatP* b, const floatP m, const floatP ux, const floatP uy, const floatP uz,
                   const float4 coef, const float4 light, const float4 hw)
{
    const intP lit = m > 0.0f;
    const floatP w = select(m / light.w, (floatP)1.0f, m >= light.w);
    const floatP nl = fmin((floatP)1.0f, fabs(ux * light.x + uy * light.y + uz * light.z));
    const floatP nh = fmin((floatP)1.0f, fabs(ux * hw.x + uy * hw.y + uz * hw.z));
    const floatP diff = select((floatP)coef.y, coef.y * (w * nl + (1.0f - w)), lit);
    const floatP spec = select((floatP)0.0f, w * coef.z * pow(nh, (floatP)coef.w), lit);
    *r = fmin((floatP)1.0f, (coef.x + diff) * *r + spec);
    *g = fmin((floatP)1.0f, (coef.x + diff) * *g + spec);
    *b = fmin((floatP)1.0f, (coef.x + diff) * *b + spec);
}
#endif
#endif
