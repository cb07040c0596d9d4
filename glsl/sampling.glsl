// Deterministic sample patterns: a 4x4 tiled per-pixel rotation, and low-discrepancy
// sequences for sample directions and distances.

#ifndef VKAO_SAMPLING_GLSL
#define VKAO_SAMPLING_GLSL

const float PI = 3.14159265358979;

// The 4x4 ordered-dither (Bayer) matrix, row by row
//     0  8  2 10
//    12  4 14  6
//     3 11  1  9
//    15  7 13  5
// at (x, y) mod 4, computed from the bits of x ^ y and y (bit-reversed interleave) instead
// of read from a table: a constant array indexed per pixel becomes a local array every
// invocation fills first on some drivers (lavapipe). Neighbouring pixels get values far
// apart, so the pattern's structure is high-frequency noise that a small blur removes.
uint bayer4(ivec2 pixel) {
    uint x = uint(pixel.x & 3);
    uint y = uint(pixel.y & 3);
    uint d = x ^ y;
    return ((d & 1u) << 3u) | ((y & 1u) << 2u) | (d & 2u) | ((y & 2u) >> 1u);
}

// The rotation by `angle` (radians, counter-clockwise): kernels turn their directions by
// one fixed rotation per step instead of a cos and sin each.
mat2 rotation_by(float angle) {
    float c = cos(angle);
    float s = sin(angle);
    return mat2(c, s, -s, c);
}

// The rotation angle of a pixel from the 4 x 4 pattern, turned by `noise` (in [0, 1)) of a
// whole turn: the frame's offset, so that over successive frames every pixel sees every
// direction, which an accumulation of frames then averages (noise 0 adds exactly nothing).
float pixel_rotation(ivec2 pixel, float noise) {
    return (float(bayer4(pixel)) + 0.5 + 16.0 * noise) * (2.0 * PI / 16.0);
}

// `value` in [0, 1) shifted by `noise` in [0, 1), wrapped into [0, 1) (noise 0 returns
// `value` exactly).
float shifted(float value, float noise) {
    return fract(value + noise);
}

// The base-2 radical inverse (van der Corput) of i, in [0, 1).
float radical_inverse2(uint i) {
    return float(bitfieldReverse(i)) * 2.3283064365386963e-10;
}

// The base-3 radical inverse of i, in [0, 1).
float radical_inverse3(uint i) {
    float result = 0.0;
    float scale = 1.0 / 3.0;
    while (i > 0u) {
        result += float(i % 3u) * scale;
        i /= 3u;
        scale /= 3.0;
    }
    return result;
}

#endif
