// Bent normals, which hemi, hbao and gtao compute (and, built with VKAO_BENT_NORMALS,
// write to their bent-normal output): each pixel's bent normal, the cosine-weighted mean of the directions its samples found
// open (as XeGTAO's XE_GTAO_COMPUTE_BENT_NORMALS), as a unit vector in view space (x right,
// y up, z towards the viewer); the surface normal where no sample was taken (R under a
// pixel) or none was open, and 0 on background. Includes the headers it uses.

#ifndef VKAO_BENT_NORMALS_GLSL
#define VKAO_BENT_NORMALS_GLSL

#include "ao_inputs.glsl"

#ifdef VKAO_BENT_NORMALS
// The output follows the kernel's own bindings (the normal image's, if any): build.rs's
// AO_BINDING_BENT_NORMALS and AO_BINDING_BENT_BASE (src/shader_constants.rs).
layout(set = 0, binding = AO_BINDING_BENT_NORMALS, rgba16f) uniform writeonly image2D bent_out;
// The normal each bent normal bends away from: the blur of bent normals averages the bend
// (bent minus normal), not the vectors themselves, which turn with a curved surface.
layout(set = 0, binding = AO_BINDING_BENT_BASE, rgba16f) uniform writeonly image2D
    bent_base_out;
#endif

// `sum` (a sum of open directions, each weighted) as a unit vector; `normal` when the sum
// holds no direction.
vec3 bent_from_sum(vec3 sum, vec3 normal) {
    float len = length(sum);
    return len > 1e-8 ? sum / len : normal;
}

#endif
