#include "slab_source.hpp"

#include <io/volume/volume_formats.hpp>  // tiff_folder_slices
#include <objects/objects.hpp>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <optional>
#include <unistd.h>
#include <vector>

namespace vkiso::mpi {
namespace {

// The file's size, and its first and last 64 KiB (a header's bytes,
// whatever the format, and the end of the samples).
// A folder (a DICOM series or a TIFF stack): its files' names and sizes, in name
// order, and their total size.
std::pair<std::uint64_t, std::uint64_t> file_digest(const std::string& path) {
    std::error_code ec;
    if (std::filesystem::is_directory(path, ec)) {
        std::vector<std::pair<std::string, std::uint64_t>> files;
        for (std::filesystem::directory_iterator it(path, ec), end; !ec && it != end; it.increment(ec)) {
            std::error_code e2;
            if (it->is_regular_file(e2)) files.emplace_back(it->path().filename().string(), it->file_size(e2));
        }
        if (ec) throw Error(path + ": " + ec.message());
        std::sort(files.begin(), files.end());
        Digest d;
        std::uint64_t total = 0;
        for (const auto& [name, size] : files) d.text(name).value(size), total += size;
        return {total, d.get()};
    }
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) throw Error(path + ": " + std::strerror(errno));
    struct Closer {
        int fd;
        ~Closer() { ::close(fd); }
    } closer{fd};
    const off_t size = ::lseek(fd, 0, SEEK_END);
    if (size < 0) throw Error(path + ": " + std::strerror(errno));
    constexpr off_t kEnd = 64 << 10;
    std::vector<char> buf(std::size_t(std::min(size, kEnd)));
    Digest d;
    for (const off_t at : {off_t(0), std::max(off_t(0), size - kEnd)}) {
        for (std::size_t got = 0; got < buf.size();) {
            const ssize_t n = ::pread(fd, buf.data() + got, buf.size() - got, at + off_t(got));
            if (n < 0 && errno == EINTR) continue;
            if (n <= 0) throw Error(path + ": changed while it was read (" + (n < 0 ? std::strerror(errno) : "shorter") + ")");
            got += std::size_t(n);
        }
        d.bytes(buf.data(), buf.size());
    }
    return {std::uint64_t(size), d.get()};
}

class ObjectSource final : public SlabSource {
public:
    ObjectSource(const std::string& spec, const std::string& grid)
        : object_(objects::parse_object(spec)), dims_(objects::parse_grid(grid)) {}
    std::array<std::size_t, 3> dims() const override { return dims_; }
    Volume planes(PlaneRange p) const override { return objects::sample_object_planes(object_, dims_, p.begin, p.end); }
    std::string reading() const override { return "sampled, only the planes of each rank"; }
    // The object and grid are arguments, compared as such.
    InputDigest digest() const override { return {Digest().value(dims_).get(), 0, 0}; }

private:
    objects::Object object_;
    std::array<std::size_t, 3> dims_;
};

// A volume file of any format, raw included. Its header is read once (with
// every check vkiso extract makes of it); uncompressed samples are then read
// by offset, only the planes asked for (io::read_volume_planes); a gzip or
// zlib stream cannot be, so it is decoded whole once (the header read leaves
// it alone) and the planes copied.
class FileSource final : public SlabSource {
public:
    FileSource(const std::string& path, const io::RawOptions& raw, const std::string& series, io::FrameChoice frame)
        : path_(path), raw_(raw), series_(series), frame_(frame) {
        header_ = io::read_volume_planes(path_, raw_ptr(), {}, series_, frame_);
        io::pick_frame(header_.frames, frame_, nullptr, path_);  // a time series needs --volume T
        dims_ = header_.grid;
        if (header_.compressed) whole_ = io::read_volume_file(path_, raw_ptr(), {}, series_, frame_).volume;
    }
    std::array<std::size_t, 3> dims() const override { return dims_; }
    Volume planes(PlaneRange p) const override {
        if (whole_) return copy_planes(*whole_, p);
        return io::read_volume_planes(path_, raw_ptr(), {p.begin, p.end}, series_, frame_).volume;
    }
    std::string reading() const override {
        return whole_ ? "a compressed stream, decoded whole by each rank" : "by offset, only the planes of each rank";
    }
    const io::WorldFrame* world() const override { return &header_.world; }
    InputDigest digest() const override {
        const Volume& v = header_.volume;
        Digest grid;
        grid.value(dims_).text(header_.format).value(header_.stored).text(header_.frame).value(v.type);
        grid.value(v.spacing).value(v.origin).value(header_.world.matrix);
        const auto [size, bytes] = file_digest(path_);
        return {grid.get(), size, Digest().value(bytes).value(planes_digest()).get()};
    }

private:
    const io::RawOptions* raw_ptr() const { return io::given(raw_); }
    // The samples of the grid's first, middle and last planes.
    std::uint64_t planes_digest() const {
        Digest d;
        if (dims_[2] == 0) return d.get();
        for (const std::size_t k : {std::size_t(0), dims_[2] / 2, dims_[2] - 1}) {
            if (whole_) {
                const std::size_t plane = dims_[0] * dims_[1] * sample_size(whole_->type);
                d.bytes(static_cast<const unsigned char*>(whole_->data()) + k * plane, plane);
                continue;
            }
            const Volume v = io::read_volume_planes(path_, raw_ptr(), {k, k + 1}, series_, frame_).volume;
            d.bytes(v.data(), v.size() * sample_size(v.type));
        }
        return d.get();
    }
    std::string path_;
    io::RawOptions raw_;
    std::string series_;
    io::FrameChoice frame_;
    io::VolumeFile header_;  // no samples
    std::array<std::size_t, 3> dims_{};
    std::optional<Volume> whole_;
};

}  // namespace

std::unique_ptr<SlabSource> open_source(const std::string& file, const std::string& object, const std::string& grid,
                                        const io::RawOptions& raw, const std::string& series, io::FrameChoice frame) {
    if (object.empty() == file.empty()) throw Error("extract: give exactly one of FILE or --object NAME[:key=value,...]");
    if (!object.empty()) {
        if (io::given(raw))
            throw Error("extract: --raw-dims, --raw-type and --spacing describe a raw FILE, not an --object");
        if (!series.empty() || frame) throw Error("extract: --series and --volume choose from a FILE, not an --object");
        return std::make_unique<ObjectSource>(object, grid);
    }
    return std::make_unique<FileSource>(file, raw, series, frame);
}

}  // namespace vkiso::mpi
