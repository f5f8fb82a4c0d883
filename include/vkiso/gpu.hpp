// vkiso's GPU API, for programs that keep a Vulkan device of their own or
// extract many times on one: a Context (made by vkiso, or adopting the
// application's instance, device and queue), an Extractor that owns the
// pipelines and working memory, volumes kept resident on the device, and
// extraction recorded into the application's command buffer, drawn from its
// own buffers with no count or vertex coming back to the host.
//
// Requirements of a device: Vulkan 1.2, a queue family with compute, and
// subgroup arithmetic in compute shaders (VK_SUBGROUP_FEATURE_ARITHMETIC_BIT);
// no device feature or extension needs enabling for extraction (smoothing on
// the device, Extractor::smooth, needs shaderFloat64). Where vkiso makes the
// device itself it enables VK_EXT_external_memory_host and shaderFloat64
// when offered, the former to read the caller's samples in place on
// unified-memory devices. The limits vkiso
// relies on are read from the device, never assumed; adopting a device that
// lacks one throws vkiso::Error naming it.
//
// Errors: every function here throws vkiso::Error with a one-line message;
// every VkResult is checked.
#pragma once

#include <vkiso/post.hpp>  // TaubinOptions, GridFaces (the structs only: vkiso does not link vkiso_post)
#include <vkiso/vkiso.hpp>

#include <vulkan/vulkan.h>

#include <cstdint>
#include <filesystem>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace vkiso::vk {
class Buffer;
}

namespace vkiso::gpu {

// VkPhysicalDeviceType as vkiso tells devices apart: a CPU device (lavapipe)
// computes in the host's own memory and cores; the others are GPUs (gpu:K).
enum class DeviceType { discrete, integrated, virtual_gpu /* "virtual" */, cpu, other };
// "discrete", "integrated", "virtual", "cpu" or "other", as vkiso devices prints it.
std::string_view device_type_name(DeviceType type);

// What vkiso knows about a Vulkan device (vkiso devices).
struct DeviceInfo {
    std::uint32_t index = 0;     // in vkEnumeratePhysicalDevices order
    std::string name;            // e.g. "llvmpipe (LLVM 15.0.6, 256 bits)"
    DeviceType type = DeviceType::other;
    std::string driver;          // driver name, e.g. "llvmpipe"
    std::string driver_info;     // driver version text
    std::string api_version;     // e.g. "1.3.230"
    bool lavapipe = false;       // Mesa's software rasteriser (VK_DRIVER_ID_MESA_LLVMPIPE)
    bool usable = false;         // Vulkan 1.2, a compute queue, subgroup arithmetic
    std::string why_unusable;
    std::uint32_t subgroup_size = 0;
    bool subgroup_arithmetic = false;
    std::uint64_t max_storage_buffer_range = 0;
    std::uint64_t max_memory_allocation_size = 0;
    std::uint64_t device_local_heap_bytes = 0;
    std::uint32_t gpu_ordinal = 0;  // K in gpu:K, for non-CPU devices
    // The shaders can ask for fp32 denormals to be kept (DenormPreserve); then
    // positions and normals match the reference bit for bit even where an
    // intermediate is denormal. Topology never depends on it (core/denormal.hpp).
    bool denorm_preserve = false;
    // shaderFloat64, which Extractor::smooth needs (it computes in double, as
    // the CPU does): offered by the device (list_devices), and in a Context's
    // info() also enabled on it. vkiso enables it on the devices it makes
    // where offered; an adopted device says so in AdoptedDevice::shader_float64.
    bool float64 = false;
};

// How a buffer's memory is used, which decides its memory type.
enum class MemoryUse {
    working,   // read and written by shaders: device-local; mapped where that memory is also host-visible and cached
    upload,    // staging the host writes and the device copies from: host-visible, coherent
    readback,  // staging the device copies into and the host reads: host-visible, cached where offered
};

// A memory type picked for a use, and what the host may do with it.
struct MemoryChoice {
    std::uint32_t type = 0;
    bool mappable = false;  // host-visible: vkiso maps it
    bool coherent = false;  // host-coherent: no flush or invalidate needed
};

struct ContextOptions {
    // auto (a real GPU, else lavapipe), lavapipe, gpu (the first real GPU) or gpu:K.
    std::string device = "auto";
    // Enable the Khronos validation layer, with synchronization validation,
    // and record every message it sends. Also enabled by the environment
    // variable VKISO_VALIDATION=1.
    bool validation = false;
    // Move data through staging buffers even where device memory is
    // host-visible (lavapipe, integrated GPUs), as on a discrete GPU; also
    // VKISO_FORCE_STAGING=1. For testing the discrete path.
    bool force_staging = false;
    // Refuse allocations that would take vkiso's device memory past this many
    // bytes, as a full device would (0: no budget but the device's own).
    std::uint64_t memory_budget = 0;
    // Take a queue family with graphics as well as compute (for drawing the
    // extraction on the same queue, as vkiso render does), instead of the
    // compute-only family preferred otherwise. Throws vkiso::Error naming the
    // device when it has none.
    bool graphics = false;
};

// Handles an application hands in (the embedding path). vkiso does not
// destroy them; the queue family must support compute.
struct AdoptedDevice {
    VkInstance instance = VK_NULL_HANDLE;
    VkPhysicalDevice physical_device = VK_NULL_HANDLE;
    VkDevice device = VK_NULL_HANDLE;
    std::uint32_t queue_family = 0;
    VkQueue queue = VK_NULL_HANDLE;
    // Whether `device` was created with VkPhysicalDeviceFeatures::shaderFloat64
    // enabled: Extractor::smooth needs it, and vkiso cannot ask a device what
    // it was created with (false: smooth() throws, naming the feature).
    bool shader_float64 = false;
};

class Context {
public:
    // Creates an instance and a device chosen by options.device. Throws
    // vkiso::Error naming the device asked for and the devices found when none
    // matches.
    explicit Context(const ContextOptions& options = {});
    // Uses the application's own handles; destroys nothing of theirs.
    explicit Context(const AdoptedDevice& adopted);
    ~Context();
    Context(const Context&) = delete;
    Context& operator=(const Context&) = delete;

