// DICOM (PS3.3 C.7.6.2 Image Plane, C.7.6.3 Image Pixel; issue 28) through
// GDCM: a series of single-frame files in one folder, or one enhanced
// multi-frame file (PerFrameFunctionalGroupsSequence), in implicit or
// explicit little endian, explicit big endian, RLE, JPEG (lossless and
// baseline), JPEG-LS or JPEG 2000 (deflated data sets are refused).
//
// - The files: a folder, or any file of the series (its folder's files with
//   the same SeriesInstanceUID are read). Several series in a folder need a
//   series UID (--series); without one they are refused, listing them.
// - Slices are sorted by ImagePositionPatient along the normal of
//   ImageOrientationPatient (row x column), never by file name or
//   InstanceNumber. Two slices at one position, a missing slice or an uneven
//   gap (a step more than 1% off the smallest, or a step that also moves
//   within the plane unlike the others) are refused, naming the positions.
// - World frame: DICOM's patient coordinates are LPS; vkiso's are RAS (x and
//   y negated). Index axis 0 steps along the row direction by PixelSpacing[1]
//   (the column spacing), axis 1 along the column direction by
//   PixelSpacing[0], axis 2 from the first sorted slice to the next (the mean
//   step, so a gantry tilt is a sheared frame); the origin is the first
//   slice's ImagePositionPatient. Then world_frame.hpp's rule.
// - Samples: MONOCHROME1/2, one sample per pixel, 8, 16 or 32 bits allocated
//   (PixelRepresentation gives the sign); bits above BitsStored are cleared
//   (or sign-extended). RescaleSlope/RescaleIntercept, applied exactly: none
//   (identity), the stored type is kept (u32/i32 become f32); one integer
//   slope and intercept for the whole series under which every value the
//   stored bits can hold is an i16 (or else a u16): that type, computed in
//   integers; anything else (a fractional slope, a range beyond 16 bits,
//   slopes that differ between slices): f32, each slice with its own slope
//   and intercept (convert_samples). The choice is made from the headers
//   alone, so that a reader of some planes gets the same type.
// - Reading: each file's byte structure is walked first (Walker: GDCM, as
//   Debian builds it, aborts on assertions for malformed files); GDCM's
//   Reader then parses the header up to the pixel data. Uncompressed
//   little-endian samples are read from the file straight into the volume;
//   RLE is decoded here; JPEG, JPEG-LS and JPEG 2000 frames go to GDCM's
//   codecs once their frame headers and markers are checked. Headers (and
//   codec decoding) run on the machine's threads; a span of planes
//   (read_volume_planes) reads only its slices' files.
#include <io/file_bytes.hpp>
#include "header_text.hpp"
#include "volume_formats.hpp"
#include <core/threads.hpp>

#include <gdcmDataSet.h>
#include <gdcmFile.h>
#include <gdcmImage.h>
#include <gdcmFragment.h>
#include <gdcmPhotometricInterpretation.h>
#include <gdcmPixelFormat.h>
#include <gdcmReader.h>
#include <gdcmSequenceOfItems.h>
#include <gdcmTag.h>
#include <gdcmTrace.h>
#include <gdcmTransferSyntax.h>

#include <algorithm>
#include <atomic>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <istream>
#include <limits>
#include <map>
#include <memory>
#include <numeric>
#include <optional>
#include <set>
#include <streambuf>
#include <system_error>
#include <vector>

namespace vkiso::io {

namespace {

namespace fs = std::filesystem;
using Vec3 = std::array<double, 3>;

const gdcm::Tag kPixelData(0x7fe0, 0x0010);

// Reads a file's header, stopping where the pixel data's value begins
// (without skipping it, GDCM's ReadUpToTag reads the value too).
bool read_up_to_pixels(gdcm::Reader& reader) {
    try {
        return reader.ReadUpToTag(kPixelData, {kPixelData});
    } catch (const std::exception&) {
        return false;
    }
}
const gdcm::Tag kSeriesUid(0x0020, 0x000e), kSeriesDescription(0x0008, 0x103e), kModality(0x0008, 0x0060);
const gdcm::Tag kMediaStorage(0x0002, 0x0002), kSopClass(0x0008, 0x0016);
const gdcm::Tag kRows(0x0028, 0x0010), kColumns(0x0028, 0x0011), kFrames(0x0028, 0x0008);
const gdcm::Tag kSamplesPerPixel(0x0028, 0x0002), kPhotometric(0x0028, 0x0004);
const gdcm::Tag kBitsAllocated(0x0028, 0x0100), kBitsStored(0x0028, 0x0101), kHighBit(0x0028, 0x0102),
    kPixelRepresentation(0x0028, 0x0103);
const gdcm::Tag kPosition(0x0020, 0x0032), kOrientation(0x0020, 0x0037), kPixelSpacing(0x0028, 0x0030);
const gdcm::Tag kIntercept(0x0028, 0x1052), kSlope(0x0028, 0x1053);
const gdcm::Tag kSharedGroups(0x5200, 0x9229), kPerFrameGroups(0x5200, 0x9230);
const gdcm::Tag kPlanePositionSeq(0x0020, 0x9113), kPlaneOrientationSeq(0x0020, 0x9116),
    kPixelMeasuresSeq(0x0028, 0x9110), kPixelValueTransformSeq(0x0028, 0x9145);

// A read-only stream over bytes in memory (GDCM reads std::istream), with
// seeking, which GDCM's reader uses.
class MemoryBuf : public std::streambuf {
public:
    explicit MemoryBuf(std::string_view bytes) {
        char* p = const_cast<char*>(bytes.data());
        setg(p, p, p + bytes.size());
    }

protected:
    pos_type seekoff(off_type off, std::ios_base::seekdir dir, std::ios_base::openmode) override {
        const off_type base = dir == std::ios_base::beg ? 0 : dir == std::ios_base::cur ? gptr() - eback()
                                                                                         : egptr() - eback();
        return seekpos(pos_type(base + off), std::ios_base::in);
    }
    pos_type seekpos(pos_type pos, std::ios_base::openmode) override {
        if (pos < 0 || pos > egptr() - eback()) return pos_type(off_type(-1));
        setg(eback(), eback() + off_type(pos), egptr());
        return pos;
    }
};

// GDCM's own warnings and errors go to stderr; vkiso's errors say what is
// wrong, so they are silenced once, before the first file is read.
void quiet_gdcm() {
    static const bool once = [] {
        gdcm::Trace::WarningOff();
        gdcm::Trace::ErrorOff();
        gdcm::Trace::DebugOff();
        return true;
    }();
    (void)once;
}

std::string trimmed(std::string s) {
    while (!s.empty() && (s.back() == ' ' || s.back() == '\0')) s.pop_back();
    std::size_t b = 0;
    while (b < s.size() && s[b] == ' ') ++b;
    return s.substr(b);
}

// The element's value as text (DS, IS, UI, CS, LO ...), trailing padding off;
// nullopt when absent or empty.
std::optional<std::string> text_of(const gdcm::DataSet& ds, const gdcm::Tag& tag) {
    if (!ds.FindDataElement(tag)) return std::nullopt;
    const gdcm::DataElement& de = ds.GetDataElement(tag);
    const gdcm::ByteValue* bv = de.GetByteValue();
    if (!bv || bv->GetLength() == 0 || !bv->GetPointer()) return std::nullopt;
    std::string s = trimmed(std::string(bv->GetPointer(), bv->GetLength()));
    if (s.empty()) return std::nullopt;
    return s;
}

std::string text_or(const gdcm::DataSet& ds, const gdcm::Tag& tag, std::string fallback = {}) {
    auto t = text_of(ds, tag);
    return t ? *t : fallback;
}

std::string tag_name(const gdcm::Tag& tag) {
    char s[16];
    std::snprintf(s, sizeof s, "(%04X,%04X)", unsigned(tag.GetGroup()), unsigned(tag.GetElement()));
    return s;
}

// A DS or IS value of `count` numbers separated by backslashes.
std::optional<std::vector<double>> numbers_of(const gdcm::DataSet& ds, const gdcm::Tag& tag, std::size_t count,
                                              const std::string& name, std::string_view what) {
    const auto t = text_of(ds, tag);
    if (!t) return std::nullopt;
    std::vector<double> out;
    std::size_t pos = 0;
    while (pos <= t->size()) {
        std::size_t end = t->find('\\', pos);
        if (end == std::string::npos) end = t->size();
        const std::string word = trimmed(t->substr(pos, end - pos));
        double v = 0;
        const char* first = word.data() + (!word.empty() && word[0] == '+' ? 1 : 0);
        const auto r = std::from_chars(first, word.data() + word.size(), v);
        if (word.empty() || r.ec != std::errc() || r.ptr != word.data() + word.size() || !std::isfinite(v))
            throw Error(name + ": " + std::string(what) + " " + tag_name(tag) + " '" + *t + "' is not " +
                        std::to_string(count) + " finite number(s)");
        out.push_back(v);
        pos = end + 1;
    }
    if (out.size() != count)
        throw Error(name + ": " + std::string(what) + " " + tag_name(tag) + " has " + std::to_string(out.size()) +
                    " values, not " + std::to_string(count));
    return out;
}

// An unsigned short (US) value. GDCM's reader has already put the values of
// a big-endian file in the host's (little-endian) order.
std::optional<unsigned> ushort_of(const gdcm::DataSet& ds, const gdcm::Tag& tag) {
    if (!ds.FindDataElement(tag)) return std::nullopt;
    const gdcm::ByteValue* bv = ds.GetDataElement(tag).GetByteValue();
    if (!bv || bv->GetLength() < 2 || !bv->GetPointer()) return std::nullopt;
    const auto* p = reinterpret_cast<const unsigned char*>(bv->GetPointer());
    return unsigned(p[1]) << 8 | p[0];
}

// Sequence `tag` of `ds`, if it is one.
gdcm::SmartPointer<gdcm::SequenceOfItems> sequence_of(const gdcm::DataSet& ds, const gdcm::Tag& tag) {
    if (!ds.FindDataElement(tag)) return nullptr;
    const gdcm::DataElement& de = ds.GetDataElement(tag);
    // A value not read as a sequence (implicit VR) is parsed as one by
    // GetValueAsSQ only where the walk did so too: where it begins with an
    // item (Walker::dataset).
    if (const gdcm::ByteValue* bv = de.GetByteValue()) {
        static const unsigned char kItem[4] = {0xfe, 0xff, 0x00, 0xe0};
        if (bv->GetLength() < 8 || !bv->GetPointer() || std::memcmp(bv->GetPointer(), kItem, 4) != 0) return nullptr;
    }
    return de.GetValueAsSQ();
}

// The first item's data set of sequence `tag` in `ds`, if any.
std::optional<gdcm::DataSet> first_item(const gdcm::DataSet& ds, const gdcm::Tag& tag) {
    const gdcm::SmartPointer<gdcm::SequenceOfItems> sq = sequence_of(ds, tag);
    if (!sq || sq->GetNumberOfItems() < 1) return std::nullopt;
    return sq->GetItem(1).GetNestedDataSet();
}

// The value of `tag` inside functional group `group` of a multi-frame file:
// the frame's own group first, then the shared one.
std::optional<std::vector<double>> group_numbers(const gdcm::DataSet* frame, const gdcm::DataSet* shared,
                                                 const gdcm::Tag& group, const gdcm::Tag& tag, std::size_t count,
                                                 const std::string& name, std::string_view what) {
    for (const gdcm::DataSet* d : {frame, shared}) {
        if (!d) continue;
        if (const auto item = first_item(*d, group))
            if (auto v = numbers_of(*item, tag, count, name, what)) return v;
    }
    return std::nullopt;
}

std::string short_ts_name(const gdcm::TransferSyntax& ts) {
    switch (gdcm::TransferSyntax::TSType(ts)) {
        case gdcm::TransferSyntax::ImplicitVRLittleEndian: return "implicit VR little endian";
        case gdcm::TransferSyntax::ExplicitVRLittleEndian: return "explicit VR little endian";
        case gdcm::TransferSyntax::ExplicitVRBigEndian: return "explicit VR big endian";
        case gdcm::TransferSyntax::DeflatedExplicitVRLittleEndian: return "deflated";
        case gdcm::TransferSyntax::RLELossless: return "RLE";
        case gdcm::TransferSyntax::JPEGLosslessProcess14:
        case gdcm::TransferSyntax::JPEGLosslessProcess14_1: return "JPEG lossless";
        case gdcm::TransferSyntax::JPEGLSLossless: return "JPEG-LS lossless";
        case gdcm::TransferSyntax::JPEGLSNearLossless: return "JPEG-LS near-lossless";
        case gdcm::TransferSyntax::JPEG2000Lossless: return "JPEG 2000 lossless";
        case gdcm::TransferSyntax::JPEG2000: return "JPEG 2000";
        default: break;
    }
    const char* s = ts.GetString();
    return s ? s : "unknown transfer syntax";
}

// The byte structure of a DICOM Part 10 file, walked before GDCM sees it:
// Debian's GDCM is built with its assertions on, and aborts on many a
// malformed file (the fuzzer found them at once), and it allocates what an
// element's length says before reading it. So the preamble, the meta group,
// and every element of the data set (nested sequences and items, pixel data
// fragments) must be well formed: known VRs in explicit files, lengths that
// stay within the file and within their sequence or item, delimiters where
// undefined lengths end, at most 16 levels of nesting. What GDCM then reads
// is only a file this walk accepted. Refused: files without the "DICM"
// preamble (pre-Part 10 ACR-NEMA), deflated data sets, unknown transfer
// syntaxes.
struct Part10 {
    std::string ts_uid;
    bool explicit_vr = true, big_endian = false;
    bool has_pixels = false, pixels_undefined = false;
    std::uint64_t pixel_offset = 0, pixel_length = 0;  // the pixel data's value (top level)
};

class Walker {
public:
    // `bytes`: the file's first bytes, or all of them; `file_size`: its whole
    // size. With `stop_at_pixels` the walk ends at the pixel data's header
    // (what vkiso reads first is the header alone).
    Walker(std::string_view bytes, std::uint64_t file_size, const std::string& name, bool stop_at_pixels)
        : b_(bytes), size_(file_size), name_(name), stop_(stop_at_pixels) {}

