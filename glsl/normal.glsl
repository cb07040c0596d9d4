// Normals and depth slopes reconstructed from linear depth.
//
// On each axis the neighbour with the smaller depth step is used, so that a pixel next to a
// silhouette takes its derivative from its own surface and the normal does not bend.
// Requires depth_tile.glsl and view.glsl.

#ifndef VKAO_NORMAL_GLSL
#define VKAO_NORMAL_GLSL

// The depth difference to the neighbour on the same surface along `step`: the smaller of
// the forward and backward differences (a background neighbour never wins).
float surface_depth_step(ivec2 pixel, ivec2 step, float depth, uvec2 extent) {
    float forward = tile_depth(pixel + step, extent);
    float backward = tile_depth(pixel - step, extent);
    float df = forward > 0.0 ? forward - depth : 3.4e38;
    float db = backward > 0.0 ? depth - backward : 3.4e38;
    if (abs(df) >= 3.4e38 && abs(db) >= 3.4e38) {
        return 0.0;
    }
    return abs(df) <= abs(db) ? df : db;
}

// Linear-depth slopes per pixel along x and y.
vec2 depth_slope(ivec2 pixel, float depth, uvec2 extent) {
    return vec2(surface_depth_step(pixel, ivec2(1, 0), depth, extent),
                surface_depth_step(pixel, ivec2(0, 1), depth, extent));
}

// The view-space normal of the surface at a pixel, facing the camera.
vec3 reconstruct_normal(ivec2 pixel, float depth, vec2 slope, vec3 position,
                        vec2 extent, vec2 proj_scale) {
    vec2 centre = vec2(pixel) + 0.5;
    vec3 px = view_position(centre + vec2(1.0, 0.0), depth + slope.x, extent, proj_scale);
    vec3 py = view_position(centre + vec2(0.0, 1.0), depth + slope.y, extent, proj_scale);
    vec3 n = cross(px - position, py - position);
    float len = length(n);
    // A degenerate cross product (no usable neighbours): face the camera.
    vec3 towards_eye = -position / max(length(position), 1e-30);
    if (!(len > 0.0) || isinf(len)) {
        return towards_eye;
    }
    n /= len;
    return dot(n, towards_eye) < 0.0 ? -n : n;
}

#endif
