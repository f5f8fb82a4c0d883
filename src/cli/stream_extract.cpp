// vkiso extract, streamed (docs/streaming.md): read a slab of planes, extract
// it, write its own planes' vertices and faces to two part files, slide on;
// at the end the PLY's header (its counts known now) and the two parts are
// joined into the output, written atomically.
//
// Why the mesh is the in-memory one. Vertices and triangles are numbered by
// owner point, plane after plane (SPEC §3): the points of planes [k0, k1) own
// one run of each, which a slab holding kMargin sample planes beyond them
// extracts as the whole grid does (a point reads samples two planes away, and
// its triangles name vertices one plane away; VolumeView::first_plane places
// the slab), and ExtractOptions::plane_offsets says where the run lies in the
// slab's mesh (vkiso-mpi cuts its pieces the same way: src/mpi/slabs.hpp).
// Renumbering by one offset makes the slab's triangles the grid's.
#include "stream_extract.hpp"

#include "json_out.hpp"
#include "progress.hpp"

#include <io/atomic_file.hpp>
#include <io/mesh/mesh_writers.hpp>
#include <io/volume/plane_stream.hpp>
#include <measure/measure.hpp>
#include <objects/objects.hpp>
#include <core/sizes.hpp>

#include <glm/geometric.hpp>
#include <glm/matrix.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <future>
#include <limits>
#include <malloc.h>
#include <memory>
#include <optional>
#include <string>
#include <sys/resource.h>
#include <vector>

namespace vkiso::cli {

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

// Sample planes a slab holds beyond its own on each side (vkiso-mpi's
// kSlabMargin: what its tests prove exact).
constexpr std::size_t kMargin = 4;
// What the process holds besides the slab's samples, working memory and
// mesh: a piece of planes being read, the part files' buffers, the figures'
// box edges and the allocator's slack.
constexpr std::size_t kReserve = std::size_t(4) << 20;
constexpr std::size_t kReadPiece = std::size_t(1) << 20;
constexpr std::size_t kRecordBytes = std::size_t(256) << 10;
// The extraction's working memory beyond the samples, a sample point of the
// slab: the CPU path's per-row bits and counts; a Vulkan device's ranges and
// point words (its samples are used in place on a CPU device, and its slab
// budget, Engine::kSlabWorkingBytes, is a quarter of the slab's bytes or
// 16 MiB) with its mesh parts of about 4 MiB: on lavapipe, 28 (mc) to 43 MiB
// (ccl) beyond the samples held, measured on a 200x180x160 slab. With 48
// MiB planned, a dense gyroid's ccl under 192 MiB peaked 4 MiB past it in
// one run of four: lavapipe's own memory varies from run to run.
constexpr double kCpuBytesPerPoint = 1.0;
constexpr double kVulkanBytesPerPoint = 1.0;
constexpr std::size_t kVulkanFixed = std::size_t(52) << 20;
// The mesh the first slab is planned for, a point of its planes (about a
// 64th of the points owning a vertex and two triangles); later slabs are
// planned by what the slabs before measured.
constexpr double kFirstMeshBytesPerPoint = (24.0 + 2 * 12.0) / 64.0;

// The resident memory this process holds now (VmRSS), in bytes; 0 if unknown.
std::size_t resident_bytes() {
    std::ifstream status("/proc/self/status");
    std::string line;
    while (std::getline(status, line))
        if (line.rfind("VmRSS:", 0) == 0) return std::size_t(std::stoull(line.substr(6))) << 10;
    return 0;
}

// The peak resident memory (getrusage's ru_maxrss), in bytes.
std::size_t peak_resident_bytes() {
    rusage u{};
    ::getrusage(RUSAGE_SELF, &u);
    return std::size_t(u.ru_maxrss) << 10;
}

// Planes in order, from a file (io::PlaneStream) or sampled from an object.
class Planes {
public:
    virtual ~Planes() = default;
    virtual void read(std::size_t count, void* dest) = 0;
};

class FilePlanes final : public Planes {
public:
    explicit FilePlanes(io::PlaneStream& stream) : stream_(stream) {}
    void read(std::size_t count, void* dest) override {
        stream_.read_ahead(count);  // the whole span asked of the disk at once, then read in pieces
        stream_.read(count, dest, kReadPiece);
    }

private:
    io::PlaneStream& stream_;
};

class ObjectPlanes final : public Planes {
public:
    ObjectPlanes(const objects::Object& object, std::array<std::size_t, 3> dims) : object_(object), dims_(dims) {}
    void read(std::size_t count, void* dest) override {
        const std::size_t plane = dims_[0] * dims_[1] * sizeof(float);
        const std::size_t per_piece = std::max<std::size_t>(1, kReadPiece / plane);
        for (std::size_t done = 0; done < count;) {
            const std::size_t n = std::min(per_piece, count - done);
            const Volume v = objects::sample_object_planes(object_, dims_, next_, next_ + n);
            std::memcpy(static_cast<unsigned char*>(dest) + done * plane, v.data(), n * plane);
            done += n, next_ += n;
        }
    }

private:
    objects::Object object_;
    std::array<std::size_t, 3> dims_;
    std::size_t next_ = 0;
};

// The sample planes a slab holds, in one of two buffers: while slab k is
// extracted and written from one, a thread of its own fills the other with
// what slab k + 1 holds (the planes of slab k it keeps, then the next ones
// read), so that reading a file (a cold one waits on the disk, a gzip stream
// inflates) overlaps the work (issue 31's part 2). With one buffer (a limit
// with no room for two) a slab's planes are read when it comes. Every read
// of the source goes through here, one at a time, in order.
class Windows {
public:
    Windows(Planes& planes, std::size_t plane_bytes, std::size_t capacity, bool two)
        : planes_(planes), plane_bytes_(plane_bytes), capacity_(capacity), two_(two) {
        buffer_[0].reset(new unsigned char[capacity * plane_bytes]);
        if (two) buffer_[1].reset(new unsigned char[capacity * plane_bytes]);
    }
    Windows(const Windows&) = delete;
    Windows& operator=(const Windows&) = delete;
    ~Windows() {
        if (pending_.valid()) pending_.wait();  // its error, if any, is not this one's to throw
    }

