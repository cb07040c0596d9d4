#version 460
// Normal-oriented hemisphere SSAO: cosine-distributed directions around the normal
// reconstructed from depth, each sampled at a distance up to R; k_A = 1 - (occluded / N).
// Cosine-distributed directions make the occluded fraction an estimate of the
// cosine-weighted visibility of the ground-truth definition.
#include "ao_inputs.glsl"
#include "depth_tile.glsl"
#include "view.glsl"
#include "sampling.glsl"
#include "normal_input.glsl"
#include "occlusion_test.glsl"
#include "depth_error.glsl"
#include "bent_normals.glsl"

// The normal that orients the hemisphere: the given one, or reconstructed from depth.
vec3 hemisphere_normal(ivec2 pixel, float depth, vec3 position, SurfaceSlope surface) {
#ifdef VKAO_NORMALS
    return shading_normal(pixel, position);
#else
    return reconstruct_normal(pixel, depth, surface, position, vec2(pc.extent), pc.frustum);
#endif
}

// k_A of the pixel, and in `bent` the mean of its open directions (cosine-distributed, so
// their plain mean is the cosine-weighted one): of N samples, the open ones sum to the sum
// of all less the occluded; the sum of all is taken at its expectation, N (2/3) n, so that
// an open surface gets its normal exactly and only the occluded samples add noise.
float hemisphere_visibility(ivec2 pixel, float depth, out vec3 bent) {
    vec2 extent = vec2(pc.extent);
    vec3 position = view_position(vec2(pixel) + 0.5, depth, extent, pc.frustum);
    // The slope makes the depth test's bias; the normal orients the hemisphere.
    SurfaceSlope surface = depth_slope(pixel, depth, pc.extent);
    vec3 normal = hemisphere_normal(pixel, depth, position, surface);
    // A tangent frame around the normal (any helper axis not parallel to it).
    vec3 helper = abs(normal.z) < 0.9 ? vec3(0.0, 0.0, 1.0) : vec3(1.0, 0.0, 0.0);
    vec3 tangent = normalize(cross(helper, normal));
    vec3 bitangent = cross(normal, tangent);
    float rotation = pixel_rotation(pixel, pc.rotation_noise);
    float tolerance = point_tolerance(depth);
    uint samples = pc.samples;
    float radius = pc.radius;
    float jitter_noise = pc.jitter_noise;
    SampleTest test = sample_test();
    uint occluded = 0u;
    vec3 occluded_directions = vec3(0.0);
    for (uint i = 0u; i < samples; ++i) {
        // Hammersley points mapped to the cosine-weighted hemisphere.
        float u = (float(i) + 0.5) / float(samples);
        float phi = 2.0 * PI * radical_inverse2(i) + rotation;
        float s = sqrt(u);
        vec3 direction = tangent * (s * cos(phi)) + bitangent * (s * sin(phi))
                       + normal * sqrt(max(0.0, 1.0 - u));
        float distance =
            radius * mix(0.25, 1.0, shifted(radical_inverse3(i + 1u), jitter_noise));
        bool hit = sample_occluded(position + direction * distance, depth, surface.slope,
                                   tolerance, test);
        occluded += uint(hit);
        occluded_directions += hit ? direction : vec3(0.0);
    }
    vec3 open = (2.0 / 3.0) * float(samples) * normal - occluded_directions;
    bent = bent_from_sum(open, normal);
    return clamp(1.0 - float(occluded) / float(samples), 0.0, 1.0);
}

float kernel_radius_px(float shaded) {
    return world_to_pixels(pc.radius, shaded, vec2(pc.extent), pc.frustum);
}

float kernel_visibility(ivec2 pixel, float shaded, float radius_px) {
    vec3 unused;
    return hemisphere_visibility(pixel, shaded, unused);
}

float kernel_visibility_bent(ivec2 pixel, float shaded, float radius_px, out vec3 bent) {
    return hemisphere_visibility(pixel, shaded, bent);
}

vec3 kernel_normal(ivec2 pixel, float shaded) {
    vec3 position = view_position(vec2(pixel) + 0.5, shaded, vec2(pc.extent), pc.frustum);
    SurfaceSlope surface = depth_slope(pixel, shaded, pc.extent);
    return hemisphere_normal(pixel, shaded, position, surface);
}

#include "ao_main.glsl"
