// TIFF stacks (issue 28) through libtiff: a multi-page TIFF whose every page
// (IFD) is one z-plane, or a folder of single-page 2-D slices read in natural
// name order ("s2" before "s10"). Samples: one per pixel (grey scale), 8, 16
// or 32-bit integers or 32 or 64-bit floats; u8, i8, u16, i16 and f32 are
// kept, u32, i32 and f64 converted to f32 (kept_type). Stripped or tiled;
// uncompressed, LZW, Deflate or PackBits, with or without a predictor.
// Refused, naming the file and page: colour (more than one sample per pixel,
// or a palette), other bit depths and compressions, pages or slices that
// differ in size or type, ImageJ hyperstacks (several channels or frames).
//
// Rows run along y from the page's first (top) row, pages (or slices) along z
// (the Orientation tag is not read).
// World coordinates: the spacing on the diagonal, origin 0. The spacing is
// --spacing where given; else x and y from the XResolution and YResolution
// tags (pixels per unit: spacing = 1 / resolution; a resolution in pixels per
// inch with no ImageJ description is a print resolution and is ignored), z
// from ImageJ's description ("spacing="), its unit from ImageJ's "unit=" or
// the ResolutionUnit tag (centimetre); else 1.
//
// libtiff reads the bytes through our own procedures (TIFFClientOpenExt), so
// the fuzzer drives the same code as a file, and a mapped file's samples are
// read with pread (MappedFile::read), not through its pages; a folder's
// slices, small files as a rule, are each read into memory once. Its errors and
// warnings go to per-open handlers (TIFFOpenOptions, no global state): the
// first error becomes the vkiso::Error, warnings are dropped.
#include <io/file_bytes.hpp>
#include "header_text.hpp"
#include "volume_formats.hpp"
#include "world_frame.hpp"

#include <tiffio.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <memory>
#include <optional>
#include <vector>

namespace vkiso::io {

namespace {

// What libtiff reads: `bytes`, from `mapped` where they lie in it beyond the
// bytes it holds in memory; and the first error it reported.
struct Source {
    std::string_view bytes;
    const MappedFile* mapped = nullptr;
    std::string name;
    std::uint64_t pos = 0;
    std::string error;
    // Small reads from the file (libtiff reads each page's directory a few
    // bytes at a time) come from one larger read kept here: a pread and an
    // fstat apiece would cost more than the samples.
    std::vector<char> window;
    std::size_t window_at = 0;
};

constexpr std::size_t kSmallRead = 16 << 10, kWindow = 64 << 10;

tmsize_t read_proc(thandle_t handle, void* buf, tmsize_t size) {
    auto& s = *static_cast<Source*>(handle);
    if (size <= 0 || s.pos >= s.bytes.size()) return 0;
    const std::size_t n = std::min<std::uint64_t>(std::uint64_t(size), s.bytes.size() - s.pos);
    const std::string_view part = s.bytes.substr(std::size_t(s.pos), n);
    const bool from_file = s.mapped && s.mapped->holds(part) &&
                           std::size_t(part.data() - s.mapped->bytes().data()) + n > MappedFile::kHeadBytes;
    if (from_file) {
        try {
            const std::size_t at = std::size_t(s.pos);
            if (n > kSmallRead) {
                s.mapped->read(part, buf, s.name);
            } else {
                if (at < s.window_at || at + n > s.window_at + s.window.size()) {
                    s.window_at = at;
                    s.window.resize(std::min(kWindow, s.bytes.size() - at));
                    s.mapped->read(s.bytes.substr(at, s.window.size()), s.window.data(), s.name);
                }
                std::memcpy(buf, s.window.data() + (at - s.window_at), n);
            }
        } catch (const Error& e) {
            if (s.error.empty()) s.error = e.what();
            return -1;
        }
    } else {
        std::memcpy(buf, part.data(), n);
    }
    s.pos += n;
    return tmsize_t(n);
}

tmsize_t write_proc(thandle_t, void*, tmsize_t) { return -1; }

toff_t seek_proc(thandle_t handle, toff_t offset, int whence) {
    auto& s = *static_cast<Source*>(handle);
    std::uint64_t base = 0;
    if (whence == SEEK_CUR) base = s.pos;
    else if (whence == SEEK_END) base = s.bytes.size();
    else if (whence != SEEK_SET) return toff_t(-1);
    if (offset > std::uint64_t(INT64_MAX) - base) return toff_t(-1);
    s.pos = base + offset;
    return s.pos;
}

int close_proc(thandle_t) { return 0; }
toff_t size_proc(thandle_t handle) { return static_cast<Source*>(handle)->bytes.size(); }
int map_proc(thandle_t, void**, toff_t*) { return 0; }
void unmap_proc(thandle_t, void*, toff_t) {}

int error_handler(TIFF*, void* user, const char* module, const char* fmt, va_list ap) {
    auto& s = *static_cast<Source*>(user);
    if (s.error.empty()) {
        char text[512];
        std::vsnprintf(text, sizeof text, fmt, ap);
        // libtiff names a function as the module, or the file (which the error names already).
        const bool named = module && *module && s.name != module;
        std::string message = text;
        for (std::size_t at; (at = message.find(s.name + ": ")) != std::string::npos;) message.erase(at, s.name.size() + 2);
        s.error = named ? std::string(module) + ": " + message : message;
        std::replace(s.error.begin(), s.error.end(), '\n', ' ');
    }
    return 1;  // handled: libtiff's global handler (stderr) is not called
}

int warning_handler(TIFF*, void*, const char*, const char*, va_list) { return 1; }

struct CloseTiff {
    void operator()(TIFF* tif) const { TIFFClose(tif); }
};

// One TIFF file opened over its bytes. `source` outlives the handle.
struct OpenTiff {
    std::unique_ptr<Source> source;
    std::unique_ptr<TIFF, CloseTiff> tif;