    struct Incomplete {};  // the walk needs bytes beyond `bytes`: read more of the file

    Part10 walk() {
        if (size_ < 132) fail("not a DICOM file (shorter than the 132-byte preamble)");
        need(0, 132);
        if (b_.substr(128, 4) != "DICM") fail("not a DICOM Part 10 file (no \"DICM\" at byte 128)");
        std::uint64_t pos = 132;
        // The meta group: explicit VR little endian, group 0002.
        while (true) {
            need(pos, 8);
            if (u16(pos) != 0x0002) break;
            const Element e = element(pos, true, false, size_);
            if (e.undefined) fail("an undefined length in the meta group");
            // The VRs the meta group's elements have (PS3.10 7.1); GDCM
            // asserts on others (a sequence there, the fuzzer found).
            const std::string_view vr(e.vr, 2);
            if (vr != "UL" && vr != "OB" && vr != "UI" && vr != "SH" && vr != "AE" && vr != "UR")
                fail("a meta group element of VR " + std::string(vr));
            need(e.value, e.length);
            if (u16(pos + 2) == 0x0010)
                p_.ts_uid = trimmed(std::string(b_.substr(std::size_t(e.value), std::size_t(e.length))));
            pos = e.value + e.length;
        }
        const std::string& ts = p_.ts_uid;
        if (ts.empty()) fail("no TransferSyntaxUID in the meta group");
        if (ts == "1.2.840.10008.1.2.1.99") fail("the deflated transfer syntax is not supported");
        if (ts.rfind("1.2.840.10008.1.2", 0) != 0) fail("unknown transfer syntax " + ts);
        p_.explicit_vr = ts != "1.2.840.10008.1.2";
        p_.big_endian = ts == "1.2.840.10008.1.2.2";
        try {
            dataset(pos, size_, 0, false, true);
        } catch (const Stop&) {
        }
        return p_;
    }

private:
    struct Stop {};
    struct Element {
        std::uint64_t value = 0, length = 0;
        bool undefined = false;
        char vr[2] = {0, 0};
    };

    [[noreturn]] void fail(const std::string& why) const { throw Error(name_ + ": " + why); }

    void need(std::uint64_t pos, std::uint64_t n) const {
        if (pos + n > size_) fail("truncated: an element runs past the end of the file");
        if (pos + n > b_.size()) throw Incomplete{};
    }
    std::uint32_t u16(std::uint64_t pos, bool big = false) const {
        const auto* p = reinterpret_cast<const unsigned char*>(b_.data() + pos);
        return big ? std::uint32_t(p[0]) << 8 | p[1] : std::uint32_t(p[1]) << 8 | p[0];
    }
    std::uint32_t u32(std::uint64_t pos, bool big = false) const {
        return big ? u16(pos, true) << 16 | u16(pos + 2, true) : u16(pos) | u16(pos + 2) << 16;
    }

    static bool long_vr(std::string_view vr) {
        for (const char* v : {"OB", "OD", "OF", "OL", "OV", "OW", "SQ", "SV", "UC", "UN", "UR", "UT", "UV"})
            if (vr == v) return true;
        return false;
    }
    static bool known_vr(std::string_view vr) {
        for (const char* v : {"AE", "AS", "AT", "CS", "DA", "DS", "DT", "FL", "FD", "IS", "LO", "LT", "PN", "SH", "SL",
                              "SS", "ST", "TM", "UI", "UL", "US"})
            if (vr == v) return true;
        return long_vr(vr);
    }

    // The element header at `pos` (its tag already known to be readable).
    Element element(std::uint64_t pos, bool explicit_vr, bool big, std::uint64_t end) const {
        Element e;
        if (explicit_vr) {
            need(pos, 8);
            e.vr[0] = b_[std::size_t(pos + 4)], e.vr[1] = b_[std::size_t(pos + 5)];
            const std::string_view vr(e.vr, 2);
            if (!known_vr(vr)) fail("an element with an unknown VR at byte " + std::to_string(pos));
            if (long_vr(vr)) {
                need(pos, 12);
                e.length = u32(pos + 8, big);
                e.value = pos + 12;
            } else {
                e.length = u16(pos + 6, big);
                e.value = pos + 8;
            }
        } else {
            need(pos, 8);
            e.length = u32(pos + 4, big);
            e.value = pos + 8;
        }
        e.undefined = e.length == 0xffffffffu;
        if (!e.undefined && e.value + e.length > end)
            fail("an element's length (" + std::to_string(e.length) + " bytes at byte " + std::to_string(pos) +
                 ") runs past its end");
        return e;
    }

