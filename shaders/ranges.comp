#version 460
// RANGES, the first half of the min/max structure (the paper's "speed up"
// of the active-cell search), once per volume whatever the iso-value: for
// each segment of each sample row, the least and greatest sample from
// kNearSampleLow before it to kNearSampleHigh past its last point (so the
// neighbourhood's x-extent is in it already), read as every other pass
// reads them (sample_value), and of each of its spans, as steps within the
// row's (span_steps.glsl), which SELECT reads over a segment's
// neighbourhood rows where the segment may hold surface.
//
// One invocation per segment, in a plain loop: no barrier, which llvmpipe
// pays for dearly, and neighbouring lanes still read neighbouring segments.
// Where the samples are texels, a fetch reads a block of 4 to 16 of them
// (llvmpipe gathers a fetch's lanes, so the fetches are what costs).
#extension GL_GOOGLE_include_directive : require
#include "lattice.glsl"
#include "span_steps.glsl"
#include "vkiso/tables.glsl"

layout(local_size_x = VKISO_POINT_GROUP) in;

#define kInf uintBitsToFloat(0x7f800000u)
vec2 merged(vec2 a, vec2 b) { return vec2(min(a.x, b.x), max(a.y, b.y)); }

// A span's reach, in samples after its first: from kNearSampleLow before its
// first point to kNearSampleHigh past its last.
const int kReach = VKISO_SPAN - 1 + kNearSampleHigh - kNearSampleLow;

// Where the samples are texels: the segment's samples in quads (four
// consecutive samples of the binding, aligned to four), each read once.
// A span's range is that of the quads its reach overlaps, so it may take
// in up to three samples more on either side (of its own row only): wider,
// never narrower. The quads come from as few blocks as hold them, 16 bytes
// a fetch (llvmpipe gathers a fetch's lanes, so the fetches are what
// costs), and the spans take them at indices known when the loops unroll.
const int kQuad = 4;
const int kQuadsPerBlock = int(kSamplesPerWord);  // 1 (f32), 2 (16-bit), 4 (8-bit)
const int kWordsPerQuad = 4 / kQuadsPerBlock;
const int kQuadsPerSpan = VKISO_SPAN / kQuad;
const int kSegmentQuads = (VKISO_SEGMENT_SPANS - 1) * kQuadsPerSpan + (kQuad - 1 + kReach) / kQuad + 1;
const int kMostBlocks = kSegmentQuads;  // (f32's: a quad a block)
const int kBlocks = (kQuadsPerBlock - 1 + kSegmentQuads + kQuadsPerBlock - 1) / kQuadsPerBlock;

// Quad k of the segment's (the first is the quad of sample q0 * 4), from
// the fetched blocks `blocks` (the first holds quad q0 - r): the least and
// greatest of its samples with a global index in [g0, g1].
vec2 quad_range(uvec4 blocks[kMostBlocks], int k, int r, int q0, int g0, int g1) {
    vec2 range = vec2(kInf, -kInf);
    for (int w = 0; w < kWordsPerQuad; ++w) {
        uint word = 0u;
        for (int j = 0; j < kQuadsPerBlock; ++j) {  // (at r's place in the blocks: a select)
            const int at = (j + k) * kWordsPerQuad + w;
            if (j == r) word = blocks[at / 4][at % 4];
        }
        for (uint i = 0u; i < kSamplesPerWord; ++i) {
            const int g = (q0 + k) * kQuad + w * int(kSamplesPerWord) + int(i);
            const float v = sample_from_bits(word_sample_bits(word, i));
            if (g >= g0 && g <= g1) range = merged(range, vec2(v));
        }
    }
    return range;
}

// The least and greatest sample of row `row`'s x in [first, last], read as storage.
vec2 row_range(uint row, int first, int last) {
    vec2 r = vec2(kInf, -kInf);
    for (int x = first; x <= last; ++x) r = merged(r, vec2(sample_value(uint(x) + pc.nx * row)));
    return r;
}

void main() {
    const uint segment = group_index() * VKISO_POINT_GROUP + gl_LocalInvocationID.x;
    const uint segments = (pc.sample_end - pc.sample_begin) * pc.ny * pc.segments;
    if (segment >= segments) return;
    const uint row = segment / pc.segments;
    const int x0 = int(segment - row * pc.segments) * VKISO_SEGMENT;
    const int last_x = min(x0 + VKISO_SEGMENT - 1 + kNearSampleHigh, int(pc.nx) - 1);
    // Each span's range, and the row's, which is theirs together.
    vec2 whole = vec2(kInf, -kInf);
    vec2 spans[VKISO_SEGMENT_SPANS];
    if (SAMPLE_TEXELS != 0) {
        // The row's samples [g0, g1] of the binding; the quads from that of
        // the first span's first sample of reach, q0, on.
        const int g = int(pc.sample_offset + pc.nx * row) + x0;  // the segment's first point
        const int g0 = g + max(kNearSampleLow, -x0), g1 = g + last_x - x0;
        const int reach0 = g + kNearSampleLow;
        const int q0 = (reach0 >= 0 ? reach0 : reach0 - kQuad + 1) / kQuad;  // (rounded down)
        const int a = reach0 - q0 * kQuad;  // where the reach begins in the first quad
        const int b0 = (q0 >= 0 ? q0 : q0 - kQuadsPerBlock + 1) / kQuadsPerBlock;
        const int r = q0 - b0 * kQuadsPerBlock;
        const int last_block = textureSize(sample_blocks) - 1;
        uvec4 blocks[kMostBlocks];
        for (int i = 0; i < kMostBlocks; ++i) blocks[i] = i < kBlocks ? texelFetch(sample_blocks, clamp(b0 + i, 0, last_block)) : uvec4(0u);
        // A span's quads: kQuadsPerSpan from its first on, and one more where
        // its reach ends in the next.
        const bool one_more = (a + kReach) / kQuad > (kQuad - 1 + kReach) / kQuad - 1;
        vec2 q[kSegmentQuads];
        for (int k = 0; k < kSegmentQuads; ++k) q[k] = quad_range(blocks, k, r, q0, g0, g1);
        for (int s = 0; s < VKISO_SEGMENT_SPANS; ++s) {
            const int k = s * kQuadsPerSpan;
            vec2 span = vec2(kInf, -kInf);
            for (int i = 0; i < (kQuad - 1 + kReach) / kQuad; ++i) span = merged(span, q[k + i]);
            if (one_more) span = merged(span, q[k + (kQuad - 1 + kReach) / kQuad]);
            spans[s] = span;
        }
    } else {
        for (int s = 0; s < VKISO_SEGMENT_SPANS; ++s) {
            const int x = x0 + s * VKISO_SPAN;
            spans[s] = x < int(pc.nx) ? row_range(row, max(x + kNearSampleLow, 0), min(x + VKISO_SPAN - 1 + kNearSampleHigh, int(pc.nx) - 1))
                                      : vec2(kInf, -kInf);
        }
    }
    for (int s = 0; s < VKISO_SEGMENT_SPANS; ++s)
        if (x0 + s * VKISO_SPAN < int(pc.nx)) whole = merged(whole, spans[s]);
    uvec2 steps = uvec2(0u);
    for (int s = 0; s < VKISO_SEGMENT_SPANS; ++s) {
        const uint byte = steps_of(spans[s], whole, x0 + s * VKISO_SPAN < int(pc.nx)) << (8 * (s & 3));
        if (s < 4) steps.x |= byte; else steps.y |= byte;
    }
    ranges[segment] = uvec4(floatBitsToUint(whole), steps);
}