    VkInstance instance() const { return instance_; }
    VkPhysicalDevice physical_device() const { return physical_; }
    VkDevice device() const { return device_; }
    VkQueue queue() const { return queue_; }
    std::uint32_t queue_family() const { return queue_family_; }
    const DeviceInfo& info() const { return info_; }
    const VkPhysicalDeviceLimits& limits() const { return limits_; }
    double timestamp_period_ns() const { return limits_.timestampPeriod; }
    // Whether the compute queue writes timestamps (for per-pass timings).
    bool has_timestamps() const { return timestamps_; }

    // The memory type for `use` among `allowed_bits`. Working memory is
    // mapped only where device-local memory is also host-visible, coherent
    // and cached (lavapipe, integrated GPUs): reading a discrete card's BAR
    // is slow, and without resizable BAR that heap holds only 256 MiB.
    MemoryChoice memory_type(std::uint32_t allowed_bits, MemoryUse use) const;
    // Whether working buffers are mapped, so the host reads and writes them
    // directly instead of through staging buffers.
    bool maps_working_memory() const { return maps_working_; }

    // Whether buffers may alias host memory in place (Buffer::import_host):
    // only on a device whose working memory is the host's (lavapipe,
    // integrated GPUs) and that offers VK_EXT_external_memory_host. The
    // alignment, in bytes, of what may be imported; 0 where nothing may.
    std::uint64_t host_import_alignment() const { return host_import_alignment_; }
    PFN_vkGetMemoryHostPointerPropertiesEXT host_pointer_properties() const { return host_pointer_properties_; }

    // Messages the validation layer has sent so far (empty when it is off).
    std::vector<std::string> validation_messages() const;
    // The messages so far, forgetting them (for a test that provokes one).
    std::vector<std::string> take_validation_messages();
    bool validation_enabled() const { return messenger_ != VK_NULL_HANDLE; }

    // Records commands with `record`, submits them and waits for the queue.
    template <class Record>
    void submit_and_wait(Record record);

