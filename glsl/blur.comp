#version 460
// One direction of the separable depth-aware (bilateral) blur.
//
// A workgroup of 64 threads covers 64 pixels of one row (or column) and loads that span plus
// `radius` pixels on each side into shared memory. Weights are a Gaussian in pixel distance
// times a depth term: the neighbour's depth is compared with the centre's depth extrapolated
// along the centre's own surface slope. The deviation at which the weight reaches zero is
// the smaller of 2% of the centre depth and a tenth of the AO radius: both scale with the
// scene, so the blur behaves the same at any scale, and the radius term keeps steps that are
// small against the distance but large against R (a kerb seen from afar) from blurring into
// each other. Background pixels neither give nor take AO (they stay exactly 1).

layout(local_size_x = 64) in;

const uint GROUP = 64u;
const uint MAX_RADIUS = 32u;
// Depth deviation (from the centre's plane) at which a neighbour's weight is zero, as a
// fraction of the centre depth and of the AO radius.
const float DEPTH_TOLERANCE = 0.02;
const float RADIUS_TOLERANCE = 0.1;

layout(set = 0, binding = 0) uniform sampler2D linear_depth;
layout(set = 0, binding = 1) uniform sampler2D ao_in;
layout(set = 0, binding = 2, r32f) uniform writeonly image2D ao_out;

layout(push_constant) uniform BlurConstants {
    uvec2 extent;
    uint radius;
    uint vertical;
    // The AO radius, world units.
    float world_radius;
} pc;

shared float span_ao[GROUP + 2u * MAX_RADIUS];
shared float span_depth[GROUP + 2u * MAX_RADIUS];

ivec2 pixel_at(int along, int across) {
    return pc.vertical != 0u ? ivec2(across, along) : ivec2(along, across);
}

void main() {
    int length = int(pc.vertical != 0u ? pc.extent.y : pc.extent.x);
    int across = int(gl_WorkGroupID.y);
    int start = int(gl_WorkGroupID.x * GROUP) - int(pc.radius);
    uint span = GROUP + 2u * pc.radius;
    for (uint i = gl_LocalInvocationIndex; i < span; i += GROUP) {
        int along = start + int(i);
        bool inside = along >= 0 && along < length;
        ivec2 pixel = pixel_at(along, across);
        span_depth[i] = inside ? texelFetch(linear_depth, pixel, 0).r : 0.0;
        span_ao[i] = inside ? texelFetch(ao_in, pixel, 0).r : 1.0;
    }
    barrier();

    int along = int(gl_WorkGroupID.x * GROUP + gl_LocalInvocationIndex);
    if (along >= length) {
        return;
    }
    int centre = int(gl_LocalInvocationIndex + pc.radius);
    float depth = span_depth[centre];
    if (!(depth > 0.0)) {
        imageStore(ao_out, pixel_at(along, across), vec4(1.0));
        return;
    }
    // The centre's slope along the axis: the smaller step, so it comes from its own surface.
    float ahead = span_depth[min(centre + 1, int(span) - 1)];
    float behind = span_depth[max(centre - 1, 0)];
    float df = ahead > 0.0 ? ahead - depth : 3.4e38;
    float db = behind > 0.0 ? depth - behind : 3.4e38;
    float slope = min(abs(df), abs(db)) >= 3.4e38 ? 0.0 : (abs(df) <= abs(db) ? df : db);

    float sigma = max(0.5 * float(pc.radius), 0.5);
    float tolerance = min(DEPTH_TOLERANCE * depth, RADIUS_TOLERANCE * pc.world_radius);
    float sum = 0.0;
    float weights = 0.0;
    for (int offset = -int(pc.radius); offset <= int(pc.radius); ++offset) {
        float d = span_depth[centre + offset];
        if (!(d > 0.0)) {
            continue;
        }
        float deviation = abs(d - (depth + slope * float(offset)));
        float w = exp(-float(offset * offset) / (2.0 * sigma * sigma))
                * max(0.0, 1.0 - deviation / tolerance);
        sum += w * span_ao[centre + offset];
        weights += w;
    }
    // The centre always weighs 1, so weights > 0.
    imageStore(ao_out, pixel_at(along, across), vec4(clamp(sum / weights, 0.0, 1.0)));
}
