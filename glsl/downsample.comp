#version 460
// Linear depth at half width and height for half-resolution AO: each half pixel takes the
// nearest geometry of the 2 x 2 full pixels it covers (clamped at an odd edge), never an
// average, which would invent geometry between a silhouette and what lies behind it. The
// nearest keeps thin foreground in front of other geometry, and on a plane it is always the
// same corner, so the half-size depth stays a plane. A block that shows background anywhere
// is background: at a silhouette against the sky the nearest of the block's remaining
// pixels is another corner than on the surface beside it, a kink that hbao and gtao saw as
// a horizon (open floor 0.027 and 0.008 below 1 along the sky; dropping those blocks costs
// 0.0013 of RMSE on the Wuson model at 320 x 180 and nothing on courtyard, boxes and
// 2CylinderEngine).
// The price: a feature two pixels thin or less against the sky is background at half
// resolution, and the upsample gives it 1. (Keeping such blocks where no block of geometry
// alone lies beside them was measured and not kept: it left kinks along slanted silhouettes,
// hbao 0.013 and hemi 0.059 below 1 on the same floor, and gained nothing on Wuson.) (A
// checkerboard, one diagonal's pixels in turn, makes a plane a zigzag that occludes itself:
// 0.30 RMSE against 0.04 for gtao on the courtyard, docs/optimisation-log.md, "Half
// resolution: nearest of four, not a checkerboard".)

layout(local_size_x = RESAMPLE_GROUP, local_size_y = RESAMPLE_GROUP) in;

layout(set = 0, binding = 0, r32f) uniform readonly image2D full_depth;
layout(set = 0, binding = 1, r32f) uniform writeonly image2D half_depth;

layout(push_constant) uniform DownsampleConstants {
    // The full-resolution image's size; the half image's is half of it, rounded up.
    uvec2 full_extent;
    uvec2 half_extent;
} pc;

float depth_at(ivec2 pixel) {
    return imageLoad(full_depth, min(pixel, ivec2(pc.full_extent) - 1)).r;
}

void main() {
    ivec2 pixel = ivec2(gl_GlobalInvocationID.xy);
    if (any(greaterThanEqual(pixel, ivec2(pc.half_extent)))) {
        return;
    }
    // Background is 0: the nearest geometry is the smallest positive depth, and a block
    // that shows background anywhere is background.
    float depth = 3.4e38;
    for (int i = 0; i < 4; ++i) {
        float d = depth_at(2 * pixel + ivec2(i & 1, i >> 1));
        depth = d > 0.0 ? min(depth, d) : 0.0;
    }
    imageStore(half_depth, pixel, vec4(depth < 3.4e38 ? depth : 0.0));
}
