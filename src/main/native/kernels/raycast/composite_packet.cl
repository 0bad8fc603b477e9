/*
 * Included in raycast()'s body (raycast.cl), packet kernels: each projection's loop over the
 * packet's samples (MIP and MinIP with block leaps, average and sum compensated, DVR front to back
 * in blocks of ERT_EVERY samples, or pre-integrated segments), then each lane's result and samples
 * taken written to its ray. In scope: the packet's rays (ray[], N, nmax), start and step (X0..Z0,
 * SX..SZ, lengthScale), SAMPLE_AT and SAMPLE_WEIGHT_P, and the kernel's arguments.
 */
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
       result reaches (MIP: at least, MinIP: at most). Pass 2, block by block of SKIP_BLOCK samples:
       the cells around the positions of the lanes still running (a box from each one's first and
       last position in the block) are looked up; a block whose cells cannot beat the
       weakest bound of the lanes still in it is leapt; else its samples are taken. The result is
       the extreme of pass 1's samples and the samples taken: the extreme of all. With
       VOLMR_SKIP_ONE_PASS there is no pass 1: pass 2 takes every sample of a block it does not
       leap, and the bound is each lane's extreme so far (the same result, from other samples). */
    /* Where the host allows it (CELL_LEAPS_ON) and the weakest bound of the lanes still running has
       reached the cells' level, both passes first leap the run of samples that every such lane
       spends in cells at that level or below (MIP; MinIP: at or above), by the cells' distances:
       each sample leapt lies in a cell whose key the lane's result reaches. */
    DIST_SETUP
    intP takenLane = (intP)0;
