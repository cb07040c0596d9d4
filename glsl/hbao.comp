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
#include "bent_normals.glsl"

// The cosine-weighted sum of the occluded directions of one direction's mask: each sector
// occluded, at the elevation of its middle (sine s), along the direction's tangent `along`,
// weighted by the integral of sin(e) cos(e) de over it (s times its width in sines).
vec3 occluded_directions(uint mask, vec3 along, vec3 normal, float sin_bias,
                         float sector_width) {
    vec3 sum = vec3(0.0);
    uint rest = mask;
    while (rest != 0u) {
        int i = findLSB(rest);
        rest &= rest - 1u;
        float s = sin_bias + (float(i) + 0.5) * sector_width;
        vec3 direction = along * sqrt(max(0.0, 1.0 - s * s)) + normal * s;
        sum += direction * (s * sector_width);
    }
    return sum;
}

// k_A of the pixel, and in `bent` the cosine-weighted mean of the directions each
// direction's samples left open: those of the whole hemisphere (the directions' tangent
// parts cancel over a whole turn, leaving the normal times each sector's weight) less the
// occluded ones, so that an open surface gets its normal exactly.
float hbao_visibility(ivec2 pixel, float depth, float radius_px, out vec3 bent) {
    vec2 extent = vec2(pc.extent);
    vec3 position = view_position(vec2(pixel) + 0.5, depth, extent, pc.frustum);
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
    vec3 occluded = vec3(0.0);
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
        // The screen direction in view space (screen y points down, view y up), along the
        // tangent plane.
        vec3 screen_dir = vec3(direction.x, -direction.y, 0.0);
        vec3 along = safe_normalize(screen_dir - normal * dot(normal, screen_dir));
        occluded += occluded_directions(mask, along, normal, sin_bias, sector_width);
    }
    // Along the normal, the sectors of one direction sum to sum_i s_i (s_i w) with
    // s_i = sin_bias + (i + 1/2) w, over the N sectors: w (N b^2 + b w N^2 + w^2 (N^3 / 3 -
    // N / 12)), b = sin_bias.
    float sectors = float(SECTORS);
    float open_weight = sector_width
        * (sectors * sin_bias * sin_bias + sin_bias * sector_width * sectors * sectors
           + sector_width * sector_width * (sectors * sectors * sectors / 3.0 - sectors / 12.0));
    vec3 open = float(directions) * open_weight * normal - occluded;
    bent = bent_from_sum(open, normal);
    return clamp(1.0 - occlusion / float(directions), 0.0, 1.0);
}

float kernel_radius_px(float shaded) {
    return horizon_radius_px(shaded);
}

float kernel_visibility(ivec2 pixel, float shaded, float radius_px) {
    vec3 unused;
    return hbao_visibility(pixel, shaded, radius_px, unused);
}

float kernel_visibility_bent(ivec2 pixel, float shaded, float radius_px, out vec3 bent) {
    return hbao_visibility(pixel, shaded, radius_px, bent);
}

vec3 kernel_normal(ivec2 pixel, float shaded) {
    vec3 position = view_position(vec2(pixel) + 0.5, shaded, vec2(pc.extent), pc.frustum);
    return shading_normal(pixel, position);
}

#include "ao_main.glsl"
