/*
 * raycast.cl, piece 2: one sample of the brick at a brick-local position, for one ray:
 * nearest, trilinear (overflow-safe with VOLMR_SAFE_LERP), Catmull-Rom cubic, or the device's
 * image sampler (VOLMR_IMAGE). The packet kernels' W-lane sampling is in packets.cl.
 */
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

#ifdef VOLMR_MASK
/* Whether the label of the stored voxel nearest the sample (as nearest sampling finds it) is in the
   mask: labTable[l].w is 1 for a label in it, 0 for one outside; labels beyond the table are outside */
static bool inMask(__global const ushort* lab, __global const float4* labTable, const int labCount,
                   const int nx, const int ny, const int nz, real_t px, real_t py, real_t pz)
{
    const int ix = clamp((int)floor(px + (real_t)0.5), 0, nx - 1);
    const int iy = clamp((int)floor(py + (real_t)0.5), 0, ny - 1);
    const int iz = clamp((int)floor(pz + (real_t)0.5), 0, nz - 1);
    const int l = (int)lab[ix + nx * (iy + ny * iz)];
    return l < labCount && labTable[l].w > 0.0f;
}
#define MASKED(px, py, pz) (!inMask(lab, labTable, labCount, nx, ny, nz, (px), (py), (pz)))
#else
#define MASKED(px, py, pz) false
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