    // "NAME: what libtiff said" (or `what` when it said nothing).
    [[noreturn]] void fail(const std::string& where, const std::string& what) const {
        throw Error(where + ": " + (source->error.empty() ? what : source->error));
    }
};

OpenTiff open_tiff(std::string_view bytes, const std::string& name, const MappedFile* mapped) {
    if (bytes.size() < 8 || !(bytes.substr(0, 4) == std::string_view("II*\0", 4) ||
                              bytes.substr(0, 4) == std::string_view("MM\0*", 4) ||
                              bytes.substr(0, 4) == std::string_view("II+\0", 4) ||
                              bytes.substr(0, 4) == std::string_view("MM\0+", 4)))
        throw Error(name + ": not a TIFF file (no II*/MM* magic)");
    OpenTiff t;
    t.source = std::make_unique<Source>();
    t.source->bytes = bytes, t.source->mapped = mapped, t.source->name = name;
    std::unique_ptr<TIFFOpenOptions, void (*)(TIFFOpenOptions*)> options(TIFFOpenOptionsAlloc(), TIFFOpenOptionsFree);
    if (!options) throw Error(name + ": out of memory opening the TIFF file");
    TIFFOpenOptionsSetErrorHandlerExtR(options.get(), error_handler, t.source.get());
    TIFFOpenOptionsSetWarningHandlerExtR(options.get(), warning_handler, t.source.get());
    TIFFOpenOptionsSetMaxSingleMemAlloc(options.get(), tmsize_t(1) << 30);
    // r: read; m: no memory mapping (bytes come through read_proc); c: no
    // strip chopping, so an uncompressed strip is read straight into the volume.
    t.tif.reset(TIFFClientOpenExt(name.c_str(), "rmc", t.source.get(), read_proc, write_proc, seek_proc, close_proc,
                                  size_proc, map_proc, unmap_proc, options.get()));
    if (!t.tif) t.fail(name, "not a readable TIFF file");
    return t;
}

// Of a page: what every page of a stack must share.
struct Page {
    std::uint32_t width = 0, height = 0;
    StoredType type = StoredType::u8;
    bool operator==(const Page&) const = default;
};

std::string describe(const Page& p) {
    return std::to_string(p.width) + "x" + std::to_string(p.height) + " " + std::string(stored_type_name(p.type));
}

template <typename T>
T tag_or(TIFF* tif, ttag_t tag, T fallback) {
    T value{};
    return TIFFGetFieldDefaulted(tif, tag, &value) ? value : fallback;
}

// The current page's size and type, refusing what vkiso does not read.
// `where` names it: "FILE" or "FILE page K".
Page page_of(const OpenTiff& t, const std::string& where) {
    TIFF* tif = t.tif.get();
    Page p;
    if (!TIFFGetField(tif, TIFFTAG_IMAGEWIDTH, &p.width) || !TIFFGetField(tif, TIFFTAG_IMAGELENGTH, &p.height))
        t.fail(where, "no image width or length");
    const auto spp = tag_or<std::uint16_t>(tif, TIFFTAG_SAMPLESPERPIXEL, 1);
    if (spp != 1)
        throw Error(where + ": " + std::to_string(spp) +
                    " samples per pixel (colour); only grey scale, one sample per pixel, is read");
    std::uint16_t photometric = PHOTOMETRIC_MINISBLACK;
    TIFFGetField(tif, TIFFTAG_PHOTOMETRIC, &photometric);
    if (photometric == PHOTOMETRIC_PALETTE)
        throw Error(where + ": a palette (colour-mapped) image; only grey scale is read");
    if (photometric != PHOTOMETRIC_MINISBLACK && photometric != PHOTOMETRIC_MINISWHITE)
        throw Error(where + ": photometric interpretation " + std::to_string(photometric) +
                    " is not grey scale; only grey scale is read");
    if (tag_or<std::uint32_t>(tif, TIFFTAG_IMAGEDEPTH, 1) != 1)
        throw Error(where + ": an SGI volume page (ImageDepth over 1) is not supported");
    const auto bits = tag_or<std::uint16_t>(tif, TIFFTAG_BITSPERSAMPLE, 1);
    const auto format = tag_or<std::uint16_t>(tif, TIFFTAG_SAMPLEFORMAT, SAMPLEFORMAT_UINT);
    std::optional<StoredType> type;
    if (format == SAMPLEFORMAT_UINT || format == SAMPLEFORMAT_VOID)
        type = bits == 8 ? StoredType::u8 : bits == 16 ? StoredType::u16 : bits == 32 ? StoredType::u32 : type;
    else if (format == SAMPLEFORMAT_INT)
        type = bits == 8 ? StoredType::i8 : bits == 16 ? StoredType::i16 : bits == 32 ? StoredType::i32 : type;
    else if (format == SAMPLEFORMAT_IEEEFP)
        type = bits == 32 ? StoredType::f32 : bits == 64 ? StoredType::f64 : type;
    if (!type) {
        static const char* kFormats[] = {"", "unsigned", "signed", "float", "untyped", "complex int", "complex float"};
        const std::string f = format < 7 ? kFormats[format] : "format " + std::to_string(format);
        throw Error(where + ": " + std::to_string(bits) + "-bit " + f +
                    " samples are not supported (8, 16 or 32-bit integers, 32 or 64-bit floats are)");
    }
    p.type = *type;
    return p;
}

// How many bytes of output one byte of the compression's stream can give at
// most, rounded up (LZW: a 12-bit code for a string of up to ~3,800 bytes;
// Deflate: 1032; PackBits: 2 bytes for 128); nullopt: not read.
std::optional<double> expansion(std::uint16_t compression) {
    switch (compression) {
        case COMPRESSION_NONE: return 1.0;
        case COMPRESSION_PACKBITS: return 64.0;
        case COMPRESSION_ADOBE_DEFLATE:
        case COMPRESSION_DEFLATE: return 1100.0;
        case COMPRESSION_LZW: return 2600.0;
        default: return std::nullopt;
    }
}
constexpr double kMostExpansion = 2600.0;

// Refuses a page whose compression is not read, or whose samples could not
// come out of the file's bytes even compressed at best.
void check_compression(const OpenTiff& t, const Page& p, const std::string& where) {
    const auto c = tag_or<std::uint16_t>(t.tif.get(), TIFFTAG_COMPRESSION, COMPRESSION_NONE);
    const auto most = expansion(c);
    if (!most)
        throw Error(where + ": TIFF compression " + std::to_string(c) +
                    " is not supported (none, LZW, Deflate and PackBits are)");
    const double bytes = double(p.width) * double(p.height) * double(stored_size(p.type));
    if (bytes > *most * double(t.source->bytes.size()) + 4096.0)
        throw Error(where + ": a " + describe(p) + " page cannot come out of the file's " +
                    std::to_string(t.source->bytes.size()) + " bytes (truncated, or a corrupt header)");
}

// Decodes the current page, `p`, into `out` (width * height samples of its
// stored type, native byte order: libtiff swaps them).
void decode_page(const OpenTiff& t, const Page& p, unsigned char* out, const std::string& where) {
    TIFF* tif = t.tif.get();
    const std::size_t size = stored_size(p.type), row = std::size_t(p.width) * size;
    if (!TIFFIsTiled(tif)) {
        const std::uint32_t rows_per_strip = std::min(tag_or<std::uint32_t>(tif, TIFFTAG_ROWSPERSTRIP, p.height), p.height);
        if (rows_per_strip == 0) throw Error(where + ": RowsPerStrip is 0");
        const std::uint32_t strips = (p.height + rows_per_strip - 1) / rows_per_strip;
        if (TIFFNumberOfStrips(tif) < strips)
            throw Error(where + ": " + std::to_string(TIFFNumberOfStrips(tif)) + " strips, but its rows need " +
                        std::to_string(strips));
        for (std::uint32_t s = 0; s < strips; ++s) {
            const std::uint32_t first = s * rows_per_strip, rows = std::min(rows_per_strip, p.height - first);
            const tmsize_t want = tmsize_t(rows * row);
            const tmsize_t got = TIFFReadEncodedStrip(tif, s, out + first * row, want);
            if (got != want)
                t.fail(where, "strip " + std::to_string(s) + " is truncated or corrupt (" +
                                  std::to_string(got < 0 ? 0 : got) + " of " + std::to_string(want) + " bytes)");
        }
        return;
    }
    std::uint32_t tw = 0, th = 0;
    if (!TIFFGetField(tif, TIFFTAG_TILEWIDTH, &tw) || !TIFFGetField(tif, TIFFTAG_TILELENGTH, &th) || tw == 0 || th == 0)
        throw Error(where + ": a tiled page without a tile width and length");
    const double tile_bytes = double(tw) * double(th) * double(size);
    if (tile_bytes > std::max(4.0 * double(row) * double(p.height), double(std::size_t(16) << 20)))
        throw Error(where + ": its " + std::to_string(tw) + "x" + std::to_string(th) + " tiles are far larger than the page");
    const tmsize_t want = TIFFTileSize(tif);
    if (want <= 0 || double(want) != tile_bytes) t.fail(where, "an inconsistent tile size");
    std::vector<unsigned char> tile(std::size_t(want), 0);
    for (std::uint32_t y = 0; y < p.height; y += th)
        for (std::uint32_t x = 0; x < p.width; x += tw) {
            const std::uint32_t index = TIFFComputeTile(tif, x, y, 0, 0);
            std::fill(tile.begin(), tile.end(), 0);  // see Planes::decode
            if (TIFFReadEncodedTile(tif, index, tile.data(), want) != want)
                t.fail(where, "tile " + std::to_string(index) + " is truncated or corrupt");
            const std::uint32_t rows = std::min(th, p.height - y), cols = std::min(tw, p.width - x);
            for (std::uint32_t r = 0; r < rows; ++r)
                std::memcpy(out + (std::size_t(y + r) * p.width + x) * size, tile.data() + std::size_t(r) * tw * size,
                            std::size_t(cols) * size);
        }
}

// The samples of a stack of `planes` pages as the volume holds them: decoded
// straight into it where their type is kept, else through one page of
// stored samples converted to f32.
class Planes {
public:
    Planes(const Page& page, std::size_t planes)
        : page_(page), count_(std::size_t(page.width) * page.height), kept_(kept_type(page.type, {})) {
        v_.nx = page.width, v_.ny = page.height, v_.nz = planes;
        v_.type = kept_.value_or(SampleType::f32);
        if (v_.type == SampleType::f32) v_.samples.resize(count_ * planes);
        else v_.typed.resize(count_ * planes * stored_size(page.type));
        if (!kept_) stored_.resize(count_ * stored_size(page.type));
    }
    void decode(const OpenTiff& t, std::size_t plane, const std::string& where) {
        if (kept_) {
            decode_page(t, page_, static_cast<unsigned char*>(v_.data()) + plane * count_ * stored_size(page_.type), where);
        } else {
            // libtiff 4.5 can report a corrupt Deflate strip with a predictor
            // as read while its output depends on what the buffer held: held
            // zeros, a page reads the same whether the pages before it were
            // read (a whole stack) or not (a span of its planes).
            std::fill(stored_.begin(), stored_.end(), 0);
            decode_page(t, page_, stored_.data(), where);
            convert_samples(stored_.data(), count_, page_.type, std::endian::native == std::endian::big, {},
                            v_.samples.data() + plane * count_);
        }
    }
    Volume take() { return std::move(v_); }

private:
    Page page_;
    std::size_t count_;
    std::optional<SampleType> kept_;
    std::vector<unsigned char> stored_;
    Volume v_;
};

// ImageJ's ImageDescription: "ImageJ=1.53t\nimages=10\nspacing=2.5\nunit=micron\n...".
struct ImageJ {
    std::optional<double> spacing;
    std::string unit;
    long long channels = 1, frames = 1;
};
std::optional<ImageJ> imagej_of(TIFF* tif) {
    const char* text = nullptr;
    if (!TIFFGetField(tif, TIFFTAG_IMAGEDESCRIPTION, &text) || !text || std::strncmp(text, "ImageJ=", 7) != 0)
        return std::nullopt;
    ImageJ ij;
    std::string_view rest(text);
    while (!rest.empty()) {
        const std::size_t nl = rest.find('\n');
        const std::string_view line = rest.substr(0, nl);
        rest = nl == std::string_view::npos ? std::string_view() : rest.substr(nl + 1);
        const std::size_t eq = line.find('=');
        if (eq == std::string_view::npos) continue;
        const std::string_view key = trim(line.substr(0, eq)), value = trim(line.substr(eq + 1));
        const std::string v(value);
        char* end = nullptr;
        const double number = std::strtod(v.c_str(), &end);
        const bool is_number = !v.empty() && end == v.c_str() + v.size() && std::isfinite(number);
        if (key == "spacing" && is_number && number > 0) ij.spacing = number;
        else if (key == "unit") ij.unit = v == "\\u00B5m" ? "µm" : v;
        else if (key == "channels" && is_number) ij.channels = (long long)number;
        else if (key == "frames" && is_number) ij.frames = (long long)number;
    }
    return ij;
}

// The stack's spacing and where it came from (`given`: --spacing).
struct Spacing {
    std::array<double, 3> step{1, 1, 1};
    std::string source;
};
Spacing spacing_of(TIFF* tif, const std::optional<ImageJ>& ij, const glm::vec3* given) {
    Spacing s;
    if (given) {
        s.step = {given->x, given->y, given->z};
        s.source = "--spacing, origin 0";
        return s;
    }
    const auto unit = tag_or<std::uint16_t>(tif, TIFFTAG_RESOLUTIONUNIT, RESUNIT_INCH);
    float xres = 0, yres = 0;
    const bool tags = TIFFGetField(tif, TIFFTAG_XRESOLUTION, &xres) && TIFFGetField(tif, TIFFTAG_YRESOLUTION, &yres) &&
                      xres > 0 && yres > 0 && std::isfinite(1.0 / xres) && std::isfinite(1.0 / yres);
    if (tags && (ij || unit != RESUNIT_INCH)) {
        s.step[0] = 1.0 / double(xres), s.step[1] = 1.0 / double(yres);
        s.source = "x, y: resolution tags";
    } else {
        s.source = tags ? "x, y: 1 (a resolution in dots per inch, ignored)" : "x, y: 1 (not given)";
    }
    if (ij && ij->spacing) s.step[2] = *ij->spacing;
    s.source += ij && ij->spacing ? "; z: ImageJ spacing" : "; z: 1 (not given)";
    const std::string unit_name = ij && !ij->unit.empty() ? ij->unit : unit == RESUNIT_CENTIMETER ? "cm" : "";
    if (!unit_name.empty()) s.source += "; unit " + unit_name;
    s.source += "; origin 0";
    return s;
}

SampleLayout layout_of(const Page& p, std::size_t planes, const Spacing& s, const std::string& name) {
    const std::array<std::size_t, 3> dims{p.width, p.height, planes};
    std::array<std::array<double, 3>, 3> axes{};
    for (int a = 0; a < 3; ++a) axes[a][a] = s.step[a];
    return {dims, p.type, false, {}, world_frame(axes, {0, 0, 0}, FrameField{name, "spacing", "spacing"})};
}

void refuse_hyperstack(const std::optional<ImageJ>& ij, const std::string& name) {
    if (ij && (ij->channels > 1 || ij->frames > 1))
        throw Error(name + ": an ImageJ hyperstack of " + std::to_string(ij->channels) + " channels and " +
                    std::to_string(ij->frames) + " frames; only a stack of one channel and one frame is read");
}

std::string page_name(const std::string& name, std::size_t page) { return name + " page " + std::to_string(page + 1); }

bool is_digit(char c) { return c >= '0' && c <= '9'; }

}  // namespace

VolumeFile parse_tiff(std::string_view bytes, const std::string& name, const glm::vec3* spacing,
                      const ProgressFn& progress, const PlaneSpan* planes, const MappedFile* mapped) {
    const OpenTiff t = open_tiff(bytes, name, mapped);
    TIFF* tif = t.tif.get();
    const Page first = page_of(t, page_name(name, 0));
    const auto ij = imagej_of(tif);
    refuse_hyperstack(ij, name);
    const Spacing s = spacing_of(tif, ij, spacing);
    // A chain of pages that breaks off (a truncated file) is an error, not a shorter stack.
    t.source->error.clear();
    const tdir_t pages = TIFFNumberOfDirectories(tif);
    if (pages == 0 || !t.source->error.empty()) t.fail(name, "no readable pages");
    if (pages == 1) throw Error(name + ": a single page (a 2-D image); a stack needs at least 2 pages");
    const SampleLayout layout = layout_of(first, pages, s, name);
    checked_extent(layout.dims, first.type, name, {}, held_planes(planes));
    // Every page claimed must be able to come out of the file's bytes, before
    // the volume is allocated for them.
    if (double(pages) * double(first.width) * double(first.height) * double(stored_size(first.type)) >
        kMostExpansion * double(bytes.size()) + 4096.0)
        throw Error(name + ": " + std::to_string(pages) + " pages of " + describe(first) +
                    " cannot come out of the file's " + std::to_string(bytes.size()) + " bytes");
    const PlaneSpan span = stored_planes(layout, planes, name);
    Planes volume(first, span.end - span.begin);
    if (span.begin > 0 && span.begin < span.end && !TIFFSetDirectory(tif, tdir_t(span.begin)))
        t.fail(page_name(name, span.begin), "cannot read this page");
    for (std::size_t k = span.begin; k < span.end; ++k) {
        const std::string where = page_name(name, k);
        t.source->error.clear();  // a message from before is not this page's
        if (k > span.begin && !TIFFReadDirectory(tif)) t.fail(where, "cannot read this page");
        const Page page = page_of(t, where);
        if (!(page == first))
            throw Error(where + " is " + describe(page) + ", but page 1 is " + describe(first) +
                        ": every page of a stack must have the same size and type");
        check_compression(t, page, where);
        volume.decode(t, k - span.begin, where);
        if (progress) progress(double(k + 1 - span.begin) / double(span.end - span.begin));
    }
    Volume v = volume.take();
    place_in_world(v, layout.frame);
    return volume_file(std::move(v), layout, "TIFF", s.source, false);
}

bool natural_less(std::string_view a, std::string_view b) {
    std::size_t i = 0, j = 0;
    while (i < a.size() && j < b.size()) {
        if (is_digit(a[i]) && is_digit(b[j])) {
            std::size_t ei = i, ej = j;
            while (ei < a.size() && is_digit(a[ei])) ++ei;
            while (ej < b.size() && is_digit(b[ej])) ++ej;
            std::string_view da = a.substr(i, ei - i), db = b.substr(j, ej - j);
            while (da.size() > 1 && da.front() == '0') da.remove_prefix(1);
            while (db.size() > 1 && db.front() == '0') db.remove_prefix(1);
            if (da.size() != db.size()) return da.size() < db.size();
            if (da != db) return da < db;
            i = ei, j = ej;
        } else {
            if (a[i] != b[j]) return (unsigned char)a[i] < (unsigned char)b[j];
            ++i, ++j;
        }
    }
    if ((a.size() - i) != (b.size() - j)) return a.size() - i < b.size() - j;
    return a < b;  // equal but for leading zeros: "s01" before "s1"
}

std::vector<std::filesystem::path> tiff_folder_slices(const std::filesystem::path& dir) {
    std::vector<std::filesystem::path> slices;
    std::error_code ec;
    for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
        const std::string file = entry.path().filename().string();
        const std::string lower = lower_case(file);
        const bool tif = (lower.size() > 4 && lower.ends_with(".tif")) || (lower.size() > 5 && lower.ends_with(".tiff"));
        if (tif && file.front() != '.' && entry.is_regular_file(ec)) slices.push_back(entry.path());
    }
    if (ec) throw Error(dir.string() + ": cannot list the folder: " + ec.message());
    std::sort(slices.begin(), slices.end(), [](const auto& a, const auto& b) {
        return natural_less(a.filename().string(), b.filename().string());
    });
    return slices;
}