#ifdef VOLMR_MIP
#define LEVEL_REACHED(bound) ((bound) >= cellLevel)
#else
#define LEVEL_REACHED(bound) ((bound) <= cellLevel)
#endif
#ifndef VOLMR_SKIP_ONE_PASS
    for (int u = 0; u < nmax; u += SKIP_EVERY) {
        const intP eval = (intP)(u) < N;
#ifdef VOLMR_MIP
        if (cellLeaps && LEVEL_REACHED(minLaneF(select((floatP)INFINITY, m, eval)))) {
#else
        if (cellLeaps && LEVEL_REACHED(maxLaneF(select((floatP)(-INFINITY), m, eval)))) {
#endif
            const int run = DIST_RUN(eval, u);
            if (run > 0) {
                /* on to the first pass-1 sample after the run */
                u = (min(u + run, nmax) + SKIP_EVERY - 1) / SKIP_EVERY * SKIP_EVERY - SKIP_EVERY;
                continue;
            }
        }
        const floatP v = SAMPLE_AT(u);
        m = select(m, EXTREME(m, v), eval);
        takenLane -= eval;
    }
#endif
    int distRetry = 0; /* where a run that found no leap is tried again */
    for (int u0 = 0; u0 < nmax; u0 += SKIP_BLOCK) {
        const int u1 = min(u0 + SKIP_BLOCK, nmax) - 1;
        const intP live = (intP)(u0) < N;
#ifdef VOLMR_MIP
        const float weakest = minLaneF(select((floatP)INFINITY, m, live));
#else
        const float weakest = maxLaneF(select((floatP)(-INFINITY), m, live));
#endif
        if (cellLeaps && u0 >= distRetry && LEVEL_REACHED(weakest)) {
            const int run = DIST_RUN(live, u0);
            /* on to the first block after the run's last whole block */
            const int to = min(u0 + run, nmax) / SKIP_BLOCK * SKIP_BLOCK;
            if (to > u0) {
                u0 = to - SKIP_BLOCK;
                continue;
            }
            distRetry = u0 + DIST_RETRY;
        }
        int c[6];
        blockCells(FX0, FY0, FZ0, FSX, FSY, FSZ, live, u0, u1, gx, gy, gz, c);
#ifdef VOLMR_MIP
#define BLOCK_KEY_LEAPS(key) MIP_SKIPPABLE_BY(key, weakest)
#else
#define BLOCK_KEY_LEAPS(key) MINIP_SKIPPABLE_BY(key, weakest)
#endif
        bool leap;
        BLOCK_LEAPS(leap, c, BLOCK_KEY_LEAPS)
#undef BLOCK_KEY_LEAPS
        if (leap) continue;
        for (int u = u0; u <= u1; u++) {
#ifndef VOLMR_SKIP_ONE_PASS
            /* pass 1's samples: taken there, or leapt as their cells allow */
            if (u % SKIP_EVERY == 0) continue;
#endif
            const intP eval = (intP)(u) < N;
            const floatP v = SAMPLE_AT(u);
            m = select(m, EXTREME(m, v), eval);
            takenLane -= eval;
        }
    }
#undef LEVEL_REACHED
    stopAt = takenLane; /* taken: the samples evaluated */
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
    /* blocks of SKIP_BLOCK samples whose cells around the running lanes are all transparent add
       nothing: leapt, the same bits (a leap to the end of an ERT_EVERY block ends that block as its
       last sample would: the partial sums of the samples before added, early termination tested) */
    intP leaptLane = (intP)0;
    /* and, where the host allows it, first the run of samples every running lane spends in
       transparent cells, by the cells' distances; a run that passes the end of an ERT_EVERY block
       with partial sums pending stops there and ends that block, as above */
    DIST_SETUP
    int distRetry = 0; /* where a run that found no leap is tried again */
#endif
    for (int u = 0; u < nmax; u++) {
        const intP eval = ((intP)(u) < N) & ~done;
        /* lanes end at block ends (early termination is tested there) or, rarely, where a sample is
           opaque: the packet stops at the first block whose lanes have all ended, one lane test per
           block (a lane that has ended adds nothing: every update below is masked by eval) */
        if ((u & (ERT_EVERY - 1)) == 0 && !any(eval)) break;
#ifdef VOLMR_SKIP
        if (u % SKIP_BLOCK == 0 && cellLeaps && u >= distRetry) {
            int to = min(u + DIST_RUN(eval, u), nmax);
            if (any(pending)) to = min(to, (u | (ERT_EVERY - 1)) + 1);
            to = to / SKIP_BLOCK * SKIP_BLOCK;
            if (to > u) {
                leaptLane += select((intP)0, max(min(N, (intP)(to)) - (intP)(u), (intP)0), eval);
                if ((to & (ERT_EVERY - 1)) == 0 && any(pending)) {
                    /* as sample to - 1 (transparent wherever it is taken) ends its block */
                    DVR_BLOCK_END
                    const intP stop = ((intP)(to - 1) < N) & ~done & (trans <= transStop);
                    stopAt = select(stopAt, (intP)(to), stop);
                    done |= stop;
                }
                u = to - 1;
                continue;
            }
            distRetry = u + DIST_RETRY;
        }
        if (u % SKIP_BLOCK == 0) {
            const int u1 = min(u + SKIP_BLOCK, nmax) - 1;
            int c[6];
            blockCells(FX0, FY0, FZ0, FSX, FSY, FSZ, eval, u, u1, gx, gy, gz, c);
            bool leap;
            BLOCK_LEAPS(leap, c, DVR_SKIPPABLE)
            if (leap) {
                leaptLane += select((intP)0, max(min(N, (intP)(u1 + 1)) - (intP)(u), (intP)0), eval);
                if ((u1 & (ERT_EVERY - 1)) == ERT_EVERY - 1 && any(pending)) {
                    /* as sample u1 (transparent wherever it is taken) ends its block */
                    DVR_BLOCK_END
                    const intP stop = ((intP)(u1) < N) & ~done & (trans <= transStop);
                    stopAt = select(stopAt, (intP)(u1 + 1), stop);
                    done |= stop;
                }
                u = u1;
                continue;
            }
        }
#endif
        floatP cr, cg, cb, ca;
        transferP(tfValue, tfColor, tfCount, tfDivides, SAMPLE_AT(u),
                  &cr, &cg, &cb, &ca);
#if defined(VOLMR_SHADE) || defined(VOLMR_GRADIENT_OPACITY)
        floatP a = clamp(ca, 0.0f, 1.0f);
        /* the gradient where some running lane's sample has opacity (lanes without add nothing) */
        if (any(eval & (a > 0.0f))) {
            floatP ux, uy, uz;
            const floatP gm = gradientP(SAMPLE_NEAR(u, 1, 0, 0), SAMPLE_NEAR(u, -1, 0, 0), SAMPLE_NEAR(u, 0, 1, 0),
                                        SAMPLE_NEAR(u, 0, -1, 0), SAMPLE_NEAR(u, 0, 0, 1), SAMPLE_NEAR(u, 0, 0, -1),
                                        gradSpacing.xyz, &ux, &uy, &uz);
#ifdef VOLMR_GRADIENT_OPACITY
            a *= gradientOpacityP(goTable, goCount, gm);
#endif
#ifdef VOLMR_SHADE
            shadeP(&cr, &cg, &cb, gm, ux, uy, uz, shadeCoef, shadeLight, shadeHalf);
#endif
        }
#else
        const floatP a = clamp(ca, 0.0f, 1.0f);
#endif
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
