/*
 * raycast.cl, piece 3: empty-space skipping for one ray (VOLMR_SKIP): where a ray leaves its
 * cell of VOLMR_CELL^3 voxels, and the leap over a cell whose key (org.volmr.volume.CellRanges)
 * says it cannot change the result. The packets' block leaps are in packets.cl.
 */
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
