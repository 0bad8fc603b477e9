/*
 * raycast.cl, piece 5: DVR's shading and gradient opacity for one ray (org.volmr.scene.Shading, the
 * rule and its double-precision twin): the gradient of the interpolated field by central
 * differences one voxel each way, in value units per world unit; the gradient opacity's
 * piecewise-linear table over its magnitude; two-sided Blinn-Phong with the transfer function's
 * colour as the material and white specular.
 */
#if defined(VOLMR_DVR) && (defined(VOLMR_SHADE) || defined(VOLMR_GRADIENT_OPACITY))
/* The gradient at brick-local (px, py, pz): its magnitude, and its unit direction into *dir (0 where
   the magnitude is 0). Samples one voxel each way along each axis (the ghost voxels cover them;
   at the volume's faces sampleBrick clamps as the reference clamps). Squares that overflow or
   underflow (values near FLT_MAX, tiny gradients) take the halves' differences, scaled by the
   largest component, so the direction and the magnitude stay finite where the gradient is */
static float gradientAt(VOX_PARAM, const int nx, const int ny, const int nz, real_t px, real_t py, real_t pz,
                        const float3 spacing, float3* dir)
{
    const float ax = sampleBrick(vox, nx, ny, nz, px + 1, py, pz), bx = sampleBrick(vox, nx, ny, nz, px - 1, py, pz);
    const float ay = sampleBrick(vox, nx, ny, nz, px, py + 1, pz), by = sampleBrick(vox, nx, ny, nz, px, py - 1, pz);
    const float az = sampleBrick(vox, nx, ny, nz, px, py, pz + 1), bz = sampleBrick(vox, nx, ny, nz, px, py, pz - 1);
    float3 g = (float3)(ax - bx, ay - by, az - bz) / (2.0f * spacing);
    const float q = g.x * g.x + g.y * g.y + g.z * g.z;
    if (q >= 0x1p-100f && q <= FLT_MAX) {
        const float m = sqrt(q);
        *dir = g / m;
        return m;
    }
    g = (float3)(0.5f * ax - 0.5f * bx, 0.5f * ay - 0.5f * by, 0.5f * az - 0.5f * bz) / spacing;
    float mg = fmax(fabs(g.x), fmax(fabs(g.y), fabs(g.z)));
    if (!(mg > 0.0f)) {
        *dir = (float3)(0.0f);
        return 0.0f;
    }
    if (isinf(mg)) {
        /* past float's range: the direction from the differences over the spacing, scaled first */
        const float3 d = (float3)(0.5f * ax - 0.5f * bx, 0.5f * ay - 0.5f * by, 0.5f * az - 0.5f * bz);
        g = d / fmax(fabs(d.x), fmax(fabs(d.y), fabs(d.z))) / spacing;
        mg = fmax(fabs(g.x), fmax(fabs(g.y), fabs(g.z)));
        g /= mg;
        *dir = g / sqrt(g.x * g.x + g.y * g.y + g.z * g.z);
        return INFINITY;
    }
    g /= mg;
    const float l = sqrt(g.x * g.x + g.y * g.y + g.z * g.z);
    *dir = g / l;
    return mg * l;
}
#endif

#if defined(VOLMR_DVR) && defined(VOLMR_GRADIENT_OPACITY)
/* The gradient opacity at magnitude m: goTable holds goCount magnitudes, per segment the inverse of
   its span (strictly increasing magnitudes: no span is 0; infinite where the inverse passes float's
   range: such a segment divides), then the goCount opacities; constant beyond the ends */
static float gradientOpacity(__global const float* goTable, const int goCount, float m)
{
    __global const float* op = goTable + 2 * goCount - 1;
    if (!(m > goTable[0])) return op[0];
    if (m >= goTable[goCount - 1]) return op[goCount - 1];
    int j = 0;
    while (j + 1 < goCount && goTable[j + 1] <= m) j++;
    const float inv = goTable[goCount + j];
    const float t = isinf(inv) ? (m - goTable[j]) / (goTable[j + 1] - goTable[j]) : (m - goTable[j]) * inv;
    return op[j] + (op[j + 1] - op[j]) * t;
}
#endif

#if defined(VOLMR_DVR) && defined(VOLMR_SHADE)
/* The lit colour of material colour c, gradient magnitude m and unit direction n: coef holds ambient,
   diffuse, specular and the specular power; light.xyz the unit direction towards the light and
   light.w the flat magnitude (below it the lit terms fade into ambient + diffuse, no specular, with
   weight m / light.w); hw the unit halfway vector. Two-sided: |n.l| and |n.h| */
static float3 shade(const float3 c, const float m, const float3 n, const float4 coef, const float4 light, const float3 hw)
{
    float diff = coef.y;
    float spec = 0.0f;
    if (m > 0.0f) {
        const float w = m >= light.w ? 1.0f : m / light.w;
        diff = coef.y * (w * fmin(1.0f, fabs(n.x * light.x + n.y * light.y + n.z * light.z)) + (1.0f - w));
        spec = w * coef.z * pow(fmin(1.0f, fabs(n.x * hw.x + n.y * hw.y + n.z * hw.z)), coef.w);
    }
    return fmin((float3)(1.0f), (coef.x + diff) * c + spec);
}
#endif
