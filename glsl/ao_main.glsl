// The entry point every AO kernel shares: the depth tile, the bounds test, background and a
// radius under one pixel returning 1 at once (no samples taken), then the method's own
// visibility. The including kernel defines, before including this file:
//   float kernel_radius_px(float shaded)                  R in pixels at the shaded depth
//   float kernel_visibility(ivec2 pixel, float shaded, float radius_px)
#ifndef VKAO_AO_MAIN_GLSL
#define VKAO_AO_MAIN_GLSL

#include "ao_inputs.glsl"
#include "depth_tile.glsl"

void main() {
    load_depth_tile(pc.extent);
    ivec2 pixel = ivec2(gl_GlobalInvocationID.xy);
    if (any(greaterThanEqual(pixel, ivec2(pc.extent)))) {
        return;
    }
    float depth = tile_depth(pixel, pc.extent);
    float shaded = shading_depth(depth, pc.radius);
    float visibility = 1.0;
    if (shaded > 0.0) {
        float radius_px = kernel_radius_px(shaded);
        if (radius_px >= 1.0) {
            float computed = kernel_visibility(pixel, shaded, radius_px);
            visibility = stored_visibility(depth, computed, pc.radius);
        }
    }
    imageStore(ao_out, pixel, ao_texel(visibility));
}

#endif