    VkCommandBuffer begin_commands();
    void end_submit_wait(VkCommandBuffer cmd);

private:
    // Device memory vkiso holds, checked against ContextOptions::memory_budget:
    // every allocation of vkiso's goes through vk::Buffer (src/vk/buffer.hpp).
    friend class vk::Buffer;
    void reserve_memory(std::uint64_t bytes);
    void release_memory(std::uint64_t bytes) { allocated_ -= bytes; }

    void create_device(bool graphics);
    void read_device_properties();  // limits, memory types, timestamp support
    void release();  // destroys what this context owns; safe to call twice
    void create_command_pool();

    bool owns_ = true;
    VkInstance instance_ = VK_NULL_HANDLE;
    VkDebugUtilsMessengerEXT messenger_ = VK_NULL_HANDLE;
    VkPhysicalDevice physical_ = VK_NULL_HANDLE;
    VkDevice device_ = VK_NULL_HANDLE;
    VkQueue queue_ = VK_NULL_HANDLE;
    std::uint32_t queue_family_ = 0;
    VkCommandPool pool_ = VK_NULL_HANDLE;
    VkFence fence_ = VK_NULL_HANDLE;
    DeviceInfo info_;
    VkPhysicalDeviceLimits limits_{};
    VkPhysicalDeviceMemoryProperties memory_{};
    bool timestamps_ = false;
    bool force_staging_ = false;
    bool maps_working_ = false;
    std::uint64_t host_import_alignment_ = 0;
    PFN_vkGetMemoryHostPointerPropertiesEXT host_pointer_properties_ = nullptr;
    std::uint64_t budget_ = 0, allocated_ = 0;

    mutable std::mutex messages_mutex_;
    std::vector<std::string> messages_;
    static VKAPI_ATTR VkBool32 VKAPI_CALL on_message(VkDebugUtilsMessageSeverityFlagBitsEXT,
                                                     VkDebugUtilsMessageTypeFlagsEXT,
                                                     const VkDebugUtilsMessengerCallbackDataEXT*, void*);
};


// What to pass to --device to get this device: "lavapipe", "gpu:K", or ""
// for a CPU driver other than lavapipe.
std::string select_as(const DeviceInfo& info);
// How output names the device: select_as, with the device's name for GPUs.
std::string device_label(const DeviceInfo& info);

// Thrown when a device allocation fails (or would pass the budget): the
// extractor answers with thinner slabs before it gives up.
struct OutOfDeviceMemory : Error {
    using Error::Error;
};

// Every Vulkan device vkiso can see, usable or not. Throws vkiso::Error when
// there is no Vulkan loader or driver at all.
std::vector<DeviceInfo> list_devices();

template <class Record>
void Context::submit_and_wait(Record record) {
    VkCommandBuffer cmd = begin_commands();
    record(cmd);
    end_submit_wait(cmd);
}


// --- extraction ---------------------------------------------------------------

// Where the time of one extraction went, pass by pass, and what it counted.
// `passes`: seconds by name, in the order the passes run, summed over slabs:
// "upload" and "readback" (the host's copies of the samples and of the
// mesh) and the GPU's "ranges" (the min/max structure; zero on a resident
// volume), "select" (with its scan and COMPACT), "classify", "scan" (the
// batches' scan and TOTALS) and "generate", from timestamp queries (zero
// where the queue has none). `counts`: "slabs", and "active_points" (the
// points of active spans, summed over slabs).
struct PassReport {
    std::vector<std::pair<std::string, double>> passes;
    std::vector<std::pair<std::string, std::uint64_t>> counts;
    // The seconds of the pass, or the count, of that name; 0 where there is none.
    double seconds(std::string_view name) const;
    std::uint64_t count(std::string_view name) const;
};

class Engine;
struct ResidentData;

// A volume uploaded once (Extractor::upload), with its min/max structure,
// for any number of extractions at new iso-values and methods: neither the
// samples move again nor their ranges are recomputed. Move-only; it holds
// device memory of the Context it was made on, which must outlive it.
class ResidentVolume {
public:
    ResidentVolume();
    ~ResidentVolume();
    ResidentVolume(ResidentVolume&&) noexcept;
    ResidentVolume& operator=(ResidentVolume&&) noexcept;

