#include "slab_source.hpp"

#include <io/file_bytes.hpp>
#include <io/volume/stored_type.hpp>
#include <io/volume/volume_formats.hpp>
#include <objects/objects.hpp>

#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <unistd.h>

namespace vkiso::mpi {
namespace {

class ObjectSource final : public SlabSource {
public:
    ObjectSource(const std::string& spec, const std::string& grid)
        : object_(objects::parse_object(spec)), dims_(objects::parse_grid(grid)) {}
    std::array<std::size_t, 3> dims() const override { return dims_; }
    Volume planes(PlaneRange p) const override { return objects::sample_object_planes(object_, dims_, p.begin, p.end); }

private:
    objects::Object object_;
    std::array<std::size_t, 3> dims_;
};

// Headerless samples: plane k starts at k * nx * ny * size, so a rank reads
// only its own bytes (pread), converted by the raw reader itself.
class RawSource final : public SlabSource {
public:
    RawSource(const std::string& path, const io::RawOptions& raw) : path_(path), raw_(raw) {
        const auto type = io::parse_stored_type(raw.type);
        if (!type) {
            (void)io::read_volume(path, &raw);  // throws the reader's own message
            throw Error(path + ": unknown raw sample type '" + raw.type + "'");
        }
        const io::Extent extent = io::checked_extent(raw.dims, *type, path);
        std::error_code ec;
        const auto size = std::filesystem::file_size(path, ec);
        // A missing file or one of the wrong size: the one-machine reader's error.
        if (ec || size != extent.bytes) (void)io::read_volume(path, &raw);
        plane_bytes_ = raw.dims[0] * raw.dims[1] * io::stored_size(*type);
    }
    ~RawSource() override = default;
    std::array<std::size_t, 3> dims() const override { return raw_.dims; }
    Volume planes(PlaneRange p) const override {
        std::string bytes(p.size() * plane_bytes_, '\0');
        const int fd = ::open(path_.c_str(), O_RDONLY | O_CLOEXEC);
        if (fd < 0) throw Error("cannot read '" + path_ + "': " + std::strerror(errno));
        std::size_t done = 0;
        while (done < bytes.size()) {
            const ssize_t n = ::pread(fd, bytes.data() + done, bytes.size() - done, off_t(p.begin * plane_bytes_ + done));
            if (n <= 0) {
                const std::string why = n == 0 ? "it ended early" : std::strerror(errno);
                ::close(fd);
                throw Error("cannot read planes " + std::to_string(p.begin) + "-" + std::to_string(p.end - 1) + " of '" +
                            path_ + "': " + why);
            }
            done += std::size_t(n);
        }
        ::close(fd);
        io::RawOptions slab = raw_;
        slab.dims[2] = p.size();
        return io::parse_raw(bytes, path_, slab).volume;
    }

private:
    std::string path_;
    io::RawOptions raw_;
    std::size_t plane_bytes_ = 0;
};

class WholeFileSource final : public SlabSource {
public:
    explicit WholeFileSource(const std::string& path) : volume_(io::read_volume(path)) {}
    std::array<std::size_t, 3> dims() const override { return {volume_.nx, volume_.ny, volume_.nz}; }
    Volume planes(PlaneRange p) const override { return copy_planes(volume_, p); }

private:
    Volume volume_;
};

}  // namespace

std::unique_ptr<SlabSource> open_source(const std::string& file, const std::string& object, const std::string& grid,
                                        const io::RawOptions& raw) {
    if (object.empty() == file.empty()) throw Error("extract: give exactly one of FILE or --object NAME[:key=value,...]");
    if (!object.empty()) {
        if (!raw.type.empty())
            throw Error("extract: --raw-dims, --raw-type and --spacing describe a raw FILE, not an --object");
        return std::make_unique<ObjectSource>(object, grid);
    }
    if (!raw.type.empty()) return std::make_unique<RawSource>(file, raw);
    return std::make_unique<WholeFileSource>(file);
}

}  // namespace vkiso::mpi
