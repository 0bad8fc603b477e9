/*
 * raycast.cl, piece 4: DVR's classification for one ray: the piecewise-linear transfer function
 * and, with VOLMR_PREINT, the pre-integration table's lookup (org.volmr.render.PreIntegration).
 */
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
#ifdef VOLMR_LABELS
/* The sample's colour and opacity from its label (org.volmr.scene.LabelTable): the label of the
   nearest stored voxel (as nearest sampling finds it, so boundaries fall where they fall in every
   brick); a label in the table (factor k >= 0) gives its colour and multiplies the transfer
   function's opacity by k (0: hidden); a label not in the table (k < 0, or beyond the table)
   leaves the transfer function's */
static float4 labelled(float4 c, __global const ushort* lab, __global const float4* labTable, const int labCount,
                       const int nx, const int ny, const int nz, real_t px, real_t py, real_t pz)
{
    const int ix = clamp((int)floor(px + (real_t)0.5), 0, nx - 1);
    const int iy = clamp((int)floor(py + (real_t)0.5), 0, ny - 1);
    const int iz = clamp((int)floor(pz + (real_t)0.5), 0, nz - 1);
    const int l = (int)lab[ix + nx * (iy + ny * iz)];
    if (l >= labCount) return c;
    const float4 e = labTable[l];
    return e.w < 0.0f ? c : (float4)(e.xyz, c.w * e.w);
}
#endif
#ifdef VOLMR_PREINT
/* preLookupP for one ray */
static float4 preLookup(__global const float* t, const int n, const float lo, const float scale, const float a, const float b)
{
    const float va = (a - lo) * scale, vb = (b - lo) * scale;
    const float ua = clamp(va, 0.0f, (float)(n - 1));
    const float ub = clamp(vb, 0.0f, (float)(n - 1));
    const int ia = min((int)ua, n - 2), ib = min((int)ub, n - 2);
    const float fa = ua - (float)ia, fb = ub - (float)ib;
    const int k00 = 4 * (ia + n * ib), k10 = k00 + 4, k01 = k00 + 4 * n, k11 = k01 + 4;
    float4 k = mix(mix(vload4(0, t + k00), vload4(0, t + k10), fa), mix(vload4(0, t + k01), vload4(0, t + k11), fa), fb);
#ifdef VOLMR_CUBIC
    /* cubic samples overshoot the table's ends (the volume's range): the ramp's parts beyond meet
       the transfer function's values at the ends, the table's corners (PreIntegration.interpolate) */
    const float u0 = fmin(va, vb), u1 = fmax(va, vb), top = (float)(n - 1);
    const float below = fmin(u1, 0.0f) - fmin(u0, 0.0f), above = fmax(u1, top) - fmax(u0, top);
    if (below + above > 0.0f) {
        const float d = u1 - u0;
        k = (k * (d - below - above) + below * vload4(0, t) + above * vload4(0, t + 4 * (n - 1 + n * (n - 1)))) / d;
    }
#endif
    return k;
}
#endif
#endif
