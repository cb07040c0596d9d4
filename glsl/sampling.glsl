// Deterministic sample patterns: a 4x4 tiled per-pixel rotation, and low-discrepancy
// sequences for sample directions and distances.

#ifndef VKAO_SAMPLING_GLSL
#define VKAO_SAMPLING_GLSL

const float PI = 3.14159265358979;

// A 4x4 ordered-dither (Bayer) matrix: neighbouring pixels get rotations far apart, so the
// pattern's structure is high-frequency noise that a small blur removes.
const float ROTATION_PATTERN[16] = float[16](
    0.0, 8.0, 2.0, 10.0,
    12.0, 4.0, 14.0, 6.0,
    3.0, 11.0, 1.0, 9.0,
    15.0, 7.0, 13.0, 5.0);

// The rotation angle of a pixel, in [0, 2 pi).
float pixel_rotation(ivec2 pixel) {
    uint index = uint(pixel.y & 3) * 4u + uint(pixel.x & 3);
    return (ROTATION_PATTERN[index] + 0.5) * (2.0 * PI / 16.0);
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
