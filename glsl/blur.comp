#version 460
#include "ao_format.glsl"
#include "bilateral.glsl"
#include "controls.glsl"
// One direction of the separable depth-aware (bilateral) blur, of AO (or of bent normals).
//
// A workgroup of 64 threads covers 64 pixels of one row (or column). Weights are a Gaussian
// in pixel distance times a depth term: the neighbour's depth is compared with the centre's
// depth extrapolated along the centre's own surface slope, with the tolerance of
// bilateral.glsl. With CONTROLS, the vertical pass applies the artistic
// controls to its result (controls.glsl). The sharpness (an artistic control, 1 by default) divides
// that deviation: 0 ignores depth. Background pixels neither give nor take AO (they stay
// exactly 1) and skip the loop.
//
// With SHARED_SPAN the group first loads its 64 pixels plus `radius` on each side into
// shared memory (for GPUs); without, every tap reads the images directly, which is faster
// on CPU devices, where shared memory is ordinary memory read one lane at a time (the same
// choice as the AO kernels' depth tile). Both give identical results.

layout(local_size_x = BLUR_GROUP) in;

layout(constant_id = SPEC_SHARED_SPAN) const bool SHARED_SPAN = true;

const uint GROUP = BLUR_GROUP;
const uint MAX_RADIUS = MAX_BLUR_RADIUS;

#ifdef VKAO_BLUR_VECTORS
// Built with VKAO_BLUR_VECTORS it blurs the kernels' bent normals (RGBA16F: xyz, w unused)
// with the same weights, as the bend from each pixel's own normal (`normals`, the normal
// each bent normal bends away from): the horizontal pass averages bent minus normal, the
// vertical pass that average, then adds its pixel's normal and makes the sum unit length.
// Averaging the vectors themselves would mix the directions of a curved surface's pixels
// (on a small model, degrees more error than no blur). Background stays zero.
#define BLUR_FORMAT rgba16f
#define BlurValue vec4
#define BACKGROUND vec4(0.0)
#else
#define BLUR_FORMAT AO_IMAGE_FORMAT
#define BlurValue float
#define BACKGROUND 1.0
#endif

layout(set = 0, binding = 0, r32f) uniform readonly image2D linear_depth;
layout(set = 0, binding = 1, BLUR_FORMAT) uniform readonly image2D ao_in;
layout(set = 0, binding = 2, BLUR_FORMAT) uniform writeonly image2D ao_out;
#ifdef VKAO_BLUR_VECTORS
layout(set = 0, binding = 3, rgba16f) uniform readonly image2D normals;
#endif

layout(push_constant) uniform BlurConstants {
    uvec2 extent;
    uint radius;
    uint vertical;
    // The AO radius, world units.
    float world_radius;
    // The depth term's sharpness: the deviation tolerated is the above over this.
    float sharpness;
    // The artistic controls, read with CONTROLS: power, intensity, fade near and far.
    float power;
    float intensity;
    float fade_near;
    float fade_far;
} pc;

shared BlurValue span_ao[GROUP + 2u * MAX_RADIUS];

// The value at a pixel inside the image (for bent normals, the horizontal pass's is the
// bend).
BlurValue load_value(ivec2 pixel) {
#ifdef VKAO_BLUR_VECTORS
    vec4 value = imageLoad(ao_in, pixel);
    return pc.vertical != 0u ? value : value - imageLoad(normals, pixel);
#else
    return imageLoad(ao_in, pixel).r;
#endif
}
shared float span_depth[GROUP + 2u * MAX_RADIUS];

ivec2 pixel_at(int along, int across) {
    return pc.vertical != 0u ? ivec2(across, along) : ivec2(along, across);
}

// The first pixel of the group's span (its pixels and `radius` on each side).
int span_start() {
    return int(gl_WorkGroupID.x * GROUP) - int(pc.radius);
}

// Called by every thread of the group, before any return.
void load_span(int across, int length) {
    if (!SHARED_SPAN) {
        return;
    }
    uint span = GROUP + 2u * pc.radius;
    for (uint i = gl_LocalInvocationIndex; i < span; i += GROUP) {
        int along = span_start() + int(i);
        bool inside = along >= 0 && along < length;
        ivec2 pixel = pixel_at(along, across);
        span_depth[i] = inside ? imageLoad(linear_depth, pixel).r : 0.0;
        span_ao[i] = inside ? load_value(pixel) : BACKGROUND;
    }
    barrier();
}

