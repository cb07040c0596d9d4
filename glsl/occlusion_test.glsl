// The depth-buffer occlusion test of a sample point, shared by ssao and hemi.
// Includes the headers it uses (each has an include guard).

#ifndef VKAO_OCCLUSION_TEST_GLSL
#define VKAO_OCCLUSION_TEST_GLSL

#include "ao_inputs.glsl"
#include "depth_tile.glsl"
#include "view.glsl"
#include "depth_error.glsl"

// Whether the view point `q` lies behind the depth buffer, as seen from a pixel at linear
// depth `depth` whose depth changes by `slope` per pixel; `tolerance` is what depth
// quantisation of the pixel itself can account for (point_tolerance, once per pixel), to
// which the buffer's own error at the sample is added.
//
// The buffer is read at the centre of the pixel `q` projects into, up to half a pixel from
// `q`'s own ray; on a plane that shifts the stored depth by at most half the slope, and the
// slope of a plane grows with depth squared (1/depth is linear in screen space). That shift,
// and what the depth format's rounding can add, is the bias, so a plane never occludes
// itself. Samples off screen, in front of the camera
// or over background are unoccluded; an occluder more than `radius` in front of the shaded
// point is dropped (the range check against halos).
// What the test reads of the push constants, once per pixel (kernel_screen).
struct SampleTest {
    Screen screen;
    // The occlusion radius, world units.
    float radius;
    DepthErrorModel error;
};

SampleTest sample_test() {
    return SampleTest(kernel_screen(), pc.radius, depth_error_model());
}

bool sample_occluded(vec3 q, float depth, vec2 slope, float tolerance, SampleTest test) {
    float sample_depth = -q.z;
    if (!(sample_depth > 0.0)) {
        return false;
    }
    vec2 at = project_to_pixel(q, test.screen.size, test.screen.frustum);
    if (any(lessThan(at, vec2(0.0))) || any(greaterThanEqual(at, test.screen.size))) {
        return false;
    }
    float stored = tile_depth(ivec2(at), test.screen.extent);
    if (stored == 0.0) {
        return false;
    }
    float perspective = depth_magnification(sample_depth, depth);
    // The relative 1e-5 covers f32 rounding wherever depth is finer than that; `tolerance`
    // takes over where the depth format is coarser (D16, or standard Z far away).
    float bias = 0.5 * (abs(slope.x) + abs(slope.y)) * perspective * perspective
               + max(1e-5 * sample_depth, tolerance + depth_error_of(test.error, stored));
    return sample_depth - stored > bias && depth - stored < test.radius;
}

#endif
