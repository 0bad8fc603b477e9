/*
 * raycast.cl, piece 1 of 6 before the entry kernels: what the build options decide for every piece
 * after it: positions in double or float (real_t), the blend mode and sampler the build must name,
 * the isosurface light model's constants, the blocks of early ray termination, and how the brick's
 * voxels reach the kernel (VOX_PARAM: a float buffer, a buffer of a stored type, or a 3D image).
 * The options themselves and what each selects: org.volmr.cl.RaycastDefines.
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
