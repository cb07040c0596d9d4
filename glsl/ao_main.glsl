// The entry point every AO kernel shares: the depth tile, the bounds test, background and a
// radius under one pixel returning 1 at once (no samples taken), then the method's own
// visibility, and with VKAO_BENT_NORMALS its bent normal (bent_normals.glsl). The including
// kernel defines, before including this file:
//   float kernel_radius_px(float shaded)                  R in pixels at the shaded depth
//   float kernel_visibility(ivec2 pixel, float shaded, float radius_px)
// and, for VKAO_BENT_NORMALS,
//   float kernel_visibility_bent(ivec2 pixel, float shaded, float radius_px, out vec3 bent)
//   vec3 kernel_normal(ivec2 pixel, float shaded)          the surface normal, view space
#ifndef VKAO_AO_MAIN_GLSL
#define VKAO_AO_MAIN_GLSL

#include "ao_inputs.glsl"
#include "depth_tile.glsl"
#ifdef VKAO_BENT_NORMALS
#include "bent_normals.glsl"
#endif

void main() {
    load_depth_tile(pc.extent);
    ivec2 pixel = ivec2(gl_GlobalInvocationID.xy) + pc.origin;
    if (any(greaterThanEqual(pixel, ivec2(pc.extent)))) {
        return;
    }
    float depth = tile_depth(pixel, pc.extent);
    float shaded = shading_depth(depth, pc.radius);
    float visibility = 1.0;
#ifdef VKAO_BENT_NORMALS
    vec3 bent = vec3(0.0);
    vec3 normal = vec3(0.0);
#endif
    if (shaded > 0.0) {
#ifdef VKAO_BENT_NORMALS
        normal = kernel_normal(pixel, shaded);
#endif
        float radius_px = kernel_radius_px(shaded);
        if (radius_px >= 1.0) {
#ifdef VKAO_BENT_NORMALS
            float computed = kernel_visibility_bent(pixel, shaded, radius_px, bent);
#else
            float computed = kernel_visibility(pixel, shaded, radius_px);
#endif
            visibility = stored_visibility(depth, computed, pc.radius);
        }
#ifdef VKAO_BENT_NORMALS
        else {
            bent = normal;
        }
#endif
    }
    imageStore(ao_out, pixel, ao_texel(visibility));
#ifdef KERNEL_WEIGHT
    imageStore(weight_out, pixel, weighted_texel(visibility, kernel_weight));
#endif
#ifdef VKAO_BENT_NORMALS
    // Background (in the measurement variant too) has no normal.
    bool surface = depth > 0.0;
    imageStore(bent_out, pixel, vec4(surface ? bent : vec3(0.0), 0.0));
    imageStore(bent_base_out, pixel, vec4(surface ? normal : vec3(0.0), 0.0));
#endif
}

#endif