bool tiff_stack_in(const std::filesystem::path& dir) {
    std::error_code ec;
    return std::filesystem::is_directory(dir, ec) && !tiff_folder_slices(dir).empty();
}

VolumeFile read_tiff_folder(const std::filesystem::path& dir, const glm::vec3* spacing, const ProgressFn& progress,
                            const PlaneSpan* planes) {
    const std::string name = dir.string();
    const std::vector<std::filesystem::path> files = tiff_folder_slices(dir);
    if (files.empty()) throw Error(name + ": a folder with no .tif or .tiff slices");
    if (files.size() == 1) throw Error(name + ": a single .tif or .tiff slice; a stack needs at least 2");
    // A slice: read into memory once (a folder holds many small files, for
    // which mapping each costs more than reading it), opened once, its single
    // page checked against the first's.
    struct Slice {
        std::unique_ptr<std::string> bytes;  // what its handle reads, so it must not move
        OpenTiff tiff;
        Page page;
    };
    auto open_slice = [&](std::size_t k) {
        const std::string file_name = files[k].string();
        auto bytes = std::make_unique<std::string>(read_file(files[k]));
        OpenTiff t = open_tiff(*bytes, file_name, nullptr);
        const Page page = page_of(t, file_name);
        if (!TIFFLastDirectory(t.tif.get()))
            throw Error(file_name + ": a slice of several pages; a folder's slices must each be one 2-D page");
        return Slice{std::move(bytes), std::move(t), page};
    };
    const Slice first = open_slice(0);
    const auto ij = imagej_of(first.tiff.tif.get());
    refuse_hyperstack(ij, files[0].string());
    const Spacing s = spacing_of(first.tiff.tif.get(), ij, spacing);
    const SampleLayout layout = layout_of(first.page, files.size(), s, name);
    checked_extent(layout.dims, first.page.type, name, {}, held_planes(planes));
    const PlaneSpan span = stored_planes(layout, planes, name);
    Planes volume(first.page, span.end - span.begin);
    for (std::size_t k = span.begin; k < span.end; ++k) {
        const std::string file_name = files[k].string();
        std::optional<Slice> other;
        if (k > 0) other.emplace(open_slice(k));
        const Slice& slice = k > 0 ? *other : first;
        if (!(slice.page == first.page))
            throw Error(file_name + " is " + describe(slice.page) + ", but " + files[0].string() + " is " +
                        describe(first.page) + ": every slice of a folder must have the same size and type");
        check_compression(slice.tiff, slice.page, file_name);
        volume.decode(slice.tiff, k - span.begin, file_name);
        if (progress) progress(double(k + 1 - span.begin) / double(span.end - span.begin));
    }
    Volume v = volume.take();
    place_in_world(v, layout.frame);
    VolumeFile f = volume_file(std::move(v), layout, "TIFF", s.source, false);
    f.frame = "folder of " + std::to_string(files.size()) + " slices, " + f.frame;
    return f;
}

}  // namespace vkiso::io
