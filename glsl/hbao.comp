#version 460
// HBAO (Bavoil and Sainz 2008): per pixel, D screen directions rotated per pixel, S jittered
// steps along each within the projected radius. Elevations are measured against the tangent
// plane of the normal reconstructed from depth (sin(elevation) = N . H / |H|, as HBAO+
// does), above the tangent bias angle. Each rise of the horizon adds its increase of
// sin(elevation), attenuated by W(r) = 1 - r^2 / R^2 at the sample that raised it; samples
// beyond R are ignored. k_A = 1 - (1 / D) * sum.
//
// With the thickness model the horizon is a mask of sectors of sin(elevation) between the
// bias and 1: a sample adds the sectors between its slab's back and front not yet occluded,
// times its W(r). With infinite thickness that is exactly the incremental sum above.
#include "ao_inputs.glsl"
#include "depth_tile.glsl"
#include "view.glsl"
#include "sampling.glsl"
#include "normal_input.glsl"
#include "horizon.glsl"
#include "depth_error.glsl"

float hbao_visibility(ivec2 pixel, float depth, float radius_px) {
    vec2 extent = vec2(pc.extent);
    vec3 position = view_position(vec2(pixel) + 0.5, depth, extent, pc.proj_scale);
    vec3 normal = shading_normal(pixel, position);
    float rotation = pixel_rotation(pixel, pc.rotation_noise);
    float jitter = step_jitter(pixel);
    uint steps = pc.steps;
    uint directions = pc.directions;
    Screen screen = kernel_screen();
    float step_px = radius_px / float(steps);
    float r2_max = pc.radius * pc.radius;
    float inv_r2_max = 1.0 / r2_max;
    float sin_bias = pc.sin_bias;
    float thickness = pc.thickness;
    float tolerance = plane_tolerance(depth, radius_px);
    float sector_width = (1.0 - sin_bias) / float(SECTORS);
    float inv_sector_width = 1.0 / sector_width;
    float occlusion = 0.0;
    // Directions cover a whole turn from the pixel's rotation in steps of 2 pi / D: each
    // turns the last by a fixed rotation, with no trigonometry per direction.
    vec2 direction = rotation_by(rotation) * vec2(1.0, 0.0);
    mat2 next_direction = rotation_by(2.0 * PI / float(directions));
    for (uint d = 0u; d < directions; ++d, direction = next_direction * direction) {
        uint mask = 0u;
        for (uint s = 0u; s < steps; ++s) {
            HorizonSample sample_point =
                horizon_sample(pixel, direction, (float(s) + jitter) * step_px, screen);
            vec3 front = sample_point.front;
            vec3 h = front - position;
            float r2 = dot(h, h);
            float height = dot(normal, h);
            float sin_front = height * inversesqrt(r2);
            SlabBack back = slab_back(normal, front, h, height, thickness);
            // A back point on the shaded point itself (or rounded past it) is taken at the
            // tangent plane.
            float sin_back = back.r2 > 0.0 ? back.height * inversesqrt(back.r2) : 0.0;
            // Samples farther than R do not occlude (nor the shaded point itself, whose
            // sines are not numbers, nor a point no higher than depth quantisation can lift
            // the plane's own): selected, not branched around (horizon_sample).
            bool occludes = sample_point.valid && r2 > 0.0 && r2 < r2_max && height > tolerance;
            uint bits =
                occludes ? sector_bits(sin_back, sin_front, sin_bias, inv_sector_width) : 0u;
            uint added = bits & ~mask;
            // Selected too: a dropped sample's r2 may be infinite or not a number.
            float falloff = occludes ? 1.0 - r2 * inv_r2_max : 0.0;
            occlusion += float(bitCount(added)) * sector_width * falloff;
            mask |= bits;
        }
    }
    return clamp(1.0 - occlusion / float(directions), 0.0, 1.0);
}

float kernel_radius_px(float shaded) {
    return horizon_radius_px(shaded);
}

float kernel_visibility(ivec2 pixel, float shaded, float radius_px) {
    return hbao_visibility(pixel, shaded, radius_px);
}

#include "ao_main.glsl"