    // A data set in [pos, end); within an item of undefined length it ends at
    // the item delimiter. Returns where it ends.
    std::uint64_t dataset(std::uint64_t pos, std::uint64_t end, int depth, bool undefined_item, bool top) {
        if (depth > 16) fail("sequences nested more than 16 deep");
        const bool big = p_.big_endian;
        while (true) {
            if (pos == end) {
                if (undefined_item) fail("an item without its delimiter");
                return pos;
            }
            need(pos, 8);
            const std::uint32_t group = u16(pos, big), elem = u16(pos + 2, big);
            if (group == 0xfffe) {
                if (elem == 0xe00d && undefined_item) {
                    if (u32(pos + 4, big) != 0) fail("an item delimiter with a length");
                    return pos + 8;
                }
                fail("an item tag out of place at byte " + std::to_string(pos));
            }
            if (top && group == 0x7fe0 && elem == 0x0010) {
                // Read first for the header alone: samples cut short are
                // refused when they are read (of the slices asked for).
                const Element e = element(pos, p_.explicit_vr, big, stop_ ? UINT64_MAX : end);
                p_.has_pixels = true;
                p_.pixels_undefined = e.undefined;
                p_.pixel_offset = e.value, p_.pixel_length = e.undefined ? 0 : e.length;
                if (e.undefined && !p_.explicit_vr) fail("encapsulated pixel data in an implicit VR file");
                if (stop_) throw Stop{};
                pos = e.undefined ? fragments(e.value, end) : e.value + e.length;
                continue;
            }
            const Element e = element(pos, p_.explicit_vr, big, end);
            const std::string_view vr(e.vr, 2);
            if (e.undefined) {
                if (p_.explicit_vr && vr != "SQ" && vr != "UN")
                    fail("an undefined length on a " + std::string(vr) + " element at byte " + std::to_string(pos));
                pos = sequence(e.value, end, depth + 1, true);
            } else {
                // An explicit SQ; in an implicit file, a value that begins with an
                // item is read as a sequence by GDCM, so it is walked as one.
                const bool items = e.length >= 8 && e.value + 8 <= b_.size() && u16(e.value, big) == 0xfffe &&
                                   u16(e.value + 2, big) == 0xe000;
                if ((p_.explicit_vr && vr == "SQ") || (!p_.explicit_vr && items)) {
                    need(e.value, e.length);
                    sequence(e.value, e.value + e.length, depth + 1, false);
                }
                pos = e.value + e.length;
            }
        }
    }

    // Items until `end` (defined length) or the sequence delimiter.
    std::uint64_t sequence(std::uint64_t pos, std::uint64_t end, int depth, bool undefined) {
        const bool big = p_.big_endian;
        while (true) {
            if (!undefined && pos == end) return pos;
            need(pos, 8);
            const std::uint32_t group = u16(pos, big), elem = u16(pos + 2, big), length = u32(pos + 4, big);
            if (group == 0xfffe && elem == 0xe0dd && undefined) {
                if (length != 0) fail("a sequence delimiter with a length");
                return pos + 8;
            }
            if (group != 0xfffe || elem != 0xe000) fail("a sequence holds something other than items at byte " +
                                                        std::to_string(pos));
            if (length == 0xffffffffu) {
                pos = dataset(pos + 8, end, depth, true, false);
            } else {
                if (pos + 8 + length > end) fail("an item runs past its sequence at byte " + std::to_string(pos));
                dataset(pos + 8, pos + 8 + length, depth, false, false);
                pos += 8 + length;
            }
        }
    }

    // Encapsulated pixel data: items of defined length, then the delimiter.
    std::uint64_t fragments(std::uint64_t pos, std::uint64_t end) {
        while (true) {
            need(pos, 8);
            const std::uint32_t group = u16(pos), elem = u16(pos + 2), length = u32(pos + 4);
            if (group == 0xfffe && elem == 0xe0dd) return pos + 8;
            if (group != 0xfffe || elem != 0xe000 || length == 0xffffffffu || pos + 8 + length > end)
                fail("encapsulated pixel data with a malformed fragment at byte " + std::to_string(pos));
            pos += 8 + length;
        }
    }