    std::size_t capacity() const { return capacity_; }
    std::size_t bytes() const { return capacity_ * plane_bytes_ * (two_ ? 2 : 1); }  // the samples' buffers

    // Planes [h0, h1) (at most capacity()), h0 among the planes held or
    // just past them (slabs overlap by their margins; the first starts at
    // 0): those held are kept, the rest read now.
    unsigned char* hold(std::size_t h0, std::size_t h1) {
        wait();
        unsigned char* b = buffer_[current_].get();
        if (h0 > begin_) std::memmove(b, b + (h0 - begin_) * plane_bytes_, (end_ - h0) * plane_bytes_);
        begin_ = h0;
        if (h1 > end_) {
            planes_.read(h1 - end_, b + (end_ - begin_) * plane_bytes_);
            end_ = h1;
        }
        return b;
    }

    // Starts filling the other buffer with the planes held from `keep` on
    // and up to `count` planes after them (none with one buffer).
    void fill_next(std::size_t keep, std::size_t count, std::size_t nz) {
        if (!two_ || keep < begin_ || keep > end_) return;
        const std::size_t kept = end_ - keep;
        const std::size_t n = std::min({count, capacity_ - kept, nz - end_});
        const unsigned char* from = buffer_[current_].get() + (keep - begin_) * plane_bytes_;
        unsigned char* to = buffer_[1 - current_].get();
        next_begin_ = keep, next_end_ = end_ + n;
        Planes& planes = planes_;
        const std::size_t bytes = plane_bytes_;
        pending_ = std::async(std::launch::async, [&planes, from, to, kept, n, bytes] {
            std::memcpy(to, from, kept * bytes);
            planes.read(n, to + kept * bytes);
        });
    }

    // Both buffers of `capacity` planes, the planes held kept (the old and
    // the new buffer held at once, while nothing else is).
    void grow(std::size_t capacity) {
        wait();
        buffer_[1 - current_].reset();
        std::unique_ptr<unsigned char[]> larger(new unsigned char[capacity * plane_bytes_]);
        std::memcpy(larger.get(), buffer_[current_].get(), (end_ - begin_) * plane_bytes_);
        buffer_[current_] = std::move(larger);
        if (two_) buffer_[1 - current_].reset(new unsigned char[capacity * plane_bytes_]);
        capacity_ = capacity;
    }

    void release() {
        wait();
        buffer_[0].reset(), buffer_[1].reset();
    }

private:
    void wait() {
        if (!pending_.valid()) return;
        pending_.get();  // a read's error comes out here
        current_ = 1 - current_;
        begin_ = next_begin_, end_ = next_end_;
    }

