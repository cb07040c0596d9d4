#version 460
// Crytek SSAO: samples in a sphere of world radius R around the point reconstructed from
// depth, no normals. The fraction f of samples behind the depth buffer counts only beyond
// one half (an open plane hides half a sphere): k_A = 1 - 2 max(0, f - 1/2).
//
// Samples come in antipodal pairs, so an open plane hides exactly one of each pair and
// stays at 1 whatever the per-pixel rotation. An odd count adds the centre point, which
// is never occluded.
#include "ao_inputs.glsl"
#include "depth_tile.glsl"
#include "view.glsl"
#include "sampling.glsl"
#include "normal.glsl"
#include "occlusion_test.glsl"
#include "depth_error.glsl"

const float GOLDEN_ANGLE = 2.39996322972865;

float sphere_visibility(ivec2 pixel, float depth) {
    vec2 extent = vec2(pc.extent);
    vec3 position = view_position(vec2(pixel) + 0.5, depth, extent, pc.frustum);
    vec2 slope = depth_slope(pixel, depth, pc.extent).slope;
    float rotation = pixel_rotation(pixel, pc.rotation_noise);
    float tolerance = point_tolerance(depth);
    uint samples = pc.samples;
    uint pairs = samples / 2u;
    float radius = pc.radius;
    float jitter_noise = pc.jitter_noise;
    SampleTest test = sample_test();
    uint occluded = 0u;
    for (uint i = 0u; i < pairs; ++i) {
        // A Fibonacci sphere of directions, rotated about the view axis per pixel.
        float z = 1.0 - (2.0 * float(i) + 1.0) / float(pairs);
        float r = sqrt(max(0.0, 1.0 - z * z));
        float phi = float(i) * GOLDEN_ANGLE + rotation;
        vec3 direction = vec3(r * cos(phi), r * sin(phi), z);
        // More samples near the centre, where occluders matter most.
        float t = shifted(radical_inverse2(i + 1u), jitter_noise);
        vec3 offset = direction * (radius * mix(0.1, 1.0, t * t));
        occluded += uint(sample_occluded(position + offset, depth, slope, tolerance, test));
        occluded += uint(sample_occluded(position - offset, depth, slope, tolerance, test));
    }
    float fraction = float(occluded) / float(samples);
    return clamp(1.0 - 2.0 * max(0.0, fraction - 0.5), 0.0, 1.0);
}

float kernel_radius_px(float shaded) {
    return world_to_pixels(pc.radius, shaded, vec2(pc.extent), pc.frustum);
}

float kernel_visibility(ivec2 pixel, float shaded, float radius_px) {
    return sphere_visibility(pixel, shaded);
}

#include "ao_main.glsl"