    std::string_view b_;
    std::uint64_t size_;
    const std::string& name_;
    bool stop_;
    Part10 p_;
};

// Walks `bytes` (the whole file) and throws unless GDCM may read it.
Part10 checked_part10(std::string_view bytes, const std::string& name, bool stop_at_pixels = false) {
    try {
        return Walker(bytes, bytes.size(), name, stop_at_pixels).walk();
    } catch (const Walker::Incomplete&) {
        throw Error(name + ": truncated");  // cannot happen: the bytes are the whole file
    }
}

// One file's header: what vkiso needs of it, frame by frame.
struct FileHeader {
    std::string path;  // for errors and for reading its pixels
    std::string series_uid, description, modality, transfer_syntax;
    bool encapsulated = false;
    std::string photometric;
    std::size_t rows = 0, columns = 0, frames = 1;
    unsigned bits_allocated = 0, bits_stored = 0, pixel_representation = 0;
    StoredType type = StoredType::u16;
    std::array<double, 6> orientation{};  // row direction, column direction (LPS)
    std::array<double, 2> pixel_spacing{};  // between rows, between columns
    std::vector<Vec3> positions;          // one per frame (LPS)
    std::vector<Scale> scales;            // one per frame
    // Uncompressed little-endian samples are read straight from the file at
    // this offset (pread into the volume), not through GDCM's decoder.
    bool direct = false;
    std::uint64_t pixel_offset = 0, pixel_length = 0;
};

// Whether the file is an image vkiso could read at all (not a DICOMDIR, a
// structured report, a presentation state ...): it has Rows and Columns.
bool is_image(const gdcm::DataSet& ds) { return ds.FindDataElement(kRows) && ds.FindDataElement(kColumns); }

// Reads the header of one file (`file.GetDataSet()`, read up to the pixel
// data) into FileHeader; throws naming `name`.
FileHeader header_of(const gdcm::File& file, const std::string& name) {
    const gdcm::DataSet& ds = file.GetDataSet();
    const gdcm::TransferSyntax& ts = file.GetHeader().GetDataSetTransferSyntax();
    FileHeader h;
    h.path = name;
    h.series_uid = text_or(ds, kSeriesUid);
    h.description = text_or(ds, kSeriesDescription);
    h.modality = text_or(ds, kModality);
    h.transfer_syntax = ts.IsValid() ? short_ts_name(ts) : "implicit VR little endian (no meta header)";
    h.encapsulated = ts.IsValid() && ts.IsEncapsulated();
    if (!is_image(ds)) throw Error(name + ": not an image (no Rows and Columns)");
    const auto rows = ushort_of(ds, kRows), columns = ushort_of(ds, kColumns);
    if (!rows || !columns || *rows == 0 || *columns == 0)
        throw Error(name + ": Rows and Columns must be positive");
    h.rows = *rows, h.columns = *columns;
    if (const auto n = numbers_of(ds, kFrames, 1, name, "NumberOfFrames")) {
        const double f = (*n)[0];
        if (f < 1 || f != std::floor(f) || f > double(kMaxAxisSamples))
            throw Error(name + ": NumberOfFrames " + text_or(ds, kFrames) + " is not a count of frames");
        h.frames = std::size_t(f);
    }
    const unsigned spp = ushort_of(ds, kSamplesPerPixel).value_or(1);
    const std::string photometric = text_or(ds, kPhotometric, "MONOCHROME2");
    h.photometric = photometric;
    if (spp != 1 || (photometric != "MONOCHROME1" && photometric != "MONOCHROME2"))
        throw Error(name + ": photometric interpretation " + photometric + " with " + std::to_string(spp) +
                    " sample(s) per pixel is not supported (only grey-scale MONOCHROME1/2 volumes are)");
    const auto bits = ushort_of(ds, kBitsAllocated);
    if (!bits) throw Error(name + ": no BitsAllocated");
    h.bits_allocated = *bits;
    h.bits_stored = ushort_of(ds, kBitsStored).value_or(*bits);
    const unsigned high = ushort_of(ds, kHighBit).value_or(h.bits_stored - 1);
    h.pixel_representation = ushort_of(ds, kPixelRepresentation).value_or(0);
    if (h.bits_allocated != 8 && h.bits_allocated != 16 && h.bits_allocated != 32)
        throw Error(name + ": BitsAllocated " + std::to_string(h.bits_allocated) + " is not supported (8, 16, 32 are)");
    if (h.bits_stored < 1 || h.bits_stored > h.bits_allocated || high != h.bits_stored - 1)
        throw Error(name + ": BitsStored " + std::to_string(h.bits_stored) + " and HighBit " + std::to_string(high) +
                    " do not fit BitsAllocated " + std::to_string(h.bits_allocated) +
                    " (HighBit must be BitsStored - 1)");
    if (h.pixel_representation > 1)
        throw Error(name + ": PixelRepresentation " + std::to_string(h.pixel_representation) + " is not 0 or 1");
    const bool sign = h.pixel_representation == 1;
    h.type = h.bits_allocated == 8 ? (sign ? StoredType::i8 : StoredType::u8)
             : h.bits_allocated == 16 ? (sign ? StoredType::i16 : StoredType::u16)
                                      : (sign ? StoredType::i32 : StoredType::u32);

    // Where each frame lies. A classic image: its own tags; an enhanced
    // multi-frame image: the functional groups, per frame then shared.
    std::optional<gdcm::DataSet> shared = first_item(ds, kSharedGroups);
    const gdcm::SmartPointer<gdcm::SequenceOfItems> per_frame = sequence_of(ds, kPerFrameGroups);
    const bool enhanced = h.frames > 1 || shared || per_frame;
    if (enhanced && (!per_frame || per_frame->GetNumberOfItems() != h.frames))
        throw Error(name + ": a multi-frame image needs a PerFrameFunctionalGroupsSequence of " +
                    std::to_string(h.frames) + " item(s), one per frame, with their PlanePositionSequence");
    auto orientation = [&](const gdcm::DataSet* frame) {
        auto v = enhanced ? group_numbers(frame, shared ? &*shared : nullptr, kPlaneOrientationSeq, kOrientation, 6,
                                          name, "ImageOrientationPatient")
                          : numbers_of(ds, kOrientation, 6, name, "ImageOrientationPatient");
        if (!v) throw Error(name + ": no ImageOrientationPatient: the slices cannot be placed");
        std::array<double, 6> o;
        std::copy(v->begin(), v->end(), o.begin());
        return o;
    };
    for (std::size_t f = 0; f < h.frames; ++f) {
        const gdcm::DataSet* frame = enhanced ? &per_frame->GetItem(f + 1).GetNestedDataSet() : &ds;
        const gdcm::DataSet* sh = shared ? &*shared : nullptr;
        const auto p = enhanced ? group_numbers(frame, sh, kPlanePositionSeq, kPosition, 3, name, "ImagePositionPatient")
                                : numbers_of(ds, kPosition, 3, name, "ImagePositionPatient");
        if (!p)
            throw Error(name + ": no ImagePositionPatient" + (enhanced ? " for frame " + std::to_string(f + 1) : "") +
                        ": the slices cannot be placed");
        h.positions.push_back({(*p)[0], (*p)[1], (*p)[2]});
        const auto o = orientation(frame);
        if (f == 0) h.orientation = o;
        else if (o != h.orientation)
            throw Error(name + ": frame " + std::to_string(f + 1) + " has another ImageOrientationPatient than frame 1");
        const auto s = enhanced ? group_numbers(frame, sh, kPixelMeasuresSeq, kPixelSpacing, 2, name, "PixelSpacing")
                                : numbers_of(ds, kPixelSpacing, 2, name, "PixelSpacing");
        if (!s) throw Error(name + ": no PixelSpacing: the slices' sample spacing is unknown");
        if (f == 0) h.pixel_spacing = {(*s)[0], (*s)[1]};
        else if (h.pixel_spacing[0] != (*s)[0] || h.pixel_spacing[1] != (*s)[1])
            throw Error(name + ": frame " + std::to_string(f + 1) + " has another PixelSpacing than frame 1");
        const auto slope = enhanced ? group_numbers(frame, sh, kPixelValueTransformSeq, kSlope, 1, name, "RescaleSlope")
                                    : numbers_of(ds, kSlope, 1, name, "RescaleSlope");
        const auto inter = enhanced
                               ? group_numbers(frame, sh, kPixelValueTransformSeq, kIntercept, 1, name, "RescaleIntercept")
                               : numbers_of(ds, kIntercept, 1, name, "RescaleIntercept");
        const Scale scale{slope ? (*slope)[0] : 1.0, inter ? (*inter)[0] : 0.0};
        if (scale.slope == 0) throw Error(name + ": RescaleSlope is 0");
        h.scales.push_back(scale);
    }
    if (!(h.pixel_spacing[0] > 0) || !(h.pixel_spacing[1] > 0))
        throw Error(name + ": PixelSpacing " + text_or(ds, kPixelSpacing) + " must be positive");
    return h;
}

// The header of a file on disk (read up to its pixel data): `header`, or
// nothing when the file is not DICOM or not an image (and `quiet`: a folder
// is being scanned), or the error that refuses it with the series it
// belongs to, if that could be read (`uid`).
struct HeaderRead {
    std::optional<FileHeader> header;
    std::string uid;
    std::exception_ptr error;
};

// The bytes of all the frames of a file's samples.
std::size_t sample_bytes(const FileHeader& h) { return h.columns * h.rows * h.frames * (h.bits_allocated / 8); }

std::string size_error(const FileHeader& h, std::size_t have) {
    return h.path + ": truncated: the pixel data hold " + std::to_string(have) + " bytes, not the " +
           std::to_string(sample_bytes(h)) + " of " + std::to_string(h.frames) + " frame(s) of " +
           std::to_string(h.columns) + "x" + std::to_string(h.rows) + " samples";
}

// Uncompressed pixel data must hold the samples the header describes (so
// that no volume is allocated for samples a file does not have).
void check_pixel_length(const Part10& p, const FileHeader& h) {
    if (!p.has_pixels) throw Error(h.path + ": no pixel data");
    const std::uint64_t bytes = std::uint64_t(h.columns) * h.rows * h.frames * (h.bits_allocated / 8);
    if (!p.pixels_undefined && p.pixel_length < bytes) throw Error(size_error(h, std::size_t(p.pixel_length)));
}

// Where the uncompressed samples lie, from the walk: little-endian,
// not encapsulated, of a defined length.
void find_direct_samples(const Part10& p, FileHeader& h) {
    if (!p.has_pixels || p.pixels_undefined || p.big_endian || h.encapsulated) return;
    h.direct = true;
    h.pixel_offset = p.pixel_offset;
    h.pixel_length = p.pixel_length;
}

// The file's first bytes, enough for the walk to reach the pixel data: 64 KiB
// first, then the whole file where its header is longer.
// `quiet`: a file without DICOM's magic gives no bytes (not an error).
std::string header_bytes(const fs::path& path, std::uint64_t size, Part10& part10, bool quiet) {
    std::ifstream in(path, std::ios::binary);
    std::string bytes(std::size_t(std::min<std::uint64_t>(size, 65536)), '\0');
    if (!in || !in.read(bytes.data(), std::streamsize(bytes.size()))) throw Error("cannot read '" + path.string() + "'");
    if (quiet && (bytes.size() < 132 || bytes.compare(128, 4, "DICM") != 0)) return {};
    try {
        part10 = Walker(bytes, size, path.string(), true).walk();
        return bytes;
    } catch (const Walker::Incomplete&) {
    }
    bytes = read_file(path);
    part10 = checked_part10(bytes, path.string(), true);
    return bytes;
}

HeaderRead read_header(const fs::path& path, bool quiet) {
    quiet_gdcm();
    HeaderRead r;
    std::error_code ec;
    const std::uint64_t size = fs::file_size(path, ec);
    if (ec) {
        r.error = std::make_exception_ptr(Error("cannot read '" + path.string() + "': " + ec.message()));
        return r;
    }
    Part10 part10;
    std::string bytes;
    try {
        bytes = header_bytes(path, size, part10, quiet);
    } catch (const Error&) {
        r.error = std::current_exception();
        return r;
    }
    if (bytes.empty()) return r;  // not DICOM: passed over in a folder
    MemoryBuf buf(bytes);
    std::istream in(&buf);
    gdcm::Reader reader;
    reader.SetStream(in);
    const bool ok = read_up_to_pixels(reader);
    if (!ok || !is_image(reader.GetFile().GetDataSet())) {
        if (!quiet)
            r.error = std::make_exception_ptr(
                Error(path.string() + (ok ? ": a DICOM file, but not an image (no Rows and Columns)"
                                          : ": not a DICOM file GDCM can read")));
        return r;
    }
    r.uid = text_or(reader.GetFile().GetDataSet(), kSeriesUid);
    try {
        r.header = header_of(reader.GetFile(), path.string());
        check_pixel_length(part10, *r.header);
        find_direct_samples(part10, *r.header);
    } catch (const Error&) {
        r.header.reset();
        r.error = std::current_exception();
    }
    return r;
}

// One slice of the series: a frame of a file.
struct Slice {
    std::size_t file = 0, frame = 0;
    double along = 0;  // position along the normal
};

// The series to read, sorted, and how it becomes a grid.
struct Series {
    std::vector<FileHeader> files;
    std::vector<Slice> slices;  // sorted along the normal
    SampleLayout layout;
    // The samples' integer conversion (stored * slope + inter, exactly), when
    // the volume is i16/u16 but the stored values are scaled.
    std::optional<SampleType> integer_target;
    bool per_slice_scale = false;  // f32, each slice's own scale
    std::string source;             // the frame's description for `vkiso info`
};

std::string mm(double v) {
    char s[32];
    std::snprintf(s, sizeof s, "%.6g mm", v);
    return s;
}

Vec3 sub(const Vec3& a, const Vec3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
double dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
double length(const Vec3& a) { return std::sqrt(dot(a, a)); }

// Sorts the slices of `files` (one series) and decides the layout; `name`
// is what errors call the series (its folder or file).
Series arrange(std::vector<FileHeader> files, const std::string& name) {
    Series s;
    s.files = std::move(files);
    const FileHeader& first = s.files.front();
    for (const FileHeader& f : s.files) {
        if (f.rows != first.rows || f.columns != first.columns)
            throw Error(name + ": slices of different sizes: " + f.path + " is " + std::to_string(f.columns) + "x" +
                        std::to_string(f.rows) + ", " + first.path + " " + std::to_string(first.columns) + "x" +
                        std::to_string(first.rows));
        if (f.type != first.type || f.bits_stored != first.bits_stored)
            throw Error(name + ": slices of different sample types: " + f.path + " stores " +
                        std::string(stored_type_name(f.type)) + " (" + std::to_string(f.bits_stored) + " bits), " +
                        first.path + " " + std::string(stored_type_name(first.type)) + " (" +
                        std::to_string(first.bits_stored) + " bits)");
        for (int i = 0; i < 6; ++i)
            if (std::abs(f.orientation[std::size_t(i)] - first.orientation[std::size_t(i)]) > 1e-4)
                throw Error(name + ": slices of different orientations (ImageOrientationPatient of " + f.path +
                            " and " + first.path + " differ)");
        if (f.pixel_spacing != first.pixel_spacing)
            throw Error(name + ": slices of different PixelSpacing (" + f.path + " and " + first.path + ")");
        if (s.files.size() > 1 && f.frames > 1)
            throw Error(name + ": the series mixes a multi-frame file (" + f.path + ") with other files");
    }
    const Vec3 row = {first.orientation[0], first.orientation[1], first.orientation[2]};
    const Vec3 col = {first.orientation[3], first.orientation[4], first.orientation[5]};
    const Vec3 normal = {row[1] * col[2] - row[2] * col[1], row[2] * col[0] - row[0] * col[2],
                         row[0] * col[1] - row[1] * col[0]};
    if (!(std::abs(length(row) - 1) < 1e-2 && std::abs(length(col) - 1) < 1e-2 && std::abs(dot(row, col)) < 1e-2))
        throw Error(name + ": ImageOrientationPatient of " + first.path +
                    " is not two orthogonal unit vectors (singular frame)");
    for (std::size_t f = 0; f < s.files.size(); ++f)
        for (std::size_t k = 0; k < s.files[f].frames; ++k)
            s.slices.push_back({f, k, dot(s.files[f].positions[k], normal)});
    if (s.slices.size() < 2)
        throw Error(name + ": the series has " + std::to_string(s.slices.size()) +
                    " slice; a volume needs at least 2");
    std::stable_sort(s.slices.begin(), s.slices.end(), [](const Slice& a, const Slice& b) { return a.along < b.along; });
    auto where = [&](const Slice& sl) {
        const FileHeader& f = s.files[sl.file];
        return mm(sl.along) + " (" + fs::path(f.path).filename().string() +
               (f.frames > 1 ? " frame " + std::to_string(sl.frame + 1) : "") + ")";
    };
    auto position = [&](const Slice& sl) { return s.files[sl.file].positions[sl.frame]; };
    const std::size_t n = s.slices.size();
    double gap = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k + 1 < n; ++k) {
        const double step = s.slices[k + 1].along - s.slices[k].along;
        if (step < 1e-4)
            throw Error(name + ": two slices at the same position along the normal: " + where(s.slices[k]) + " and " +
                        where(s.slices[k + 1]) + " (more than one volume in the series?)");
        gap = std::min(gap, step);
    }
    const Vec3 mean = [&] {
        const Vec3 d = sub(position(s.slices[n - 1]), position(s.slices[0]));
        return Vec3{d[0] / double(n - 1), d[1] / double(n - 1), d[2] / double(n - 1)};
    }();
    for (std::size_t k = 0; k + 1 < n; ++k) {
        const double step = s.slices[k + 1].along - s.slices[k].along;
        if (step - gap > 0.01 * gap)
            throw Error(name + ": slices at " + where(s.slices[k]) + " and " + where(s.slices[k + 1]) + " are " +
                        mm(step) + " apart along the normal, the smallest gap is " + mm(gap) +
                        ": a slice is missing or the gap is uneven");
    }
    // The whole step, within the plane too: the same for every slice.
    for (std::size_t k = 0; k + 1 < n; ++k) {
        const Vec3 step = sub(position(s.slices[k + 1]), position(s.slices[k]));
        if (length(sub(step, mean)) > 0.01 * length(mean))
            throw Error(name + ": the step from " + where(s.slices[k]) + " to " + where(s.slices[k + 1]) +
                        " moves differently within the plane from the others (uneven gantry tilt or shift)");
    }

    SampleLayout& L = s.layout;
    L.dims = {first.columns, first.rows, n};
    L.type = first.type;
    L.big_endian = false;  // GDCM gives native (little-endian host) samples
    static_assert(std::endian::native == std::endian::little, "GDCM's buffers are read as little-endian");
    // LPS to RAS: x and y negated.
    auto ras = [](Vec3 v) { return Vec3{-v[0], -v[1], v[2]}; };
    std::array<Vec3, 3> axes = {ras({row[0] * first.pixel_spacing[1], row[1] * first.pixel_spacing[1],
                                     row[2] * first.pixel_spacing[1]}),
                                ras({col[0] * first.pixel_spacing[0], col[1] * first.pixel_spacing[0],
                                     col[2] * first.pixel_spacing[0]}),
                                ras(mean)};
    L.frame = world_frame(axes, ras(position(s.slices[0])),
                          FrameField{name, "ImageOrientationPatient/ImagePositionPatient", "vector"});

    // The scale: one for all, or per slice.
    const Scale one = s.files[s.slices[0].file].scales[s.slices[0].frame];
    bool same = true;
    for (const Slice& sl : s.slices) {
        const Scale& c = s.files[sl.file].scales[sl.frame];
        same = same && c.slope == one.slope && c.inter == one.inter;
    }
    const bool identity = same && one.slope == 1.0 && one.inter == 0.0;
    if (!identity) {
        const bool sign = first.pixel_representation == 1;
        const double lo = sign ? -std::ldexp(1.0, int(first.bits_stored) - 1) : 0.0;
        const double hi = sign ? std::ldexp(1.0, int(first.bits_stored) - 1) - 1 : std::ldexp(1.0, int(first.bits_stored)) - 1;
        const bool integral = same && one.slope == std::floor(one.slope) && one.inter == std::floor(one.inter) &&
                              std::abs(one.slope) < 65536 && std::abs(one.inter) < 65536;
        const double a = one.slope * lo + one.inter, b = one.slope * hi + one.inter;
        const double rlo = std::min(a, b), rhi = std::max(a, b);
        if (integral && rlo >= -32768 && rhi <= 32767) s.integer_target = SampleType::i16;
        else if (integral && rlo >= 0 && rhi <= 65535) s.integer_target = SampleType::u16;
        if (!s.integer_target) {
            L.scale = one;  // not the identity: kept_type converts to f32
            if (!same) {
                s.per_slice_scale = true;
                L.scale = {one.slope == 1.0 ? 2.0 : one.slope, one.inter};  // any non-identity: f32
            }
        }
    }
    s.source = "ImageOrientationPatient/ImagePositionPatient of " + std::to_string(n) + " slices (LPS to RAS)";
    return s;
}

// Clears (or sign-extends) the bits above BitsStored of `count` samples.
template <class T>
void mask_bits(T* p, std::size_t count, unsigned bits, bool sign) {
    using U = std::make_unsigned_t<T>;
    const unsigned width = sizeof(T) * 8;
    if (bits >= width) return;
    const U mask = U((U(1) << bits) - 1);
    for (std::size_t i = 0; i < count; ++i) {
        U u = U(U(p[i]) & mask);
        if (sign && (u >> (bits - 1)) & 1) u = U(u | U(~mask));
        p[i] = T(u);
    }
}

void mask_stored(unsigned char* data, std::size_t count, const FileHeader& h) {
    const bool sign = h.pixel_representation == 1;
    switch (h.bits_allocated) {
        case 8: sign ? mask_bits(reinterpret_cast<std::int8_t*>(data), count, h.bits_stored, true)
                     : mask_bits(data, count, h.bits_stored, false); break;
        case 16: sign ? mask_bits(reinterpret_cast<std::int16_t*>(data), count, h.bits_stored, true)
                      : mask_bits(reinterpret_cast<std::uint16_t*>(data), count, h.bits_stored, false); break;
        default: sign ? mask_bits(reinterpret_cast<std::int32_t*>(data), count, h.bits_stored, true)
                      : mask_bits(reinterpret_cast<std::uint32_t*>(data), count, h.bits_stored, false); break;
    }
}

template <class From, class To>
void rescale_integers(const unsigned char* from, std::size_t count, Scale scale, To* to) {
    const auto slope = std::int64_t(scale.slope), inter = std::int64_t(scale.inter);
    for (std::size_t i = 0; i < count; ++i) {
        From v;
        std::memcpy(&v, from + i * sizeof(From), sizeof(From));
        to[i] = To(std::int64_t(v) * slope + inter);  // in range: arrange checked the stored bits' range
    }
}

template <class To>
void rescale_to(const unsigned char* from, std::size_t count, StoredType type, Scale scale, To* to) {
    switch (type) {
        case StoredType::u8: return rescale_integers<std::uint8_t>(from, count, scale, to);
        case StoredType::i8: return rescale_integers<std::int8_t>(from, count, scale, to);
        case StoredType::u16: return rescale_integers<std::uint16_t>(from, count, scale, to);
        case StoredType::i16: return rescale_integers<std::int16_t>(from, count, scale, to);
        case StoredType::u32: return rescale_integers<std::uint32_t>(from, count, scale, to);
        case StoredType::i32: return rescale_integers<std::int32_t>(from, count, scale, to);
        default: return;
    }
}

// RLE Lossless (PS3.5 Annex G), decoded by vkiso: GDCM's decoder trusts the
// segment offsets and reads beyond the fragment (a SEGV the fuzzer found).
// One fragment per frame; a header of 16 u32 (segments, offsets); segment s
// holds byte s of every sample, most significant first, PackBits-coded.
void decode_rle(const std::vector<std::string_view>& frames, const FileHeader& h, unsigned char* out) {
    const std::size_t plane = h.columns * h.rows, bpp = h.bits_allocated / 8;
    if (frames.size() != h.frames)
        throw Error(h.path + ": RLE pixel data with " + std::to_string(frames.size()) + " fragments for " +
                    std::to_string(h.frames) + " frame(s) (one each)");
    for (std::size_t f = 0; f < frames.size(); ++f) {
        const std::string_view frag = frames[f];
        auto u32 = [&](std::size_t at) {
            std::uint32_t v;
            std::memcpy(&v, frag.data() + at, 4);
            return v;
        };
        if (frag.size() < 64 || u32(0) != bpp)
            throw Error(h.path + ": RLE frame " + std::to_string(f + 1) + " has no header for " + std::to_string(bpp) +
                        " segment(s)");
        unsigned char* frame_out = out + f * plane * bpp;
        for (std::size_t seg = 0; seg < bpp; ++seg) {
            const std::size_t begin = u32(4 + 4 * seg), end = seg + 1 < bpp ? u32(8 + 4 * seg) : frag.size();
            if (begin < 64 || begin > end || end > frag.size())
                throw Error(h.path + ": RLE frame " + std::to_string(f + 1) + " has a segment offset beyond it");
            const auto* in = reinterpret_cast<const unsigned char*>(frag.data());
            unsigned char* o = frame_out + (bpp - 1 - seg);  // little-endian samples
            std::size_t n = 0, i = begin;
            while (n < plane && i < end) {
                const int c = static_cast<signed char>(in[i++]);
                if (c >= 0) {
                    const std::size_t run = std::size_t(c) + 1;
                    if (i + run > end || n + run > plane) break;
                    for (std::size_t r = 0; r < run; ++r) o[(n + r) * bpp] = in[i + r];
                    i += run, n += run;
                } else if (c != -128) {
                    const std::size_t run = std::size_t(1 - c);
                    if (i >= end || n + run > plane) break;
                    for (std::size_t r = 0; r < run; ++r) o[(n + r) * bpp] = in[i];
                    ++i, n += run;
                }
            }
            if (n != plane)
                throw Error(h.path + ": RLE frame " + std::to_string(f + 1) + " segment " + std::to_string(seg + 1) +
                            " decodes to " + std::to_string(n) + " of its " + std::to_string(plane) + " bytes");
        }
    }
}

// A JPEG stream's marker structure, SOI to EOI: marker segments of known
// kinds with lengths inside the stream, then after each SOS entropy-coded
// data in which only stuffed bytes (FF00), fill bytes and RSTn appear until
// the next marker segment or EOI (JPEG-LS: bit stuffing). (GDCM's libjpeg build asserts on streams
// that break it; the fuzzer found one with a stray TEM.) `b` is a frame's
// first fragment; a frame continued in further fragments is checked only
// as far as this one goes.
void check_jpeg_markers(std::string_view b, std::size_t frame, const FileHeader& h, bool jpegls) {
    auto fail = [&](const std::string& why) {
        throw Error(h.path + ": frame " + std::to_string(frame) + ": " + why);
    };
    auto byte = [&](std::size_t at) { return std::uint32_t(static_cast<unsigned char>(b[at])); };
    std::size_t at = 2;  // after SOI
    bool entropy = false;
    while (true) {
        if (at >= b.size()) return;  // the frame goes on in the next fragment
        if (entropy) {
            if (byte(at) != 0xff) { ++at; continue; }
            if (at + 1 >= b.size()) return;
            const std::uint32_t m = byte(at + 1);
            // (JPEG-LS stuffs bits instead: FF then a byte under 80 is data.)
            if (m == 0x00 || m == 0xff || (m >= 0xd0 && m <= 0xd7) || (jpegls && m < 0x80)) {
                at += m == 0xff ? 1 : 2;
                continue;
            }
            entropy = false;  // a marker: read below
        }
        if (byte(at) != 0xff) fail("a JPEG marker expected at byte " + std::to_string(at));
        if (at + 1 >= b.size()) return;
        const std::uint32_t m = byte(at + 1);
        if (m == 0xff) { ++at; continue; }
        if (m == 0xd9) return;  // EOI
        const bool segment = (m >= 0xc0 && m <= 0xcf) || (m >= 0xda && m <= 0xdf) || (m >= 0xe0 && m <= 0xef) ||
                             m == 0xfe || m == 0xdb || m == 0xf7 || m == 0xf8;
        if (!segment) fail("an unexpected JPEG marker FF" + std::to_string(m) + " at byte " + std::to_string(at));
        if (at + 4 > b.size()) return;
        const std::size_t length = (byte(at + 2) << 8) | byte(at + 3);
        if (length < 2 || at + 2 + length > b.size()) fail("a JPEG marker segment runs past its stream");
        at += 2 + length;
        entropy = m == 0xda;
    }
}

// What a JPEG (ISO 10918, JPEG-LS) or JPEG 2000 frame says of its image,
// checked against the header before GDCM's codec sees it: its assertions
// abort on a stream it does not expect (a 16-bit progressive frame, found
// by the fuzzer). Each frame begins a fragment with SOI (or SOC); its frame
// header must give one component of the header's columns and rows, with a
// precision within BitsAllocated, of a process the transfer syntax allows.
void check_codestreams(const std::vector<std::string_view>& pieces, const std::string& ts, const FileHeader& h) {
    const bool j2k = ts == "1.2.840.10008.1.2.4.90" || ts == "1.2.840.10008.1.2.4.91";
    const bool jpegls = ts == "1.2.840.10008.1.2.4.80" || ts == "1.2.840.10008.1.2.4.81";
    const bool lossless = ts == "1.2.840.10008.1.2.4.57" || ts == "1.2.840.10008.1.2.4.70";
    const bool baseline = ts == "1.2.840.10008.1.2.4.50" || ts == "1.2.840.10008.1.2.4.51";
    if (!j2k && !jpegls && !lossless && !baseline)
        throw Error(h.path + ": transfer syntax " + ts + " is not supported (RLE, JPEG, JPEG-LS and JPEG 2000 are)");
    auto fail = [&](std::size_t frame, const std::string& why) {
        throw Error(h.path + ": frame " + std::to_string(frame) + ": " + why);
    };
    auto be16 = [](std::string_view b, std::size_t at) {
        return std::uint32_t(static_cast<unsigned char>(b[at])) << 8 | static_cast<unsigned char>(b[at + 1]);
    };
    auto be32 = [&](std::string_view b, std::size_t at) { return be16(b, at) << 16 | be16(b, at + 2); };
    std::size_t frames = 0;
    // A JPEG-LS frame ends with EOI (FFD9), and one padding byte 00 at most:
    // GDCM asserts so.
    auto ends_jpegls = [&](std::string_view last) {
        if (!jpegls || frames == 0) return;
        const std::size_t n = last.size() - (last.size() > 2 && last.back() == '\0' ? 1 : 0);
        if (n < 2 || be16(last, n - 2) != 0xffd9u) fail(frames, "a JPEG-LS stream that does not end with EOI");
    };
    std::string_view last;
    for (std::string_view b : pieces) {
        const bool starts = b.size() >= 2 && be16(b, 0) == (j2k ? 0xff4fu : 0xffd8u);
        if (!starts) {
            if (frames == 0) fail(1, "its first fragment does not begin a " + std::string(j2k ? "JPEG 2000 codestream" : "JPEG stream"));
            last = b;
            continue;  // the rest of a frame
        }
        ends_jpegls(last);
        last = b;
        ++frames;
        std::uint32_t width = 0, height = 0, components = 0, precision = 0;
        if (j2k) {
            // SIZ right after SOC: Lsiz Rsiz Xsiz Ysiz XOsiz YOsiz XTsiz YTsiz XTOsiz YTOsiz Csiz, Ssiz ...
            if (b.size() < 2 + 2 + 38 + 3 || be16(b, 2) != 0xff51u) fail(frames, "no JPEG 2000 SIZ marker after SOC");
            width = be32(b, 8) - std::min(be32(b, 8), be32(b, 16));
            height = be32(b, 12) - std::min(be32(b, 12), be32(b, 20));
            components = be16(b, 40);
            precision = (static_cast<unsigned char>(b[42]) & 0x7f) + 1u;
        } else {
            std::size_t at = 2;
            bool found = false;
            while (at + 4 <= b.size()) {
                if (static_cast<unsigned char>(b[at]) != 0xff) fail(frames, "a JPEG marker expected at byte " + std::to_string(at));
                const std::uint32_t marker = static_cast<unsigned char>(b[at + 1]);
                if (marker == 0xff) { ++at; continue; }  // fill byte
                const std::uint32_t length = be16(b, at + 2);
                const bool sof = (marker >= 0xc0 && marker <= 0xcf && marker != 0xc4 && marker != 0xc8 && marker != 0xcc) ||
                                 marker == 0xf7;
                if (sof) {
                    if (length < 8 || at + 2 + length > b.size()) fail(frames, "a JPEG frame header cut short");
                    const bool allowed = jpegls ? marker == 0xf7 : lossless ? marker == 0xc3
                                                                            : marker == 0xc0 || marker == 0xc1;
                    if (!allowed) fail(frames, "a JPEG process (SOF " + std::to_string(marker - 0xc0) + ") this transfer syntax does not use");
                    precision = static_cast<unsigned char>(b[at + 4]);
                    height = be16(b, at + 5);
                    width = be16(b, at + 7);
                    components = static_cast<unsigned char>(b[at + 9]);
                    found = true;
                    break;
                }
                if (marker == 0xd9 || marker == 0xda || length < 2) break;  // EOI, SOS before any frame header
                at += 2 + length;
            }
            if (!found) fail(frames, "no JPEG frame header (SOF)");
            check_jpeg_markers(b, frames, h, jpegls);
        }
        if (components != 1 || width != h.columns || height != h.rows)
            fail(frames, "the stream holds " + std::to_string(components) + " component(s) of " + std::to_string(width) +
                             "x" + std::to_string(height) + ", not 1 of " + std::to_string(h.columns) + "x" +
                             std::to_string(h.rows));
        if (precision < 2 || precision > h.bits_allocated || (baseline && precision != 8 && precision != 12))
            fail(frames, "a precision of " + std::to_string(precision) + " bits in " + std::to_string(h.bits_allocated) +
                             "-bit samples");
    }
    ends_jpegls(last);
    if (frames != h.frames)
        throw Error(h.path + ": " + std::to_string(frames) + " compressed frame(s) for " + std::to_string(h.frames));
}

// The fragments of encapsulated pixel data (walked: items, then the
// delimiter): the basic offset table into `table`, the frames' pieces out.
std::vector<std::string_view> fragments_of(std::string_view file, const Part10& p, const FileHeader& h,
                                           std::string_view* table = nullptr) {
    auto u32 = [&](std::uint64_t at) {
        std::uint32_t v;
        std::memcpy(&v, file.data() + at, 4);
        return v;
    };
    std::vector<std::string_view> pieces;
    std::uint64_t at = p.pixel_offset;
    for (bool first = true;; first = false) {
        const std::uint32_t tag = u32(at), length = u32(at + 4);
        if (tag == 0xe0ddfffeu) break;
        const std::string_view piece = file.substr(std::size_t(at + 8), length);
        if (first) {
            if (table) *table = piece;
        } else {
            pieces.push_back(piece);
        }
        at += 8 + std::uint64_t(length);
    }
    if (pieces.empty()) throw Error(h.path + ": encapsulated pixel data with no fragment");
    return pieces;
}

// Checks compressed frames before any memory is given to their samples:
// their streams (check_codestreams), and that they are not smaller than
// their coding allows for the samples the header claims: RLE codes at most
// 128 bytes in 2; lossless JPEG (Huffman) takes at least a bit a sample,
// DCT JPEG two a block of 64. (JPEG-LS and JPEG 2000 have no such bound.)
void check_compressed(const std::vector<std::string_view>& pieces, const std::string& ts, const FileHeader& h) {
    std::uint64_t total = 0;
    for (std::string_view piece : pieces) total += piece.size();
    const std::uint64_t samples = std::uint64_t(h.columns) * h.rows * h.frames;
    std::uint64_t least = 0;
    if (ts == "1.2.840.10008.1.2.5") {
        least = (samples * (h.bits_allocated / 8) + 127) / 128 * 2;
    } else {
        check_codestreams(pieces, ts, h);
        if (ts == "1.2.840.10008.1.2.4.57" || ts == "1.2.840.10008.1.2.4.70") least = samples / 8;
        if (ts == "1.2.840.10008.1.2.4.50" || ts == "1.2.840.10008.1.2.4.51") least = samples / 256;
    }
    if (total < least)
        throw Error(h.path + ": " + std::to_string(total) + " bytes of compressed pixel data cannot hold " +
                    std::to_string(h.frames) + " frame(s) of " + std::to_string(h.columns) + "x" +
                    std::to_string(h.rows) + " samples");
}

// The samples of one file (all its frames) into `out` (sample_bytes(h) of
// them), from the whole file `file` as walked (`p`): uncompressed ones
// copied (byte-swapped from a big-endian file); encapsulated ones decoded by
// GDCM's codec for the transfer syntax. GDCM's ImageReader is not used: it
// interprets the header again, with assertions that abort on what the
// fuzzer finds; the codec is given only what vkiso has checked.
void decode_samples(std::string_view file, const Part10& p, const FileHeader& h, unsigned char* out) {
    const std::size_t bytes = sample_bytes(h), bpp = h.bits_allocated / 8;
    if (!p.has_pixels) throw Error(h.path + ": no pixel data");
    if (!p.pixels_undefined) {
        if (p.pixel_length < bytes) throw Error(size_error(h, std::size_t(p.pixel_length)));
        std::memcpy(out, file.data() + p.pixel_offset, bytes);
        if (p.big_endian && bpp > 1) swap_bytes(out, bytes / bpp, bpp);
        return;
    }
    std::string_view table;
    const std::vector<std::string_view> pieces = fragments_of(file, p, h, &table);
    check_compressed(pieces, p.ts_uid, h);
    if (p.ts_uid == "1.2.840.10008.1.2.5") return decode_rle(pieces, h, out);
    gdcm::SmartPointer<gdcm::SequenceOfFragments> fragments = new gdcm::SequenceOfFragments;
    fragments->GetTable().SetByteValue(table.data(), std::uint32_t(table.size()));
    for (std::string_view piece : pieces) {
        gdcm::Fragment f;
        f.SetByteValue(piece.data(), std::uint32_t(piece.size()));
        fragments->AddFragment(f);
    }
    gdcm::DataElement pixel_data(kPixelData);
    pixel_data.SetVR(gdcm::VR::OB);
    pixel_data.SetValue(*fragments);
    gdcm::Image image;
    image.SetNumberOfDimensions(h.frames > 1 ? 3 : 2);
    image.SetDimension(0, unsigned(h.columns));
    image.SetDimension(1, unsigned(h.rows));
    if (h.frames > 1) image.SetDimension(2, unsigned(h.frames));
    image.SetPixelFormat(gdcm::PixelFormat(1, std::uint16_t(h.bits_allocated), std::uint16_t(h.bits_stored),
                                           std::uint16_t(h.bits_stored - 1), std::uint16_t(h.pixel_representation)));
    image.SetPhotometricInterpretation(h.photometric == "MONOCHROME1" ? gdcm::PhotometricInterpretation::MONOCHROME1
                                                                      : gdcm::PhotometricInterpretation::MONOCHROME2);
    image.SetTransferSyntax(gdcm::TransferSyntax(gdcm::TransferSyntax::GetTSType(p.ts_uid.c_str())));
    image.SetDataElement(pixel_data);
    if (image.GetBufferLength() != bytes) throw Error(size_error(h, image.GetBufferLength()));
    bool decoded = false;
    try {
        decoded = image.GetBuffer(reinterpret_cast<char*>(out));
    } catch (const std::exception&) {
        decoded = false;
    }
    if (!decoded) throw Error(h.path + ": GDCM cannot decode its pixel data (" + h.transfer_syntax + ")");
}

// A file's samples into `out` (sample_bytes(h)): uncompressed little-endian
// ones read from the file where they lie, the others decoded by GDCM; then
// the bits above BitsStored cleared.
void decode_from_disk(const FileHeader& h, unsigned char* out) {
    const std::size_t bytes = sample_bytes(h);
    if (h.direct) {
        if (h.pixel_length < bytes) throw Error(size_error(h, std::size_t(h.pixel_length)));
        std::ifstream in(h.path, std::ios::binary);
        in.rdbuf()->pubsetbuf(nullptr, 0);  // straight into `out`
        if (!in || !in.seekg(std::streamoff(h.pixel_offset)) ||
            !in.read(reinterpret_cast<char*>(out), std::streamsize(bytes)))
            throw Error(h.path + ": truncated: the file ends inside its pixel data");
    } else {
        const std::string file = read_file(h.path);
        decode_samples(file, checked_part10(file, h.path), h, out);
    }
    mask_stored(out, bytes / (h.bits_allocated / 8), h);
}

// Reads the planes of `s` (all, or `planes` of the grid) into a Volume, on
// the machine's threads (slices are files of their own). `decode(file, out)`
// writes a file's sample_bytes to `out`; it is called only for the files
// of the slices read, and at most once per file.
Volume read_samples(const Series& s, const PlaneSpan* planes, const std::string& name, const ProgressFn& progress,
                    const std::function<void(std::size_t file, unsigned char* out)>& decode) {
    const SampleLayout& L = s.layout;
    const PlaneSpan stored = stored_planes(L, planes, name);
    const std::size_t plane = L.dims[0] * L.dims[1], size = stored_size(L.type);
    Volume v;
    v.nx = L.dims[0], v.ny = L.dims[1], v.nz = stored.end - stored.begin;
    const auto kept = kept_type(L.type, L.scale);
    v.type = s.integer_target ? *s.integer_target : kept.value_or(SampleType::f32);
    const std::size_t count = v.nz * plane;
    if (v.type == SampleType::f32) v.samples.resize(count);
    else v.typed.resize(count * sample_size(v.type));
    if (count == 0) {
        place_in_world(v, L.frame);
        return v;
    }
    auto* volume = static_cast<unsigned char*>(v.data());
    // Slice k's stored samples at `from` into the volume.
    auto place = [&](std::size_t k, const unsigned char* from) {
        const Slice& sl = s.slices[k];
        const std::size_t at = (k - stored.begin) * plane;
        const Scale scale = s.files[sl.file].scales[sl.frame];
        if (s.integer_target == SampleType::i16)
            rescale_to(from, plane, L.type, scale, reinterpret_cast<std::int16_t*>(volume) + at);
        else if (s.integer_target == SampleType::u16)
            rescale_to(from, plane, L.type, scale, reinterpret_cast<std::uint16_t*>(volume) + at);
        else if (kept)
            std::memcpy(volume + at * size, from, plane * size);
        else
            convert_samples(from, plane, L.type, false, s.per_slice_scale ? scale : L.scale,
                            reinterpret_cast<float*>(volume) + at);
    };
    if (s.files.size() == 1) {  // one multi-frame file: decoded once
        std::vector<unsigned char> pixels(sample_bytes(s.files[0]));
        decode(0, pixels.data());
        for (std::size_t k = stored.begin; k < stored.end; ++k) {
            place(k, pixels.data() + s.slices[k].frame * plane * size);
            if (progress) progress(double(k - stored.begin + 1) / double(v.nz));
        }
    } else {
        // Kept samples go straight into the volume; others through a buffer.
        const bool straight = kept && !s.integer_target;
        // Reading samples from the files costs less than starting threads
        // (and much less than waiting for them on a busy machine): threads
        // only for the files GDCM decodes.
        bool all_direct = true;
        for (const FileHeader& f : s.files) all_direct = all_direct && f.direct;
        std::atomic<std::size_t> done{0};
        Pool pool(all_direct ? 1u : std::min(thread_count(0), 8u));
        parallel_for(v.nz, 1, pool, [&](std::size_t begin, std::size_t end, unsigned worker) {
            std::vector<unsigned char> pixels(straight ? 0 : plane * size);
            for (std::size_t i = begin; i < end; ++i) {
                const std::size_t k = stored.begin + i;
                if (straight) {
                    decode(s.slices[k].file, volume + i * plane * size);
                } else {
                    // A codec that accepts a corrupt stream may leave bytes
                    // unwritten: they read as 0, not as another slice's.
                    std::fill(pixels.begin(), pixels.end(), 0);
                    decode(s.slices[k].file, pixels.data());
                    place(k, pixels.data());
                }
                const std::size_t n = done.fetch_add(1) + 1;
                if (progress && worker == 0) progress(double(n) / double(v.nz));
            }
        });
    }
    if (progress) progress(1.0);
    place_in_world(v, L.frame);
    return v;
}

VolumeFile series_file(const Series& s, Volume v) {
    std::set<std::string> syntaxes;
    bool encapsulated = false;
    for (const FileHeader& f : s.files) syntaxes.insert(f.transfer_syntax), encapsulated |= f.encapsulated;
    std::string ts;
    for (const std::string& t : syntaxes) ts += (ts.empty() ? "" : ", ") + t;
    // A multi-frame file's frames are decoded together: "compressed" (not
    // readable plane by plane) when they are an encapsulated stream.
    const bool compressed = s.files.size() == 1 && encapsulated;
    VolumeFile f = volume_file(std::move(v), s.layout, "DICOM (" + ts + ")", s.source, compressed);
    return f;
}

bool has_dicom_extension(const fs::path& p) {
    const std::string e = lower_case(p.extension().string());
    return e == ".dcm" || e == ".ima" || e == ".dicom";
}

bool has_dicom_magic(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    char magic[132];
    return in.read(magic, sizeof magic) && std::memcmp(magic + 128, "DICM", 4) == 0;
}

// The DICOM files a folder holds (not its subfolders): by name ending or
// by the magic, sorted by name so that the listing is stable.
std::vector<fs::path> folder_candidates(const fs::path& dir) {
    std::vector<fs::path> out;
    std::error_code ec;
    for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
        std::error_code e2;
        if (!it->is_regular_file(e2)) continue;
        const fs::path& p = it->path();
        if (lower_case(p.filename().string()) == "dicomdir") continue;
        if (has_dicom_extension(p) || has_dicom_magic(p)) out.push_back(p);
    }
    if (ec) throw Error(dir.string() + ": cannot list the folder: " + ec.message());
    std::sort(out.begin(), out.end());
    return out;
}

// Every image header of the folder (or of the folder of the file `path`),
// grouped by series UID, in the order of their first file's name; read on
// the machine's threads. A file that is refused is an error only if its
// series is the one read (`errors`, the first of each series).
struct Scan {
    fs::path folder;
    std::vector<std::pair<std::string, std::vector<FileHeader>>> series;
    std::map<std::string, std::exception_ptr> errors;
    std::string wanted;  // the given file's series, if a file was given
};

Scan scan(const fs::path& path) {
    Scan s;
    std::error_code ec;
    const bool dir = fs::is_directory(path, ec);
    s.folder = dir ? path : path.parent_path();
    if (s.folder.empty()) s.folder = ".";
    if (!dir) {
        HeaderRead r = read_header(path, false);
        if (r.error) std::rethrow_exception(r.error);
        s.wanted = r.header->series_uid;
        if (r.header->frames > 1) {  // one multi-frame file: that file alone
            std::vector<FileHeader> one;
            one.push_back(std::move(*r.header));
            s.series.emplace_back(s.wanted, std::move(one));
            return s;
        }
    }
    const std::vector<fs::path> candidates = folder_candidates(s.folder);
    std::vector<HeaderRead> reads(candidates.size());
    Pool pool(std::min(thread_count(0), 8u));
    parallel_for(candidates.size(), 16, pool, [&](std::size_t begin, std::size_t end) {
        for (std::size_t i = begin; i < end; ++i) reads[i] = read_header(candidates[i], true);
    });
    std::map<std::string, std::size_t> index;
    for (HeaderRead& r : reads) {
        if (!r.header && !r.error) continue;
        const std::string& uid = r.header ? r.header->series_uid : r.uid;
        if (!r.header && uid.empty()) {  // of no series known: refuses any (pick_series)
            s.errors.try_emplace(uid, r.error);
            continue;
        }
        const auto [it, fresh] = index.try_emplace(uid, s.series.size());
        if (fresh) s.series.push_back({uid, {}});
        if (r.error) s.errors.try_emplace(uid, r.error);
        else s.series[it->second].second.push_back(std::move(*r.header));
    }
    if (s.series.empty() && s.errors.count("")) std::rethrow_exception(s.errors[""]);
    if (s.series.empty()) throw Error(path.string() + ": no DICOM images in " + s.folder.string());
    return s;
}

std::vector<FileHeader> pick_series(Scan scan, const fs::path& path, std::string_view series) {
    const std::string want = !series.empty() ? std::string(series) : scan.wanted;
    auto chosen = [&](std::vector<FileHeader>& files, const std::string& uid) {
        if (const auto e = scan.errors.find(uid); e != scan.errors.end()) std::rethrow_exception(e->second);
        // A file whose series could not be read may be one of this series.
        if (const auto e = scan.errors.find(""); e != scan.errors.end()) std::rethrow_exception(e->second);
        return std::move(files);
    };
    if (!want.empty()) {
        for (auto& [uid, files] : scan.series)
            if (uid == want) return chosen(files, uid);
        std::string list;
        for (const auto& [uid, files] : scan.series) list += (list.empty() ? "" : ", ") + uid;
        throw Error(path.string() + ": no series " + want + " (there are: " + list + ")");
    }
    if (scan.series.size() > 1) {
        std::string list;
        for (const auto& [uid, files] : scan.series)
            list += (list.empty() ? "" : "; ") + uid + " (" + std::to_string(files.size()) + " files)";
        throw Error(path.string() + ": " + std::to_string(scan.series.size()) +
                    " series in the folder; choose one with --series UID: " + list);
    }
    return chosen(scan.series.front().second, scan.series.front().first);
}


}  // namespace

