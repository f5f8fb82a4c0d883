// A span's range as RANGES keeps it and SELECT reads it: one word, the
// least sample as a 16-bit code in the low half and the greatest in the
// high. A code is the float's bits made to order as unsigned integers
// (negatives flipped, zeros made one), then cut to 16 bits: rounded down
// for a least sample, up for a greatest, so a code range holds its samples
// whatever the type, and comparing codes never needs a float's rounding.
// 16 bits keep a float's sign, exponent and 7 bits of mantissa: a span of
// the sphere's distances or of ch2's bytes is as active by its codes as
// by its samples, to a few points in a thousand.
#ifndef VKISO_SPAN_CODES_GLSL
#define VKISO_SPAN_CODES_GLSL

uint ordered_bits(float v) {
    const uint bits = v == 0.0 ? 0u : floatBitsToUint(v);
    return (bits & 0x80000000u) != 0u ? ~bits : bits | 0x80000000u;
}
uint code_below(float v) { return ordered_bits(v) >> 16; }
uint code_above(float v) {
    const uint b = ordered_bits(v);
    return min((b >> 16) + ((b & 0xffffu) != 0u ? 1u : 0u), 0xffffu);
}
uint span_code(float low, float high) { return code_below(low) | code_above(high) << 16; }
// A span with no point (past the end of its row): no iso-value is inside it.
const uint kNoSpan = 0xffffu;

// Of a span's code word, whether it may hold the iso-value's codes.
bool span_may_hold(uint word, uint iso_below, uint iso_above) {
    return (word >> 16) >= iso_below && (word & 0xffffu) <= iso_above;
}

#endif