    Planes& planes_;
    std::size_t plane_bytes_, capacity_;
    bool two_;
    std::unique_ptr<unsigned char[]> buffer_[2];
    int current_ = 0;
    std::size_t begin_ = 0, end_ = 0;  // the planes buffer_[current_] holds
    std::future<void> pending_;
    std::size_t next_begin_ = 0, next_end_ = 0;  // what the other will hold
};

// Each slab's figures and PLY records, in slab order, on a thread of their
// own: slab k is written while slab k + 1 is read and extracted (issue 31's
// part 2), one write at a time. Without overlap (one sample window), each is
// done before write() returns. A write's error (a full disk) comes out of
// the next write() or finish().
class Writer {
public:
    explicit Writer(bool overlap) : overlap_(overlap) {}
    Writer(const Writer&) = delete;
    Writer& operator=(const Writer&) = delete;
    ~Writer() {
        if (pending_.valid()) pending_.wait();  // its error, if any, is not this one's to throw
    }

    // `bytes`: what the task holds (its mesh) until it is done.
    template <class Task>
    void write(std::uint64_t bytes, Task&& task) {
        finish();
        if (!overlap_) return task();
        pending_ = std::async(std::launch::async, std::forward<Task>(task));
        pending_bytes_ = bytes;
    }
    void finish() {
        if (pending_.valid()) pending_.get();
        pending_bytes_ = 0;
    }
    std::uint64_t pending_bytes() const { return pending_bytes_; }

private:
    bool overlap_;
    std::future<void> pending_;
    std::uint64_t pending_bytes_ = 0;
};

// Whether the grid's last sample (its high corner) is below the iso, from a
// slab [g0, g1) that holds the grid's last plane (g1 = nz).
bool high_corner_below(const Volume& grid, const unsigned char* planes, std::size_t g0, std::size_t g1, float iso) {
    VolumeView view = grid.unchecked_view();
    view.nz = g1 - g0;
    view.data = planes;
    return view.at(grid.nx - 1, grid.ny - 1, view.nz - 1) < iso;
}

// VolumeView::validate's check of the samples' range over the spacing, on the
// range of every slab's samples: a 2x2x2 volume of the extremes has that
// range and gives that message (vkiso-mpi's check_range).
void check_range(double lo, double hi, glm::vec3 spacing, const std::string& name) {
    Volume v;
    v.nx = v.ny = v.nz = 2;
    v.spacing = spacing;
    v.samples.assign(8, float(lo));
    v.samples[7] = float(hi);
    v.validate(name);
}

}  // namespace

std::string mebibytes(std::size_t bytes) {
    char text[48];
    std::snprintf(text, sizeof text, "%.1f MiB", double(bytes) / double(1 << 20));
    return text;
}

std::size_t parse_memory_size(std::string_view text, std::string_view option) {
    const std::string shown(text);
    const auto refuse = [&](const std::string& why) -> std::size_t {
        throw Error("extract: " + std::string(option) + " '" + shown + "': " + why +
                    " (a size in bytes, or with K, M, G or T: 512M, 1.5G)");
    };
    std::size_t i = 0;
    while (i < text.size() && ((text[i] >= '0' && text[i] <= '9') || text[i] == '.')) ++i;
    const std::string number(text.substr(0, i));
    if (number.empty() || number == "." || std::count(number.begin(), number.end(), '.') > 1) return refuse("not a size");
    std::string unit;
    for (char c : text.substr(i)) unit += char(c >= 'a' && c <= 'z' ? c - 'a' + 'A' : c);
    double scale = 1;
    static const std::pair<const char*, double> kUnits[] = {
        {"", 1},           {"B", 1},
        {"K", 0x1p10},     {"KB", 0x1p10}, {"KIB", 0x1p10},
        {"M", 0x1p20},     {"MB", 0x1p20}, {"MIB", 0x1p20},
        {"G", 0x1p30},     {"GB", 0x1p30}, {"GIB", 0x1p30},
        {"T", 0x1p40},     {"TB", 0x1p40}, {"TIB", 0x1p40}};
    bool known = false;
    for (const auto& [name, s] : kUnits)
        if (unit == name) scale = s, known = true;
    if (!known) return refuse("unknown unit '" + std::string(text.substr(i)) + "'");
    const double bytes = std::strtod(number.c_str(), nullptr) * scale;
    if (!(bytes >= 1)) return refuse("must be at least one byte");
    if (!(bytes < 0x1p64)) return refuse("too large");
    return std::size_t(bytes);
}