bool is_dicom_path(const fs::path& path) {
    std::error_code ec;
    if (fs::is_directory(path, ec)) {
        for (fs::directory_iterator it(path, ec), end; !ec && it != end; it.increment(ec)) {
            std::error_code e2;
            if (it->is_regular_file(e2) && (has_dicom_extension(it->path()) || has_dicom_magic(it->path())))
                return true;
        }
        return false;
    }
    if (has_dicom_extension(path)) return true;
    return path.extension().empty() && fs::is_regular_file(path, ec) && has_dicom_magic(path);
}

std::vector<DicomSeriesInfo> list_dicom_series(const fs::path& path) {
    std::vector<DicomSeriesInfo> out;
    for (const auto& [uid, files] : scan(path).series) {
        DicomSeriesInfo i;
        i.uid = uid;
        if (files.empty()) {  // only files that are refused
            out.push_back(std::move(i));
            continue;
        }
        i.description = files.front().description;
        i.modality = files.front().modality;
        i.files = files.size();
        for (const FileHeader& f : files) i.slices += f.frames;
        i.columns = files.front().columns, i.rows = files.front().rows;
        out.push_back(std::move(i));
    }
    return out;
}

VolumeFile read_dicom_series(const fs::path& path, std::string_view series, const ProgressFn& progress,
                             const PlaneSpan* planes) {
    const std::string name = path.string();
    const Series s = arrange(pick_series(scan(path), path, series), name);
    checked_extent(s.layout.dims, s.layout.type, name, s.layout.scale, held_planes(planes));
    Volume v = read_samples(s, planes, name, progress,
                            [&](std::size_t file, unsigned char* out) { decode_from_disk(s.files[file], out); });
    return series_file(s, std::move(v));
}