// Linear depth at a pixel of the span (0 outside the image).
float depth_at(int along, int across, int length) {
    if (SHARED_SPAN) {
        return span_depth[along - span_start()];
    }
    bool inside = along >= 0 && along < length;
    return inside ? imageLoad(linear_depth, pixel_at(along, across)).r : 0.0;
}

// The unblurred value at a pixel of the span; outside the image any value (its weight is
// 0).
BlurValue ao_at(int along, int across, int length) {
    if (SHARED_SPAN) {
        return span_ao[along - span_start()];
    }
    return load_value(pixel_at(clamp(along, 0, length - 1), across));
}

// What the pass stores of the weighted mean `mean` at a pixel of linear depth `depth`.
#ifdef VKAO_BLUR_VECTORS
vec4 finish(vec4 mean, ivec2 pixel) {
    if (pc.vertical == 0u) {
        return mean;
    }
    vec3 bent = imageLoad(normals, pixel).xyz + mean.xyz;
    float len = length(bent);
    return vec4(len > 0.0 ? bent / len : vec3(0.0), 0.0);
}
#else
vec4 finish(float mean, float depth) {
    float result = clamp(mean, 0.0, 1.0);
    if (CONTROLS) {
        vec4 controls = vec4(pc.power, pc.intensity, pc.fade_near, pc.fade_far);
        result = apply_controls(result, depth, controls);
    }
    return ao_texel(result);
}
#endif

void main() {
    int length = int(pc.vertical != 0u ? pc.extent.y : pc.extent.x);
    int across = int(gl_WorkGroupID.y);
    load_span(across, length);
    int along = int(gl_WorkGroupID.x * GROUP + gl_LocalInvocationIndex);
    if (along >= length) {
        return;
    }
    float depth = depth_at(along, across, length);
#ifdef VKAO_BLUR_VECTORS
    vec4 result = vec4(0.0);
#else
    vec4 result = ao_texel(1.0);
#endif
    if (depth > 0.0) {
        float slope = surface_slope(
            depth, depth_at(along + 1, across, length), depth_at(along - 1, across, length));
        float sigma = max(0.5 * float(pc.radius), 0.5);
        float inv_tolerance = inverse_tolerance(depth, pc.world_radius, pc.sharpness);
        // exp(-o^2 / (2 sigma^2)) by its recurrence from the far end (each tap's factor over
        // the last is the last factor times a constant): two multiplications, not an exp.
        float step_ratio = exp(-1.0 / (sigma * sigma));
        float ratio = exp((2.0 * float(pc.radius) - 1.0) / (2.0 * sigma * sigma));
        float gaussian = exp(-float(pc.radius * pc.radius) / (2.0 * sigma * sigma));
        BlurValue sum = BlurValue(0.0);
        float weights = 0.0;
        // No branch in the loop: a background neighbour (depth 0) gets weight 0 by a select.
#ifdef VKAO_BLUR_VECTORS
        vec3 centre_normal = imageLoad(normals, pixel_at(along, across)).xyz;
#endif
        for (int offset = -int(pc.radius); offset <= int(pc.radius); ++offset) {
            float d = depth_at(along + offset, across, length);
            float deviation = abs(d - (depth + slope * float(offset)));
            float w = d > 0.0 ? gaussian * max(0.0, 1.0 - deviation * inv_tolerance) : 0.0;
#ifdef VKAO_BLUR_VECTORS
            // Across a crease depth stays continuous but the surface turns: bends from other
            // normals count less, cos^16 of the angle between them (0.37 at 20 degrees).
            ivec2 tap = pixel_at(clamp(along + offset, 0, length - 1), across);
            float c = max(dot(centre_normal, imageLoad(normals, tap).xyz), 0.0);
            float c2 = c * c;
            float c4 = c2 * c2;
            float c8 = c4 * c4;
            w *= c8 * c8;
#endif
            sum += w * ao_at(along + offset, across, length);
            weights += w;
            gaussian *= ratio;
            ratio *= step_ratio;
        }
        // The centre weighs 1 (to the recurrence's rounding; its normal's with itself is 1
        // too), so weights > 0.
#ifdef VKAO_BLUR_VECTORS
        result = finish(sum / weights, pixel_at(along, across));
#else
        result = finish(sum / weights, depth);
#endif
    }
    imageStore(ao_out, pixel_at(along, across), result);
}
