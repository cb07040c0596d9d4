#version 460
// Temporal accumulation: each pixel's AO of this frame averaged with its history, found by
// reprojecting the pixel's view point into the previous frame's view. A pixel whose
// reprojection leaves the screen, lands on background, or finds a depth there that does not
// match its own (disocclusion) starts again from this frame alone; otherwise its count grows
// by one up to max_frames and the new value weighs 1 / count, so a new pixel converges as
// fast as a first frame and a settled one averages the last max_frames frames' worth.
//
// The history (a vec4 a pixel in a storage buffer, ping-ponged between two buffers by the
// chain) holds per pixel the accumulated k_A, its count and the pixel's linear depth, which
// the next frame's disocclusion test compares with. Buffers rather than RGBA32F images: on
// lavapipe one RGBA32F image store costs more than the rest of the pass.
//
// Built with VKAO_WEIGHTED (for gtao, whose kernel writes each pixel's k_A with its weight,
// gtao.comp), the frames are weighted: the history's w holds the mean weight, numerator
// (k_A times weight) and denominator are averaged apart, and k_A is their ratio. (The
// denoise after accumulation is the separable blur, which does not weight, so the weight
// image is only read.) A pixel of k_A 1 stays exactly 1 (the numerator is then the
// denominator, operation for operation).
#include "ao_format.glsl"
#include "view.glsl"

layout(local_size_x = TEMPORAL_GROUP, local_size_y = TEMPORAL_GROUP) in;

layout(set = 0, binding = 0, r32f) uniform readonly image2D linear_depth;
layout(set = 0, binding = 1, AO_IMAGE_FORMAT) uniform image2D ao;
layout(std430, set = 0, binding = 2) readonly buffer HistoryIn {
    vec4 history_in[];
};
layout(std430, set = 0, binding = 3) writeonly buffer HistoryOut {
    vec4 history_out[];
};

#ifdef VKAO_WEIGHTED
// This frame's k_A and weight (ao_format.glsl).
layout(set = 0, binding = 4, r32f) uniform readonly image2D weight_image;
#define MOTION_VECTOR_BINDING 5
#else
#define MOTION_VECTOR_BINDING 4
#endif

#ifdef VKAO_MOTION_VECTORS
// The host's motion vectors: where each pixel's surface was in the previous frame, as an
// offset that motion_scale turns into pixels (previous = pixel centre + offset * scale).
layout(set = 0, binding = MOTION_VECTOR_BINDING) uniform sampler2D motion_vectors;
#endif

layout(push_constant) uniform TemporalConstants {
    // From this frame's view space to the previous frame's.
    mat4 previous_from_current;
    uvec2 extent;
    vec2 proj_scale;
    vec2 previous_proj_scale;
    // With motion vectors: what turns a texel's xy into pixels.
    vec2 motion_scale;
    // The most frames a pixel averages.
    float max_frames;
    // 0: the history is not used (the first frame, or after a reset).
    uint history_valid;
    // The largest relative difference between the reprojected depth and the depth the
    // history holds there for which it is the same surface.
    float depth_tolerance;
} pc;

void main() {
    ivec2 pixel = ivec2(gl_GlobalInvocationID.xy);
    if (any(greaterThanEqual(pixel, ivec2(pc.extent)))) {
        return;
    }
    uint index = uint(pixel.y) * pc.extent.x + uint(pixel.x);
    float depth = imageLoad(linear_depth, pixel).r;
    float current = imageLoad(ao, pixel).r;
    if (!(depth > 0.0)) {
        // Background: nothing to accumulate.
        history_out[index] = vec4(1.0, 0.0, 0.0, 0.0);
        return;
    }
    vec2 extent = vec2(pc.extent);
#ifdef VKAO_MOTION_VECTORS
    // Where the host says the surface was; its depth then is taken as now (the tolerance
    // covers what a frame's motion changes it by).
    vec2 at = vec2(pixel) + 0.5 + texelFetch(motion_vectors, pixel, 0).xy * pc.motion_scale;
    float previous_depth = depth;
#else
    vec3 view = view_position(vec2(pixel) + 0.5, depth, extent, pc.proj_scale);
    vec3 previous = (pc.previous_from_current * vec4(view, 1.0)).xyz;
    float previous_depth = -previous.z;
    vec2 at = project_to_pixel(previous, extent, pc.previous_proj_scale);
#endif
    bool on_screen = previous_depth > 0.0 && all(greaterThanEqual(at, vec2(0.0)))
                  && all(lessThan(at, extent));
    // Bilinear over the four history pixels around the point, each kept only if it holds
    // the same surface (its depth matches where this pixel's point was, within the relative
    // tolerance): nearest-pixel reads would shift the history by up to half a pixel every
    // frame of a moving camera, a random walk that smears contact shadows.
    vec2 corner = at - 0.5;
    ivec2 base = ivec2(floor(corner));
    vec2 f = corner - vec2(base);
    float weight = 0.0;
    float history_ao = 0.0;
    float history_count = 1e9;
#ifdef VKAO_WEIGHTED
    float history_weight = 0.0;
#endif
    for (int t = 0; t < 4; ++t) {
        ivec2 offset = ivec2(t & 1, t >> 1);
        ivec2 tap = clamp(base + offset, ivec2(0), ivec2(pc.extent) - 1);
        vec4 h = history_in[tap.y * int(pc.extent.x) + tap.x];
        bool same = h.y >= 1.0 && h.z > 0.0
                 && abs(h.z - previous_depth) <= pc.depth_tolerance * previous_depth;
        float w = (offset.x == 1 ? f.x : 1.0 - f.x) * (offset.y == 1 ? f.y : 1.0 - f.y);
        w = same ? w : 0.0;
        weight += w;
#ifdef VKAO_WEIGHTED
        float ww = w * h.w;
        history_weight += ww;
        history_ao += ww * h.x;
#else
        history_ao += w * h.x;
#endif
        history_count = same ? min(history_count, h.y) : history_count;
    }
    // Half the footprint must be the same surface, or the pixel starts again.
    bool valid = pc.history_valid != 0u && on_screen && weight >= 0.5;
    // Each frame's bilinear read blurs the history a little where the camera moves: a pixel
    // that moved by v pixels keeps at most max_frames / (1 + |v|) frames, so a still pixel
    // averages all of them and a fast-moving one stays sharp.
    float moved = length(at - (vec2(pixel) + 0.5));
    float most = max(2.0, pc.max_frames / (1.0 + moved));
    float count = valid ? min(history_count + 1.0, most) : 1.0;
#ifdef VKAO_WEIGHTED
    // Numerator and denominator, each averaged over the frames as k_A is without weights.
    float current_weight = weighted_value(imageLoad(weight_image, pixel).r).y;
    // A pixel starting again is this frame exactly, as without weights.
    float accumulated = current;
    float denominator = current_weight;
    if (valid) {
        float a = 1.0 / count;
        denominator = mix(history_weight / weight, current_weight, a);
        float numerator = mix(history_ao / weight, current * current_weight, a);
        accumulated = denominator > 0.0 ? numerator / denominator : current;
    }
    history_out[index] = vec4(accumulated, count, depth, denominator);
#else
    float accumulated = valid ? mix(history_ao / weight, current, 1.0 / count) : current;
    history_out[index] = vec4(accumulated, count, depth, 0.0);
#endif
    imageStore(ao, pixel, ao_texel(accumulated));
}