    std::size_t nx = 0, ny = 0, nz = 0;
    glm::vec3 spacing{1.0f}, origin{0.0f};
    std::size_t first_plane = 0;  // VolumeView::first_plane
    SampleType type = SampleType::f32;

    // Buffers of z-planes, each within one storage binding (1 for any volume
    // one binding holds).
    std::size_t chunk_count() const;
    // Device memory it holds: samples in their own type, and their ranges.
    std::uint64_t device_bytes() const;

private:
    friend class Engine;
    std::unique_ptr<ResidentData> data_;
};

// A range of one of the caller's buffers: `size` bytes from `offset`.
struct BufferRange {
    VkBuffer buffer = VK_NULL_HANDLE;
    VkDeviceSize offset = 0;
    VkDeviceSize size = 0;
};

// What Extractor::record writes, in device memory (native byte order):
//
//   vertices  24 bytes a vertex: float position[3], float normal[3], in the
//             order of Mesh (the reference's order); capacity size / 24
//   indices   3 uint32 a triangle, counter-clockwise seen from the side of
//             higher values; capacity size / 12 triangles
//   draw      one VkDrawIndexedIndirectCommand (20 bytes): indexCount =
//             3 * triangles, instanceCount 1, the rest 0; indexCount 0 when
//             the mesh overflowed, so a draw never reads unwritten indices
//   status    one DrawStatus (16 bytes)
//
// Usage each buffer needs: STORAGE_BUFFER for all four (vkiso's shaders
// write them), plus what the caller draws with (VERTEX_BUFFER, INDEX_BUFFER,
// INDIRECT_BUFFER) and TRANSFER_SRC on the status for Extractor::read_status.
// Every offset is a multiple of the device's minStorageBufferOffsetAlignment
// and every size at most maxStorageBufferRange.
struct DrawTarget {
    BufferRange vertices, indices, draw, status;
};

// The device-side status word of a recorded extraction.
struct DrawStatus {
    std::uint32_t overflow = 0;   // 1: the mesh did not fit; nothing was written past a buffer's range
    std::uint32_t vertices = 0;   // the mesh's counts, whether or not they fit
    std::uint32_t triangles = 0;
    std::uint32_t pad = 0;
};

// Output buffers that vkiso allocates (Extractor::allocate) in device-local
// memory of the Context, freed with this object.
class DrawBuffers {
public:
    DrawBuffers();
    ~DrawBuffers();
    DrawBuffers(DrawBuffers&&) noexcept;
    DrawBuffers& operator=(DrawBuffers&&) noexcept;
    const DrawTarget& target() const { return target_; }
    std::uint64_t vertex_capacity() const { return target_.vertices.size / 24; }
    std::uint64_t triangle_capacity() const { return target_.indices.size / 12; }

private:
    friend class Extractor;
    struct Owned;
    std::unique_ptr<Owned> owned_;
    DrawTarget target_;
};

// The extractor: pipelines (built when a method is first used, through a
// pipeline cache on disk where the driver honours one), working buffers
// reused across extractions, and the passes that compose them:
//
//   RANGES   min/max of each segment of 64 samples of an x-row, and of
//            each of its spans of 8 as two 4-bit steps within it,
//            NEIGHBOURHOOD: of what each segment's points read, and
//            BRICKS: of 64 segments of a plane together (once per volume)
//   SELECT   bricks whose range straddles the iso-value, in them the
//            segments whose neighbourhood does, and in those the spans
//            whose steps over it do, counted per brick
//   SCAN     the bricks' counts; COMPACT: the list of active spans, in order
//   CLASSIFY what each point of a batch of 8 active spans owns, and per
//            batch a list of those that own any
//   SCAN     where each batch writes; TOTALS: the counts and the draw command
//   GENERATE the writing, by each batch's listed points, at the index
//            the reference gives each vertex
//
// One Extractor runs one extraction at a time: it is not thread-safe, and
// after record() it must not be used again until the caller's command
// buffer has completed (its working buffers and descriptor set are in use).
class Extractor {
public:
    // `pipeline_cache`: the file that keeps pipelines between processes
    // (a per-device file under $XDG_CACHE_HOME/vkiso unless given; an empty
    // path keeps them in memory only).
    explicit Extractor(Context& context);
    Extractor(Context& context, const std::filesystem::path& pipeline_cache);
    ~Extractor();
    Extractor(const Extractor&) = delete;
    Extractor& operator=(const Extractor&) = delete;

