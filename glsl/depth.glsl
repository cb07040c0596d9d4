// Depth-buffer conventions shared by every kernel that reads the prepass depth.
//
// A perspective projection stores d = c0 + c1 / L for a point at linear view depth L > 0
// (see src/view/projection.rs), so L = c1 / (d - c0); an orthographic one d = c0 + c1 L, so
// L = (d - c0) / c1. The cleared value (1 for standard Z, 0 for reversed Z) marks background
// pixels, which read as linear depth 0.

#ifndef VKAO_DEPTH_GLSL
#define VKAO_DEPTH_GLSL

struct DepthConvention {
    float c0;
    float c1;
    float background;
    bool orthographic;
};

// Linear view depth of a stored depth value, or 0 for background. Never NaN or infinite:
// a stored value outside [0, 1] (or NaN), or one that would linearise to a non-positive or
// non-finite depth, is background too.
float linear_depth(DepthConvention conv, float d) {
    if (!(d >= 0.0 && d <= 1.0) || d == conv.background) {
        return 0.0;
    }
    float denom = d - conv.c0;
    float depth = conv.orthographic ? denom / conv.c1 : conv.c1 / denom;
    bool valid = (conv.orthographic || denom != 0.0) && depth > 0.0 && !isinf(depth)
              && !isnan(depth);
    return valid ? depth : 0.0;
}

#endif
