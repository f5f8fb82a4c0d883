// A segment row's ranges as RANGES keeps them and NEIGHBOURHOOD and SELECT
// read them, 16 bytes (a uvec4): the row's least and greatest sample as
// floats (.xy, as bits), and each of its spans' ranges as two 4-bit steps
// within the row's (.z spans 0-3, .w spans 4-7, a byte a span).
//
// A span's steps are rounded outwards, past a slack for the float
// arithmetic on both sides (steps_of, row_reaches), so the range they give
// holds the span's samples, never less: SELECT may keep a span that the
// surface does not cut, never drop one that it does. On the 256^3 sphere
// (RANGES's quads with) steps keep two thirds more points than exact span
// ranges would, on ch2 a quarter more, in 8 bytes a row rather than 64.
#ifndef VKISO_SPAN_STEPS_GLSL
#define VKISO_SPAN_STEPS_GLSL

const float kSteps = 15.0;
// Narrower rows keep every span at the whole row: a step of theirs could be
// flushed to zero on a device that flushes denormals.
const float kLeastWidth = 7.9e-31;  // (about 2^-100)

// The slack of a step's arithmetic over `row`: a few float roundings of its
// ends, which may be far larger than its width.
float step_slack(vec2 row) {
    return (abs(row.x) + abs(row.y)) * 9.5367431640625e-7 + (row.y - row.x) * 3.814697265625e-6;  // 2^-20, 2^-18
}

// Span range `span` (within row range `row`) as two 4-bit steps, a byte:
// the least rounded down, the greatest up, past the slack. A span with no
// point gets an empty range (15, 0).
uint steps_of(vec2 span, vec2 row, bool points) {
    if (!points) return 15u;
    const float width = row.y - row.x;
    if (!(width >= kLeastWidth)) return 15u << 4;  // a flat row, or one too narrow to step: the whole row
    const float slack = step_slack(row) / width * kSteps;
    const float low = floor((span.x - row.x) / width * kSteps - slack);
    const float high = ceil((span.y - row.x) / width * kSteps + slack);
    return uint(clamp(low, 0.0, kSteps)) | uint(clamp(high, 0.0, kSteps)) << 4;
}
// How far a row's spans must reach for the iso-value's margin
// [iso_low, iso_high]. A span's steps bound its samples: its least is at
// least row.x + low * step - slack and its greatest at most row.x + high *
// step + slack (step = the row's width / 15). So a span may hold a sample
// at most iso_high only where its low step is at most .x (-1: none is, 15:
// all are), and one at least iso_low only where its high step is at least
// .y (0: all are, 16: none is), with a 1/1024 step more for this
// arithmetic's own rounding. A row too narrow to step is every span's.
uvec2 row_reaches(vec2 row, float iso_low, float iso_high) {
    if (!(row.y - row.x >= kLeastWidth))  // every span is the row
        return uvec2(row.x <= iso_high ? 15u : uint(-1), row.y >= iso_low ? 0u : 16u);
    const float step = (row.y - row.x) / kSteps, slack = step_slack(row);
    const float below = (iso_high - row.x + slack) / step + 0.0009765625;
    const float above = (iso_low - row.x - slack) / step - 0.0009765625;
    return uvec2(int(floor(clamp(below, -1.0, kSteps))), int(ceil(clamp(above, 0.0, kSteps + 1.0))));
}
// Of four spans' steps in a word (a byte a span), bit 7 of each byte where
// the span's low step is at most `most` (in -1..15), or its high step at
// least `least` (in 0..16): bytes of 128 + a difference that cannot borrow
// from the next.
uvec2 reaches_down(uvec2 steps, uint most) {
    const uint at_most = (128u + most) * 0x01010101u;  // (128 - 1 where most is -1)
    return (uvec2(at_most) - (steps & 0x0f0f0f0fu)) & 0x80808080u;
}
uvec2 reaches_up(uvec2 steps, uint least) {
    return ((((steps >> 4) & 0x0f0f0f0fu) | 0x80808080u) - uvec2(least * 0x01010101u)) & 0x80808080u;
}
// Bit 7 of byte s of the two words as bit s.
uint span_bits(uvec2 bytes) {
    uint bits = 0u;
    for (int s = 0; s < VKISO_SEGMENT_SPANS; ++s) bits |= (((s < 4 ? bytes.x : bytes.y) >> (8 * (s & 3) + 7)) & 1u) << s;
    return bits;
}

#endif