    // The reference's mesh, byte for byte on lavapipe, on the volume's grid:
    // its frame is not applied here (vkiso::Device applies it, and record()
    // leaves it to the caller's model matrix). Validates the volume first. Samples go to the device in their own type; volumes larger
    // than one storage binding are extracted in slabs of z-planes.
    // With `planes`, also where each z-plane's share of the mesh starts;
    // with `report`, where its time went (PassReport; what it held is replaced);
    // with `mesh_limit`, MeshOverLimit where the host's mesh would pass it
    // (ExtractOptions::mesh_limit), before it grows past it.
    Mesh extract(const VolumeView& volume, float iso, Method method, PassReport* report = nullptr,
                 std::vector<PlaneOffset>* planes = nullptr, std::uint64_t mesh_limit = 0);

    // Uploads `volume` (validated first) and builds its min/max structure.
    // Throws vkiso::Error when the device cannot hold it.
    ResidentVolume upload(const VolumeView& volume);
    // The same mesh as extract(VolumeView) at that iso-value and method,
    // with no upload and no RANGES pass.
    Mesh extract(const ResidentVolume& volume, float iso, Method method, PassReport* report = nullptr,
                 std::vector<PlaneOffset>* planes = nullptr);

    // A label map's surface of the label whose samples equal `label`
    // (discrete Marching Cubes, docs/labels.md): the mesh extract_labels()
    // gives that label on the CPU, byte for byte on lavapipe, on the grid
    // and facing into the label (LabelOptions::inside below). The resident
    // volume's min/max structure serves every label: upload once, extract
    // each label in turn.
    Mesh extract_label(const VolumeView& volume, float label, bool shared_faces = true, PassReport* report = nullptr);
    Mesh extract_label(const ResidentVolume& volume, float label, bool shared_faces = true, PassReport* report = nullptr);

    // Records the extraction of `volume` at `iso` with `method` into the
    // caller's command buffer `cmd` (recording, from a pool of a queue family
    // with compute, on this Context's device), writing `target` (DrawTarget
    // says its layout). Nothing is submitted and nothing comes back: the
    // caller submits `cmd`, then draws with
    //     vkCmdDrawIndexedIndirect(draw.buffer, draw.offset, 1, 20)
    // after a barrier from VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT /
    // VK_ACCESS_SHADER_WRITE_BIT to its stages that read them
    // (VK_PIPELINE_STAGE_DRAW_INDIRECT_BIT / INDIRECT_COMMAND_READ, VERTEX_INPUT /
    // INDEX_READ and VERTEX_ATTRIBUTE_READ, or TRANSFER / TRANSFER_READ). vkiso's
    // commands begin with a barrier after every earlier compute and transfer
    // write on the queue; earlier reads of `target` by other stages (the last
    // frame's draw) the caller orders before COMPUTE_SHADER itself. A mesh
    // larger than the target is never written past it: DrawStatus::overflow
    // says so, with the counts it needed.
    //
    // The volume's extraction must fit one slab: its samples in one storage
    // binding and its working memory within the device's limits (any volume
    // up to hundreds of millions of samples on a desktop GPU); a larger one
    // throws vkiso::Error naming the limit, and extract() slabs it instead.
    void record(VkCommandBuffer cmd, const ResidentVolume& volume, float iso, Method method, const DrawTarget& target);

