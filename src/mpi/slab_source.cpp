#include "slab_source.hpp"

#include <objects/objects.hpp>

#include <optional>

namespace vkiso::mpi {
namespace {

class ObjectSource final : public SlabSource {
public:
    ObjectSource(const std::string& spec, const std::string& grid)
        : object_(objects::parse_object(spec)), dims_(objects::parse_grid(grid)) {}
    std::array<std::size_t, 3> dims() const override { return dims_; }
    Volume planes(PlaneRange p) const override { return objects::sample_object_planes(object_, dims_, p.begin, p.end); }
    std::string reading() const override { return "sampled, only the planes of each rank"; }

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
    FileSource(const std::string& path, const io::RawOptions& raw) : path_(path), raw_(raw) {
        const io::VolumeFile header = io::read_volume_planes(path_, raw_ptr(), {});
        dims_ = header.grid;
        if (header.compressed) whole_ = io::read_volume(path_, raw_ptr());
    }
    std::array<std::size_t, 3> dims() const override { return dims_; }
    Volume planes(PlaneRange p) const override {
        if (whole_) return copy_planes(*whole_, p);
        return io::read_volume_planes(path_, raw_ptr(), {p.begin, p.end}).volume;
    }
    std::string reading() const override {
        return whole_ ? "a compressed stream, decoded whole by each rank" : "by offset, only the planes of each rank";
    }

private:
    const io::RawOptions* raw_ptr() const { return raw_.type.empty() ? nullptr : &raw_; }
    std::string path_;
    io::RawOptions raw_;
    std::array<std::size_t, 3> dims_{};
    std::optional<Volume> whole_;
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
    return std::make_unique<FileSource>(file, raw);
}

}  // namespace vkiso::mpi
