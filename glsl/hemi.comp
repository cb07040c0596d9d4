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

float hemisphere_visibility(ivec2 pixel, float depth) {
    vec2 extent = vec2(pc.extent);
    vec3 position = view_position(vec2(pixel) + 0.5, depth, extent, pc.proj_scale);
    // The slope makes the depth test's bias; the normal orients the hemisphere.
    SurfaceSlope surface = depth_slope(pixel, depth, pc.extent);
#ifdef VKAO_NORMALS
    vec3 normal = shading_normal(pixel, position);
#else
    vec3 normal = reconstruct_normal(pixel, depth, surface, position, extent, pc.proj_scale);
#endif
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
    for (uint i = 0u; i < samples; ++i) {
        // Hammersley points mapped to the cosine-weighted hemisphere.
        float u = (float(i) + 0.5) / float(samples);
        float phi = 2.0 * PI * radical_inverse2(i) + rotation;
        float s = sqrt(u);
        vec3 direction = tangent * (s * cos(phi)) + bitangent * (s * sin(phi))
                       + normal * sqrt(max(0.0, 1.0 - u));
        float distance =
            radius * mix(0.25, 1.0, shifted(radical_inverse3(i + 1u), jitter_noise));
        occluded += uint(sample_occluded(position + direction * distance, depth, surface.slope,
                                         tolerance, test));
    }
    return clamp(1.0 - float(occluded) / float(samples), 0.0, 1.0);
}

float kernel_radius_px(float shaded) {
    return world_to_pixels(pc.radius, shaded, vec2(pc.extent), pc.proj_scale);
}

float kernel_visibility(ivec2 pixel, float shaded, float radius_px) {
    return hemisphere_visibility(pixel, shaded);
}

#include "ao_main.glsl"
