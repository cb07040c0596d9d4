// The shared-memory depth tile every AO kernel reads through.
//
// A workgroup of TILE_GROUP x TILE_GROUP threads loads the linear depth of its pixels plus
// an apron of TILE_APRON pixels on each side into shared memory, once, with one barrier.
// tile_depth() reads from the tile when the pixel lies in it and falls back to an image
// load otherwise. With USE_TILE false every read is an image load: the direct-fetch
// variant, faster on CPU devices; both give identical values.
//
// The including kernel declares `linear_depth` (a readonly r32f storage image of linear
// depth, 0 = background) and the push constants' `origin` (where its dispatch starts)
// before including this file; the functions take the image's extent as an argument.

#ifndef VKAO_DEPTH_TILE_GLSL
#define VKAO_DEPTH_TILE_GLSL

layout(constant_id = SPEC_TILE_GROUP) const uint TILE_GROUP = 8;
layout(constant_id = SPEC_TILE_APRON) const uint TILE_APRON = 2;
layout(constant_id = SPEC_USE_TILE) const bool USE_TILE = true;
// Background pixels return 1 at once. false only in the measurement variant that shows what
// the skip saves: background then runs the whole kernel at a stand-in depth (4 R), and the
// result is still 1.
layout(constant_id = SPEC_SKIP_EMPTY) const bool SKIP_EMPTY = true;

// The depth a kernel shades a pixel at: its own, or for background in the measurement
// variant the stand-in; 0 means return 1 at once.
float shading_depth(float depth, float radius) {
    return (depth > 0.0 || SKIP_EMPTY) ? depth : 4.0 * radius;
}

// The visibility to store: for a background pixel of the measurement variant, 1 (the
// radius test keeps the compiler from discarding the work it measures).
float stored_visibility(float depth, float visibility, float radius) {
    return (depth > 0.0 || radius < 0.0) ? visibility : 1.0;
}

layout(local_size_x_id = SPEC_TILE_GROUP, local_size_y_id = SPEC_TILE_GROUP) in;

const uint TILE_SIDE = TILE_GROUP + 2u * TILE_APRON;
shared float tile[TILE_SIDE * TILE_SIDE];

ivec2 tile_origin() {
    return ivec2(gl_WorkGroupID.xy * TILE_GROUP) + pc.origin - ivec2(TILE_APRON);
}

// Linear depth at an integer pixel straight from the image; 0 outside the image.
float fetch_depth(ivec2 pixel, uvec2 extent) {
    if (any(lessThan(pixel, ivec2(0))) || any(greaterThanEqual(pixel, ivec2(extent)))) {
        return 0.0;
    }
    return imageLoad(linear_depth, pixel).r;
}

// Called by every thread of the workgroup, before any return.
void load_depth_tile(uvec2 extent) {
    if (!USE_TILE) {
        return;
    }
    ivec2 origin = tile_origin();
    uint threads = TILE_GROUP * TILE_GROUP;
    for (uint i = gl_LocalInvocationIndex; i < TILE_SIDE * TILE_SIDE; i += threads) {
        ivec2 offset = ivec2(i % TILE_SIDE, i / TILE_SIDE);
        tile[i] = fetch_depth(origin + offset, extent);
    }
    barrier();
}

// tile_depth() of a pixel the caller has already found inside the image.
float tile_depth_inside(ivec2 pixel) {
    if (USE_TILE) {
        ivec2 local = pixel - tile_origin();
        if (all(greaterThanEqual(local, ivec2(0))) && all(lessThan(local, ivec2(TILE_SIDE)))) {
            return tile[uint(local.y) * TILE_SIDE + uint(local.x)];
        }
    }
    return imageLoad(linear_depth, pixel).r;
}

// Linear depth at any pixel: from the tile when it holds the pixel; 0 outside the image
// (as the tile holds there).
float tile_depth(ivec2 pixel, uvec2 extent) {
    if (any(lessThan(pixel, ivec2(0))) || any(greaterThanEqual(pixel, ivec2(extent)))) {
        return 0.0;
    }
    return tile_depth_inside(pixel);
}

#endif