VolumeFile parse_dicom(std::string_view bytes, const std::string& name, const ProgressFn& progress,
                       const PlaneSpan* planes) {
    quiet_gdcm();
    const Part10 part10 = checked_part10(bytes, name);
    if (!part10.has_pixels) throw Error(name + ": no pixel data");
    MemoryBuf buf(bytes);
    std::istream in(&buf);
    gdcm::Reader reader;
    reader.SetStream(in);
    const bool ok = read_up_to_pixels(reader);
    if (!ok) throw Error(name + ": not a DICOM file GDCM can read");
    std::vector<FileHeader> one;
    one.push_back(header_of(reader.GetFile(), name));
    check_pixel_length(part10, one.back());
    if (part10.pixels_undefined) check_compressed(fragments_of(bytes, part10, one.back()), part10.ts_uid, one.back());
    const Series s = arrange(std::move(one), name);
    checked_extent(s.layout.dims, s.layout.type, name, s.layout.scale, held_planes(planes));
    Volume v = read_samples(s, planes, name, progress, [&](std::size_t, unsigned char* out) {
        decode_samples(bytes, part10, s.files[0], out);
        mask_stored(out, sample_bytes(s.files[0]) / (s.files[0].bits_allocated / 8), s.files[0]);
    });
    return series_file(s, std::move(v));
}

}  // namespace vkiso::io
