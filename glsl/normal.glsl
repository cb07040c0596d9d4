// Normals and depth slopes reconstructed from linear depth.
//
// On each axis the neighbour with the smaller depth step is used, so that a pixel next to a
// silhouette takes its derivative from its own surface and the normal does not bend.
// Includes the headers it uses (each has an include guard).

#ifndef VKAO_NORMAL_GLSL
#define VKAO_NORMAL_GLSL

#include "depth_tile.glsl"
#include "view.glsl"

// The neighbours a pixel's surface is measured from: on each axis the side (+1 or -1) of
// the neighbour on the same surface, and the depth difference to it as a slope per pixel
// along +axis. An axis with no usable neighbour of its own (a corner of a silhouette against
// the sky: both neighbours background) takes the difference along it at the other axis's
// neighbour instead, whose offset along that other axis is `across` (0: the pixel's own
// difference); with none there either, the side is +1 and the slope 0 (a surface facing the
// camera on that axis).
struct SurfaceSlope {
    vec2 side;
    vec2 slope;
    vec2 across;
};

// One axis of SurfaceSlope: the smaller of the forward and backward differences (a
// background neighbour never wins); false when neither neighbour is usable.
bool surface_depth_step(ivec2 pixel, ivec2 step, float depth, uvec2 extent,
                        out float side, out float slope) {
    float forward = tile_depth(pixel + step, extent);
    float backward = tile_depth(pixel - step, extent);
    float df = forward > 0.0 ? forward - depth : 3.4e38;
    float db = backward > 0.0 ? depth - backward : 3.4e38;
    bool none = abs(df) >= 3.4e38 && abs(db) >= 3.4e38;
    side = none || abs(df) <= abs(db) ? 1.0 : -1.0;
    slope = none ? 0.0 : (side > 0.0 ? df : db);
    return !none;
}

// The surface's neighbours along x and y.
SurfaceSlope depth_slope(ivec2 pixel, float depth, uvec2 extent) {
    SurfaceSlope s;
    s.across = vec2(0.0);
    bool x = surface_depth_step(pixel, ivec2(1, 0), depth, extent, s.side.x, s.slope.x);
    bool y = surface_depth_step(pixel, ivec2(0, 1), depth, extent, s.side.y, s.slope.y);
    if (x && !y) {
        ivec2 beside = pixel + ivec2(int(s.side.x), 0);
        float at = depth + s.side.x * s.slope.x;
        if (surface_depth_step(beside, ivec2(0, 1), at, extent, s.side.y, s.slope.y)) {
            s.across.y = s.side.x;
        }
    } else if (y && !x) {
        ivec2 beside = pixel + ivec2(0, int(s.side.y));
        float at = depth + s.side.y * s.slope.y;
        if (surface_depth_step(beside, ivec2(1, 0), at, extent, s.side.x, s.slope.x)) {
            s.across.x = s.side.y;
        }
    }
    return s;
}

// The view-space normal of the surface at a pixel, facing the camera, from the view points
// of the two chosen neighbours themselves: exact for a plane whichever side each lies on
// (extrapolating a backward difference forwards would not be, since linear depth is not
// linear in screen space; at grazing angles that tilted the normal by a sector or more).
vec3 reconstruct_normal(ivec2 pixel, float depth, SurfaceSlope surface, vec3 position,
                        vec2 extent, Frustum frustum) {
    vec2 centre = vec2(pixel) + 0.5;
    vec2 side = surface.side;
    vec2 step_depth = depth + side * surface.slope;
    vec3 tx;
    vec3 ty;
    if (surface.across == vec2(0.0)) {
        vec3 px = view_position(centre + vec2(side.x, 0.0), step_depth.x, extent, frustum);
        vec3 py = view_position(centre + vec2(0.0, side.y), step_depth.y, extent, frustum);
        tx = (px - position) * side.x;
        ty = (py - position) * side.y;
    } else {
        // One axis's difference is taken at the other axis's neighbour.
        vec2 across = surface.across;
        vec2 bx = centre + vec2(0.0, across.x);
        vec2 by = centre + vec2(across.y, 0.0);
        float dx = depth + across.x * surface.slope.y;
        float dy = depth + across.y * surface.slope.x;
        vec3 ox = view_position(bx, dx, extent, frustum);
        vec3 oy = view_position(by, dy, extent, frustum);
        vec3 px = view_position(bx + vec2(side.x, 0.0), dx + side.x * surface.slope.x, extent,
                                frustum);
        vec3 py = view_position(by + vec2(0.0, side.y), dy + side.y * surface.slope.y, extent,
                                frustum);
        tx = (px - ox) * side.x;
        ty = (py - oy) * side.y;
    }
    vec3 n = cross(tx, ty);
    float len = length(n);
    // A degenerate cross product (no usable neighbours): face the camera.
    vec3 eye = towards_eye(position);
    if (!(len > 0.0) || isinf(len)) {
        return eye;
    }
    n /= len;
    return dot(n, eye) < 0.0 ? -n : n;
}

#endif
