// The format of vkao's AO images (the kernels' result and the blur's temporary): R16F, half
// the memory and bandwidth of R32F. Each value is rounded to the nearest half float before it
// is stored, so that the result does not depend on how a device converts on store (lavapipe
// truncates, which would darken every pixel by up to a unit in the last place and, over the
// kernel, blur and output stores, move the output by more than 1/1024). Rounded, the output
// stays within 3/4 of 1/1024 of R32F intermediates (BENCHMARKS.md). The format qualifier
// must match src/chain.rs's AO_FORMAT.

#ifndef VKAO_AO_FORMAT_GLSL
#define VKAO_AO_FORMAT_GLSL

#define AO_IMAGE_FORMAT r16f

// `v` rounded to the nearest half float (packHalf2x16 rounds to nearest), which the store
// then keeps exactly.
vec4 ao_texel(float v) {
    return vec4(unpackHalf2x16(packHalf2x16(vec2(v, 0.0))).x);
}

#endif
