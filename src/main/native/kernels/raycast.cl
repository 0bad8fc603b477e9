/*
 * VolMR segmented ray casting over one brick.
 *
 * One work-item per pixel of the brick's screen footprint (or, with VOLMR_PACKET, per packet of
 * neighbouring pixels). The host gives each ray the brick-local voxel coordinates of its first
 * lattice sample inside the brick (posBrick) and the number of lattice samples the brick owns
 * (count); samples are stepBrick apart. Brick-local coordinates put the brick's first stored voxel
 * (ghosts included) at 0.
 *
 * The program is this file with its pieces included in this order (org.volmr.cl.ClContext expands
 * each #include "..." from the classpath and fails naming a missing one): options, sampling,
 * skipping, transfer, shading, packets, then the entry kernels below, whose per-projection loops are
 * composite_packet.cl and composite_ray.cl. Rays set up on the device are raysetup.cl's, a program
 * of its own. Every -D build option and what it selects: org.volmr.cl.RaycastDefines (the one
 * list; RaycastDefinesTest fails when these files read an option it does not list, or it lists
 * one they do not read).
 */
#include "raycast/options.cl"

#include "raycast/sampling.cl"

#include "raycast/skipping.cl"

#include "raycast/transfer.cl"

#include "raycast/shading.cl"

#include "raycast/packets.cl"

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
#ifdef VOLMR_LABELS
                      __global const ushort* lab, __global const float4* labTable, const int labCount,
#endif
#ifdef VOLMR_PREINT
                      __global const float* preTable, const int preN, const float preLo, const float preScale,
#endif
#ifdef VOLMR_GRADIENT_OPACITY
                      __global const float* goTable, const int goCount,
#endif
#ifdef VOLMR_SHADE
                      const float4 shadeCoef, const float4 shadeLight, const float4 shadeHalf,
#endif
#if defined(VOLMR_SHADE) || defined(VOLMR_GRADIENT_OPACITY)
                      const float4 gradSpacing,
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
#ifdef VOLMR_MASK
                      __global const ushort* lab, __global const float4* labTable, const int labCount,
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
#include "raycast/composite_packet.cl"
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
#include "raycast/composite_ray.cl"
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