std::size_t default_memory_limit() {
    const MemoryLimit m = memory_limit();
    return m.bytes ? m.bytes / 2 : std::size_t(4) << 30;
}

void run_extract_streamed(const StreamExtract& a) {
    const auto start = Clock::now();
    if (!a.out.empty()) {
        std::string ext = std::filesystem::path(a.out).extension().string();
        for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
        if (ext != ".ply")
            throw Error("extract: --memory-limit streams the mesh into a PLY file; '" + a.out +
                        "' is not one (write .ply, or leave out --memory-limit to extract in memory)");
    }
    if (a.options.drop_degenerate)
        throw Error("extract: --drop-degenerate needs the whole mesh at once; it cannot be streamed (--memory-limit)");
    // Large blocks straight from mmap and back to the system when freed, so
    // a slab's mesh does not stay in the heap after it is written.
    ::mallopt(M_MMAP_THRESHOLD, 256 << 10);
    ::mallopt(M_TRIM_THRESHOLD, 1 << 20);

    auto progress = std::make_unique<Progress>(!a.quiet);
    const bool from_file = !a.file.empty();
    const std::string& input = from_file ? a.file : a.object;
    std::unique_ptr<io::PlaneStream> stream;
    std::unique_ptr<Planes> planes;
    Volume grid;  // the grid's shape and placement, with no samples
    objects::Object object;
    nlohmann::json frame;
    std::string reading = "sampled, a slab of planes at a time";
    if (from_file) {
        const io::RawOptions raw = a.raw.parse();
        stream = std::make_unique<io::PlaneStream>(a.file, io::given(raw), a.raw.series, a.raw.frame());
        const io::VolumeFile& header = stream->header();
        grid = header.volume;
        grid.nz = header.grid[2];
        place_in_space(grid, &header.world, a.space);
        frame = frame_json(header, a.space);
        planes = std::make_unique<FilePlanes>(*stream);
        reading = stream->reading();
    } else {
        object = objects::parse_object(a.object);
        const auto dims = objects::parse_grid(a.grid);
        grid = objects::sample_object_planes(object, dims, 0, 2);  // its shape and placement
        grid.nz = dims[2];
        place_in_space(grid, nullptr, a.space);
        planes = std::make_unique<ObjectPlanes>(object, dims);
    }
    const std::size_t nx = grid.nx, ny = grid.ny, nz = grid.nz;
    {
        VolumeView shape = grid.unchecked_view();
        shape.nz = nz;
        static const float kSample = 0;
        shape.data = &kSample;  // validate_shape asks only that there is data
        shape.validate_shape(input);
    }
    validate_iso(a.options.iso);
    const std::size_t plane_points = nx * ny, plane_bytes = plane_points * sample_size(grid.type);

    progress->stage("setting up " + a.options.device);
    const auto setup_start = Clock::now();
    Device device(a.options.device);
    device.prepare(a.options.method, grid.type);
    const double setup_seconds = seconds_since(setup_start);
    const bool vulkan = device.label() != "cpu" && device.label() != "reference";

    // --- plan: how many own planes a slab can take within the limit --------
    const std::size_t held_now = resident_bytes();
    const double work_per_point = vulkan ? kVulkanBytesPerPoint : kCpuBytesPerPoint;
    const std::size_t fixed = kReserve + (vulkan ? kVulkanFixed : 0);
    // A held plane: its samples, the working memory of its points, and its
    // mesh; with overlap, its samples and its mesh twice (the next slab's
    // planes are read, and the last slab's mesh written, beside it).
    bool two_buffers = true;
    const auto plane_cost = [&](double mesh_per_point) {
        const double copies = two_buffers ? 2.0 : 1.0;
        return double(plane_bytes) * ((vulkan ? 0.25 : 0.0) + copies) +
               double(plane_points) * (work_per_point + copies * mesh_per_point);
    };
    // Own planes a slab may take.
    const auto planes_within = [&](double mesh_per_point) -> std::size_t {
        const double room = double(a.memory_limit) - double(held_now) - double(fixed);
        const double held = room / plane_cost(mesh_per_point);
        return held >= double(2 * kMargin + 1) ? std::size_t(held) - 2 * kMargin : 0;
    };
    double mesh_per_point = kFirstMeshBytesPerPoint;
    std::size_t slab_planes = std::min(planes_within(mesh_per_point), nz);
    // Where the limit leaves no room for two buffers, one: no overlap.
    if (slab_planes == 0) two_buffers = false, slab_planes = std::min(planes_within(mesh_per_point), nz);
    if (slab_planes == 0) {
        const std::size_t need = held_now + fixed + std::size_t(std::ceil(double(2 * kMargin + 1) * plane_cost(mesh_per_point)));
        throw Error("extract: --memory-limit " + mebibytes(a.memory_limit) + " is too small for " + input + ": one plane of " +
                    std::to_string(nx) + "x" + std::to_string(ny) + " " + std::string(sample_type_name(grid.type)) +
                    " samples is extracted from " + std::to_string(2 * kMargin + 1) +
                    " planes, which with their working memory, their mesh and the " + mebibytes(held_now) +
                    " this process holds already (the program and the device) need " + mebibytes(need) + ": " +
                    mebibytes(need - a.memory_limit) + " more than the limit");
    }
    // The sample planes held: allocated for the first slab's plan, and grown
    // where the mesh measured so far leaves room for more planes; but never
    // more than half the room, so that a surface denser than planned for
    // (the first plan's is sparse) has the other half for its mesh, a slab
    // cut in several where it needs (below).
    const double room = double(a.memory_limit) - double(held_now) - double(fixed);
    const std::size_t most_held =
        std::max<std::size_t>(2 * kMargin + 1, std::size_t(0.5 * room / (double(plane_bytes) * (two_buffers ? 2.0 : 1.0))));
    Windows windows(*planes, plane_bytes, std::min({nz, slab_planes + 2 * kMargin, most_held}), two_buffers);

    // --- the figures, the part files and the slab loop ----------------------
    const measure::Box box = measure::grid_box(grid.unchecked_view());
    measure::SurfaceFiguresStream figures(box);
    const glm::dmat4 world = grid.frame;
    const bool framed = world != glm::dmat4(1.0);
    double world_area = 0.0;
    std::optional<io::SpillFile> vertex_part, face_part;
    if (!a.out.empty()) vertex_part.emplace(a.out, "vertices", kRecordBytes), face_part.emplace(a.out, "faces", kRecordBytes);
    std::uint64_t vertices = 0, triangles = 0;
    bool hi_corner_below = false;
    const bool check_f32 = grid.type == SampleType::f32;
    double lo = INFINITY, hi = -INFINITY;
    ExtractInfo info;
    std::vector<std::pair<std::string, double>> passes;
    std::size_t slabs = 0, most_planes = 0;
    double extract_seconds = 0, read_seconds = 0, write_seconds = 0;
    std::vector<char> records(kRecordBytes);
    ExtractOptions options = a.options;
    options.plane_offsets = true;
    Writer writer(two_buffers);  // after what its writes use, so it finishes first
    progress->stage("streaming " + std::filesystem::path(input).filename().string());
    for (std::size_t k0 = 0; k0 < nz;) {
        // This slab's own planes, and the sample planes it holds.
        std::size_t own = std::max<std::size_t>(1, std::min(planes_within(mesh_per_point), nz - k0));
        if (own + 2 * kMargin > windows.capacity() && windows.capacity() < nz) {
            const std::size_t grown = std::min({nz, planes_within(mesh_per_point) + 2 * kMargin, most_held});
            if (grown > windows.capacity()) windows.grow(grown);
        }
        const std::size_t capacity = windows.capacity();
        own = std::min(own, capacity - std::min(capacity, 2 * kMargin));
        own = std::max<std::size_t>(1, std::min(own, nz - k0));
        const std::size_t k1 = k0 + own;
        const std::size_t h0 = k0 > kMargin ? k0 - kMargin : 0, h1 = std::min(nz, k1 + kMargin);
        const auto read_start = Clock::now();
        unsigned char* window = windows.hold(h0, h1);
        // What the next slab holds is read while this one is extracted and
        // written (docs/streaming.md): its first planes, this one's last,
        // and as many new ones as this one took.
        if (k1 < nz) windows.fill_next(k1 > kMargin ? k1 - kMargin : 0, own, nz);
        read_seconds += seconds_since(read_start);

        if (check_f32) {
            VolumeView held = grid.unchecked_view();
            held.nz = h1 - h0;
            held.data = window;
            const auto [l, h] = held.checked_range(input);
            lo = std::min<double>(lo, l), hi = std::max<double>(hi, h);
        }
        // The slab's own planes in one extraction, or, where its mesh would
        // pass the room the limit leaves it (a surface denser than the slabs
        // before planned for: the first slab is planned for a sparse one),
        // in several, from the same window: the device counts the mesh before
        // it makes it, and the counts place the cut.
        // The room for a slab's mesh beside the samples held, the slab's
        // working memory and the mesh being written.
        const auto mesh_room = [&](std::size_t g0, std::size_t g1) {
            return double(a.memory_limit) - double(held_now) - double(fixed) - double(windows.bytes()) - double(writer.pending_bytes()) -
                   double(g1 - g0) * (double(plane_points) * work_per_point + (vulkan ? 0.25 * double(plane_bytes) : 0.0));
        };
        // Once a slab is cut: the counts it measured, from plane counted_g0 on.
        // A point's counts depend on its planes and those above, so a slab cut
        // from them holds at most their difference.
        std::vector<PlaneOffset> counted;
        std::size_t counted_g0 = 0;
        const auto slab_start = [&](std::size_t s0) { return s0 > kMargin ? s0 - kMargin : 0; };
        const auto counted_bytes = [&](std::size_t g0, std::size_t g1) {
            const PlaneOffset &a0 = counted[g0 - counted_g0], &a1 = counted[g1 - counted_g0];
            return mesh_bytes(a1.vertices - a0.vertices, a1.triangles - a0.triangles);
        };
        // The furthest own end in (s0, last] whose slab's counted mesh fits its
        // room: s0 where not even s0 + 1's does; none where the counts stop
        // short of s0 + 1's slab (a Vulkan device stops at its first slab past
        // the limit).
        const auto furthest_fit = [&](std::size_t s0, std::size_t last) -> std::optional<std::size_t> {
            const std::size_t g0 = slab_start(s0);
            std::size_t fit = s0;
            for (std::size_t t = s0 + 1; t <= last; ++t) {
                const std::size_t g1 = std::min(nz, t + kMargin);
                if (g1 - counted_g0 >= counted.size()) return t == s0 + 1 ? std::nullopt : std::optional(fit);
                if (double(counted_bytes(g0, g1)) > mesh_room(g0, g1)) break;
                fit = t;
            }
            return fit;
        };
        for (std::size_t s0 = k0, s1 = k1; s0 < k1; s0 = s1, s1 = k1) {
            std::size_t g0 = 0, g1 = 0;
            ExtractInfo slab_info;
            Mesh mesh;
            if (!counted.empty()) {
                writer.finish();  // all the room for the cut slabs
                if (const auto fit = furthest_fit(s0, k1)) s1 = std::max(s0 + 1, *fit);
            }
            for (;;) {
                g0 = slab_start(s0), g1 = std::min(nz, s1 + kMargin);
                VolumeView view = grid.unchecked_view();
                view.nz = g1 - g0;
                view.data = window + (g0 - h0) * plane_bytes;
                view.first_plane = g0;
                view.frame = glm::dmat4(1.0);  // on the grid; into the world after
                const double room = mesh_room(g0, g1);
                options.mesh_limit = std::uint64_t(std::max(1.0, room));
                const auto extract_start = Clock::now();
                try {
                    mesh = device.extract(view, options, &slab_info);
                    extract_seconds += seconds_since(extract_start);
                    break;
                } catch (const MeshOverLimit& e) {
                    extract_seconds += seconds_since(extract_start);
                    if (writer.pending_bytes()) {  // the last slab's mesh, written: more room, the same cut
                        writer.finish();
                        continue;
                    }
                    counted = e.planes, counted_g0 = g0;
                    // The next slabs planned by what was counted, half again.
                    const PlaneOffset& known = e.planes.back();
                    mesh_per_point = std::max(mesh_per_point, 1.5 * double(mesh_bytes(known.vertices, known.triangles)) /
                                                                  double(std::max<std::size_t>(1, e.planes.size() - 1) * plane_points));
                    // As many own planes as the counts allow; where they stop
                    // short, half as many.
                    const std::optional<std::size_t> fit = furthest_fit(s0, s1 - 1);
                    if (fit && *fit > s0) {
                        s1 = *fit;
                        continue;
                    }
                    if (!fit && s1 > s0 + 1) {
                        s1 = s0 + std::max<std::size_t>(1, (s1 - s0) / 2);
                        continue;
                    }
                    const std::size_t one = std::min(nz, s0 + 1 + kMargin);
                    const std::uint64_t need = one - g0 < counted.size() ? counted_bytes(g0, one) : 0;
                    const std::size_t left = std::size_t(std::max(0.0, mesh_room(g0, one)));
                    throw Error("extract: --memory-limit " + mebibytes(a.memory_limit) + " is too small for " + input +
                                ": the mesh of plane " + std::to_string(s0) + " with its slab's " + std::to_string(one - g0) +
                                " planes holds " + (need ? mebibytes(std::size_t(need)) : "more than " + mebibytes(left)) +
                                ", where the limit leaves " + mebibytes(left) + " beside the samples held and the working memory" +
                                (need > left ? ": " + mebibytes(std::size_t(need) - left) + " more than the limit" : std::string()));
                }
            }
            most_planes = std::max(most_planes, g1 - g0);
            if (g1 == nz) hi_corner_below = high_corner_below(grid, window + (g0 - h0) * plane_bytes, g0, g1, options.iso);
            if (slabs == 0) {
                info = slab_info;
                if (!info.fallback.empty())
                    std::fprintf(stderr, "vkiso: no usable Vulkan device (%s); falling back to cpu\n", info.fallback.c_str());
                for (const std::string& note : info.notes) std::fprintf(stderr, "vkiso: note: %s\n", note.c_str());
            }
            for (const auto& [pass, sec] : slab_info.passes) {
                auto it = std::find_if(passes.begin(), passes.end(), [&](const auto& p) { return p.first == pass; });
                if (it == passes.end()) passes.emplace_back(pass, sec);
                else it->second += sec;
            }
            const PlaneOffset first = slab_info.plane_offsets.at(s0 - g0), last = slab_info.plane_offsets.at(s1 - g0);
            // The grid's id of a slab vertex is its id here plus `shift`, mod 2^32:
            // a vertex of the plane below s0 (the last slab's) comes out right too.
            const auto shift = std::uint32_t(vertices - first.vertices);
            if (vertices + (last.vertices - first.vertices) > (std::uint64_t(1) << 32))
                throw Error("extract: " + input + ": the mesh has more than 2^32 vertices, past its 32-bit indices");
            // The next slab's plan: the mesh a point of this slab's planes made,
            // half again for a surface that grows.
            const std::uint64_t made = mesh_bytes(mesh.vertex_count(), mesh.triangle_count());
            const double measured = double(made) / double((g1 - g0) * plane_points);
            // Its figures and its records, on the writer's thread while the next
            // slab is read and extracted.
            writer.write(made, [&, mesh = std::move(mesh), first, last, shift]() mutable {
                const auto write_start = Clock::now();
                figures.add(mesh.positions, mesh.indices.data() + 3 * first.triangles, last.triangles - first.triangles, shift);
                transform_mesh(mesh, world);
                if (a.inside == Inside::above) reverse_facing(mesh);
                for (std::uint64_t t = first.triangles; t < last.triangles; ++t) {
                    if (!framed) break;
                    const glm::dvec3 p(mesh.positions[mesh.indices[3 * t]]), q(mesh.positions[mesh.indices[3 * t + 1]]),
                        r(mesh.positions[mesh.indices[3 * t + 2]]);
                    world_area += 0.5 * glm::length(glm::cross(q - p, r - p));
                }
                if (vertex_part) {
                    // The records as write_ply lays them out (io::kPlyVertexBytes, kPlyFaceBytes).
                    const std::size_t per_block = records.size() / io::kPlyVertexBytes;
                    for (std::uint64_t v = first.vertices; v < last.vertices;) {
                        const std::size_t n = std::size_t(std::min<std::uint64_t>(per_block, last.vertices - v));
                        for (std::size_t i = 0; i < n; ++i) {
                            std::memcpy(&records[24 * i], &mesh.positions[v + i], 12);
                            std::memcpy(&records[24 * i + 12], &mesh.normals[v + i], 12);
                        }
                        vertex_part->append(records.data(), 24 * n);
                        v += n;
                    }
                    const std::size_t faces_per_block = records.size() / io::kPlyFaceBytes;
                    for (std::uint64_t t = first.triangles; t < last.triangles;) {
                        const std::size_t n = std::size_t(std::min<std::uint64_t>(faces_per_block, last.triangles - t));
                        for (std::size_t i = 0; i < n; ++i) {
                            records[13 * i] = 3;
                            std::uint32_t ids[3];
                            for (int c = 0; c < 3; ++c) ids[c] = mesh.indices[3 * (t + i) + std::size_t(c)] + shift;
                            std::memcpy(&records[13 * i + 1], ids, 12);
                        }
                        face_part->append(records.data(), 13 * n);
                        t += n;
                    }
                }
                write_seconds += seconds_since(write_start);
            });
            vertices += last.vertices - first.vertices;
            triangles += last.triangles - first.triangles;
            mesh_per_point = std::max(kFirstMeshBytesPerPoint / 4, 1.5 * measured);
            ++slabs;
            progress->stage("streaming: " + std::to_string(s1) + " of " + std::to_string(nz) + " planes read, " +
                            std::to_string(triangles) + " triangles written");
            progress->update(double(s1) / double(nz));
        }
        k0 = k1;
    }
    writer.finish();
    windows.release();
    if (check_f32) check_range(lo, hi, grid.spacing, input);
    const measure::SurfaceFigures grid_figures = figures.finish(hi_corner_below);
    const double area = framed ? world_area : grid_figures.area;

    // --- the file: the header, then the two parts ---------------------------
    if (vertex_part) {
        progress->stage("writing " + a.out);
        const auto join_start = Clock::now();
        const double total = double(vertex_part->size() + face_part->size());
        io::write_atomically(a.out, [&](std::ostream& out) {
            out << io::ply_header(std::size_t(vertices), std::size_t(triangles), {a.space.note(from_file)});
            vertex_part->copy_to(out, [&](std::size_t n) { progress->update(double(n) / total); });
            const double before = double(vertex_part->size());
            face_part->copy_to(out, [&](std::size_t n) { progress->update((before + double(n)) / total); });
        });
        write_seconds += seconds_since(join_start);
        vertex_part.reset(), face_part.reset();
    }
    progress.reset();

    const double det = std::abs(glm::determinant(glm::dmat3(world)));
    const double below = grid_figures.volume * det, above = measure::box_volume(box) * det - below;
    const std::array<std::size_t, 3> dims = {nx, ny, nz};
    if (a.json) {
        nlohmann::json j = {{"object", a.object},
                            {"input", input},
                            {"method", a.method},
                            {"iso", a.options.iso},
                            {"grid", dims},
                            {"device", info.device},
                            {"triangles", triangles},
                            {"vertices", vertices},
                            {"area", area},
                            {"volume_below_iso", below},
                            {"volume_above_iso", above},
                            {"seconds", extract_seconds},
                            {"setup_seconds", info.setup_seconds},
                            {"phase_seconds",
                             {{"setup", setup_seconds},
                              {"read", read_seconds},
                              {"extract", extract_seconds},
                              {"write", write_seconds},
                              {"total", seconds_since(start)}}},
                            {"output", a.out},
                            {"frame", frame},
                            {"space", a.space.note(from_file)},
                            {"inside", inside_name(a.inside)},
                            {"notes", info.notes},
                            {"streamed",
                             {{"memory_limit", a.memory_limit},
                              {"slabs", slabs},
                              {"most_planes_held", most_planes},
                              {"reading", reading},
                              {"resident_bytes_before_slabs", held_now},
                              {"peak_resident_bytes", peak_resident_bytes()}}}};
        if (!info.fallback.empty()) j["device_fallback"] = info.fallback;
        for (const auto& [pass, seconds] : passes) j["pass_seconds"][pass] = seconds;
        print_json(j);
    } else {
        std::printf("%s %s on %zux%zux%zu (%s): %llu triangles, %llu vertices, area %.4f, volume below iso %.4f, "
                    "above %.4f, %.3f s%s%s (streamed: %zu slabs within %s)\n",
                    a.method.c_str(), input.c_str(), nx, ny, nz, info.device.c_str(), (unsigned long long)triangles,
                    (unsigned long long)vertices, area, below, above, extract_seconds, a.out.empty() ? "" : " -> ",
                    a.out.c_str(), slabs, mebibytes(a.memory_limit).c_str());
    }
}

}  // namespace vkiso::cli