    // Records Taubin smoothing (vkiso::smooth_taubin, the same options and
    // grid faces, may be null) of the mesh that record() wrote into `target`
    // into `cmd`, after it: the positions smoothed in place, the normals
    // recomputed, the indices and draw command unchanged. The mesh never
    // leaves the device: its counts are read from target.status on the
    // device, and a mesh that overflowed is left as it is. On lavapipe the
    // bytes are smooth_taubin's on the host's copy of the same mesh; other
    // devices compute the same operations in the same order in double
    // (shaderFloat64 is required: DeviceInfo::float64), equal wherever their
    // double division and square root round correctly.
    //
    // Synchronisation as record(): its commands begin with a barrier after
    // every earlier compute and transfer write on the queue (record()'s
    // included) and end with compute-shader writes of target.vertices.
    // Working memory: about 116 bytes per vertex of the target's capacity
    // and 36 per triangle, kept by the Extractor for the next call; each
    // buffer within maxStorageBufferRange (else vkiso::Error naming it). As
    // with record(), one smooth() per submission until its commands have
    // completed. Throws vkiso::Error for options out of range (as
    // smooth_taubin does) or a device without shaderFloat64.
    void smooth(VkCommandBuffer cmd, const DrawTarget& target, const TaubinOptions& options, const GridFaces* faces = nullptr);
    // The same for windowed-sinc smoothing (vkiso::smooth_windowed_sinc, its
    // coefficients computed on the host as the CPU computes them): a pass per
    // term of its Chebyshev sum; its options checked as smooth_windowed_sinc
    // checks them.
    void smooth(VkCommandBuffer cmd, const DrawTarget& target, const SincOptions& options, const GridFaces* faces = nullptr);

    // The mesh in `target` after its command buffer has completed (vertices,
    // normals and indices as DrawStatus counts them; empty where it
    // overflowed): copied back through a staging buffer (submits and waits).
    Mesh read_mesh(const DrawTarget& target);

    // The resident path's mesh smoothed on the device: record() into
    // buffers of the extractor's sized to the mesh (a first recording counts
    // it), smooth(), then one read back. The bytes of
    // smooth_taubin(extract(volume, iso, method), options, faces) on lavapipe.
    Mesh extract_smoothed(const ResidentVolume& volume, float iso, Method method, const TaubinOptions& options,
                          const GridFaces* faces = nullptr);
    Mesh extract_smoothed(const ResidentVolume& volume, float iso, Method method, const SincOptions& options,
                          const GridFaces* faces = nullptr);

    // Output buffers for record(): room for `vertices` and `triangles`, with
    // `usage` added to what record() needs (e.g. VERTEX_BUFFER | INDEX_BUFFER
    // | INDIRECT_BUFFER to draw them).
    DrawBuffers allocate(std::uint64_t vertices, std::uint64_t triangles, VkBufferUsageFlags usage);
    // The status word of a recorded extraction, read back once the caller's
    // command buffer has completed (submits a copy and waits).
    DrawStatus read_status(const DrawTarget& target);

    // Builds the pipelines an extraction of `type` samples with `method`
    // needs now, rather than during it.
    void prepare(Method method, SampleType type = SampleType::f32);
    std::size_t pipelines_built() const;
    // Whether the pipeline cache was read from its file (else it starts empty).
    bool pipeline_cache_loaded() const;
    // Why an existing cache file was skipped (not a regular file of this
    // user's, too large, another device's, ...), for the caller to show;
    // empty when there is nothing to say. A cache file never fails anything.
    const std::string& pipeline_cache_note() const;

    // How the passes read samples: true reads them through uniform texel
    // buffers wherever a slab's samples fit maxTexelBufferElements (the
    // default on a CPU device such as lavapipe, whose llvmpipe loads storage
    // buffers lane by lane but gathers texel fetches as vectors); false
    // reads storage buffers (the default on GPUs). The environment variable
    // VKISO_TEXEL_READS=1 or 0 sets the default. Both give the same bytes;
    // for tests of either. A resident volume keeps the choice it was
    // uploaded with.
    void set_texel_samples(bool texels);
    // Whether volumes of `type` are read through uniform texel buffers now.
    bool reads_texels(SampleType type) const;

private:
    friend struct EngineOf;  // the test hooks' way in (src/gpu/testing.hpp)
    std::unique_ptr<Engine> engine_;
};

}  // namespace vkiso::gpu
