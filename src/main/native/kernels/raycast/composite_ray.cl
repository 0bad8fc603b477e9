/*
 * Included in raycast()'s body (raycast.cl), one ray per work-item: each projection's loop over
 * the ray's samples (MIP, MinIP with cell leaps, average and sum compensated, the isosurface's
 * first crossing and its shading, DVR front to back over the optical depth, or pre-integrated
 * segments, shaded with VOLMR_SHADE and weighed by VOLMR_GRADIENT_OPACITY), its result and the samples taken. In scope: the ray's index i, samples n, start
 * (x0, y0, z0), step (stepX..stepZ, lengthScale), SAMPLE_WEIGHT, and the kernel's arguments.
 */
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
        if (MASKED(px, py, pz)) continue;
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
        if (MASKED(px, py, pz)) continue;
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
        if (MASKED(x0 + rs * stepX, y0 + rs * stepY, z0 + rs * stepZ)) continue;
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
#ifdef VOLMR_LABELS
        c = labelled(c, lab, labTable, labCount, nx, ny, nz, px, py, pz);
#endif
        float a = clamp(c.w, 0.0f, 1.0f);
#if defined(VOLMR_SHADE) || defined(VOLMR_GRADIENT_OPACITY)
        /* the gradient only where the sample has opacity (shading.cl) */
        if (a > 0.0f) {
            float3 gn;
            const float gm = gradientAt(vox, nx, ny, nz, px, py, pz, gradSpacing.xyz, &gn);
#ifdef VOLMR_GRADIENT_OPACITY
            a *= gradientOpacity(goTable, goCount, gm);
#endif
#ifdef VOLMR_SHADE
            c.xyz = shade(c.xyz, gm, gn, shadeCoef, shadeLight, shadeHalf.xyz);
#endif
        }
#endif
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
