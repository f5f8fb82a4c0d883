// vkiso-mpi extract: `vkiso extract` over MPI ranks, each extracting a slab
// of z-planes on its own device, all writing one PLY file, byte for byte the
// file `vkiso extract -o` writes on one machine (slabs.hpp says why).
// docs/mpi.md says what it promises.
//
//   0. The ranks agree that they were given the same arguments and input
//      (check_started_alike), or all refuse.
//   1. Every rank reads an even share of planes and estimates their work
//      (plane_work); the work is gathered and every rank computes the same
//      split (split_planes).
//   2. Each rank reads its slab (its planes and kSlabMargin around them),
//      checks it (the one-machine checks, with the grid's sample indices),
//      extracts it with plane offsets and cuts out its piece.
//   3. Offsets by MPI_Exscan over the pieces' counts; rank 0 writes the
//      header, every rank its vertices and faces at their offsets (MPI-IO,
//      collective, every count checked), into a temporary file renamed once
//      all have written. `vkiso-mpi clean` removes what SIGKILL leaves.
#include "collective.hpp"
#include "slabs.hpp"
#include "slab_source.hpp"

#include <cli/frame_report.hpp>
#include <cli/json_out.hpp>
#include <cli/no_empty_values.hpp>
#include <core/device.hpp>
#include <io/atomic_file.hpp>
#include <io/mesh/mesh_writers.hpp>
#include <objects/objects.hpp>
#include <vkiso/gpu.hpp>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <mpi.h>

#include <glm/geometric.hpp>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <sys/stat.h>
#include <thread>
#include <unistd.h>
#include <vector>

namespace vkiso::mpi {
namespace {

struct Args {
    std::string object, grid = "64", file, method = "mc", device = "auto", out;
    float iso = 0.0f;
    bool json = false;
    io::RawOptions raw;
    std::string raw_dims, raw_type, spacing;
    bool raw_big_endian = false;
    cli::OutputSpace space;
    std::string inside;  // as vkiso extract's --inside
    std::string series;  // a DICOM folder's series, as vkiso extract's --series
    std::string volume;  // a time series' volume T, as vkiso extract's --volume T
};

// --volume T: a volume's index (vkiso-mpi writes one file: no "all").
io::FrameChoice parse_volume(const std::string& text) {
    if (text.empty()) return {};
    std::size_t used = 0;
    unsigned long long t = 0;
    try {
        t = std::stoull(text, &used);
    } catch (const std::exception&) {
        used = 0;
    }
    if (used != text.size() || text.front() == '-')
        throw Error("--volume: '" + text + "' is not a volume index (0, 1, ...; vkiso-mpi writes one file, so not 'all')");
    return std::size_t(t);
}

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// For tests: VKISO_MPI_FAIL=RANK:STEP makes that rank fail at that step
// (read, extract, write), as a rank with an unreadable slab would.
void maybe_fail(const Comm& comm, const char* step) {
    const char* spec = std::getenv("VKISO_MPI_FAIL");
    if (!spec) return;
    const std::string s(spec), want = std::to_string(comm.rank()) + ":" + step;
    if (s == want) throw Error(std::string("injected failure at ") + step + " (VKISO_MPI_FAIL)");
}

// One GPU per rank where several are present (ranks on one node take them in
// turn); otherwise the device asked for.
std::string rank_device(const std::string& asked) {
    DeviceSpec spec;
    try {
        spec = parse_device(asked);
    } catch (const Error&) {
        return asked;  // extract() refuses it, with parse_device's message
    }
    const bool any_gpu = spec.kind == DeviceSpec::Kind::automatic || (spec.kind == DeviceSpec::Kind::gpu && !spec.has_ordinal);
    if (!any_gpu) return asked;
    std::vector<gpu::DeviceInfo> gpus;
    try {
        for (const auto& d : gpu::list_devices())
            if (d.usable && !gpu::select_as(d).empty() && gpu::select_as(d).rfind("gpu:", 0) == 0) gpus.push_back(d);
    } catch (const Error&) {
        return asked;  // no Vulkan here: extract() decides (auto falls back to cpu)
    }
    if (gpus.size() < 2) return asked;
    MPI_Comm node;
    MPI_Comm_split_type(MPI_COMM_WORLD, MPI_COMM_TYPE_SHARED, 0, MPI_INFO_NULL, &node);
    int local = 0;
    MPI_Comm_rank(node, &local);
    MPI_Comm_free(&node);
    return gpu::select_as(gpus[std::size_t(local) % gpus.size()]);
}

// The one-machine check of the samples' range over the spacing
// (VolumeView::validate), on the range of every rank's samples: a 2x2x2
// volume of the extremes has that range and gives that message.
void check_range(double lo, double hi, glm::vec3 spacing) {
    std::vector<float> extremes(8, float(lo));
    extremes[7] = float(hi);
    Volume v;
    v.nx = v.ny = v.nz = 2;
    v.spacing = spacing;
    v.samples = extremes;
    v.validate();
}

// This rank's host, as MPI names it.
std::string host_name() {
    char name[MPI_MAX_PROCESSOR_NAME] = {};
    int n = 0;
    MPI_Get_processor_name(name, &n);
    return std::string(name, std::size_t(std::max(n, 0)));
}

// --- every rank was started alike ------------------------------------------
//
// An MPMD launch (mpirun -np 1 A : -np 1 B) or a stale copy of the input on
// one node gives the ranks different grids: slabs that do not meet, indices
// that point nowhere, or a crash where the grids' sizes differ. So before
// any work the ranks compare digests of what decides the file. Not
// compared: --device (per rank by design), --json (only rank 0 prints) and
// FILE's path (nodes may mount the input at different places; its content
// is compared).
struct Digested {
    const char* what;
    bool input;  // the input's, or an argument's
    std::uint64_t digest;
};

std::vector<Digested> run_digests(const Args& a, Method method, const io::RawOptions& raw, const SlabSource& source) {
    const InputDigest in = source.digest();
    Digest raw_digest;
    raw_digest.value(raw.dims).text(raw.type).value(raw.spacing).value(raw.big_endian);
    return {{"FILE or --object", false, Digest().value(a.file.empty()).text(a.object).get()},
            {"--grid", false, a.object.empty() ? 0 : Digest().value(objects::parse_grid(a.grid)).get()},
            {"--method", false, Digest().value(method).get()},
            {"--iso", false, Digest().value(a.iso).get()},
            {"the raw options", false, raw_digest.get()},
            {"--series and --volume", false, Digest().text(a.series).text(a.volume).get()},
            {"--output", false, Digest().text(a.out).get()},
            {"grid or frame", true, in.grid},
            {"size", true, in.size},
            {"sampled bytes", true, in.bytes}};
}

// Throws the same error on every rank, naming each rank (and host) whose
// digests differ from rank 0's, and in what.
void check_started_alike(const Comm& comm, const std::vector<Digested>& mine) {
    const std::size_t n = mine.size(), ranks = std::size_t(comm.size());
    std::vector<std::uint64_t> digests, all(n * ranks);
    for (const Digested& d : mine) digests.push_back(d.digest);
    MPI_Allgather(digests.data(), int(n), MPI_UINT64_T, all.data(), int(n), MPI_UINT64_T, MPI_COMM_WORLD);
    constexpr std::size_t kHost = MPI_MAX_PROCESSOR_NAME;
    std::string host = host_name();
    host.resize(kHost, '\0');
    std::vector<char> hosts(kHost * ranks);
    MPI_Allgather(host.data(), int(kHost), MPI_CHAR, hosts.data(), int(kHost), MPI_CHAR, MPI_COMM_WORLD);
    const auto host_of = [&](std::size_t r) {
        const char* name = hosts.data() + r * kHost;
        return std::string(name, strnlen(name, kHost));
    };

    constexpr std::size_t kNamed = 8;  // ranks named in the message; the rest counted
    std::string differ;
    std::size_t differing = 0;
    for (std::size_t r = 1; r < ranks; ++r) {
        std::string args, input;
        for (std::size_t i = 0; i < n; ++i)
            if (all[r * n + i] != all[i]) {
                std::string& list = mine[i].input ? input : args;
                list += (list.empty() ? "" : ", ") + std::string(mine[i].what);
            }
        if (args.empty() && input.empty()) continue;
        if (++differing > kNamed) continue;
        differ += (differ.empty() ? "" : "; ") + ("rank " + std::to_string(r) + " (" + host_of(r) + ") in");
        if (!args.empty()) differ += " its arguments (" + args + ")";
        if (!args.empty() && !input.empty()) differ += " and";
        if (!input.empty()) differ += " its input (" + input + ")";
    }
    if (differing == 0) return;
    if (differing > kNamed) differ += "; and " + std::to_string(differing - kNamed) + " ranks more";
    throw Error("every rank must be given the same arguments and input, but these differ from rank 0's (" + host_of(0) +
                "): " + differ);
}

// --- the temporary file, and what killed runs left ------------------------
//
// The output is written beside the file it finally names, as
// TARGET.tmp-vkiso-mpi-HOST-PID (rank 0's host and process), and renamed
// over it. A signal that can run code removes it (io::TemporaryGuard, on
// every rank); SIGKILL cannot, so the name says whose it was: the next run
// writing TARGET, or `vkiso-mpi clean`, removes those whose writer is gone.
constexpr const char* kTemporaryTag = ".tmp-vkiso-mpi-";

std::string temporary_name(const std::filesystem::path& target, const std::string& host, long pid) {
    return target.string() + kTemporaryTag + host + "-" + std::to_string(pid);
}

// Whether process `pid` of this host is still a vkiso-mpi: not when it is
// gone, or when its id was reused by another program.
bool writer_running(long pid) {
    if (::kill(pid_t(pid), 0) != 0 && errno == ESRCH) return false;
    std::ifstream comm("/proc/" + std::to_string(pid) + "/comm");
    std::string name;
    if (!(comm >> name)) return true;  // cannot tell: keep its file
    return name == "vkiso-mpi";
}

struct Leftover {
    std::filesystem::path path;
    std::string host;
    long pid = 0;
};

// The temporaries of runs writing `target`, from any host.
std::vector<Leftover> find_leftovers(const std::filesystem::path& target) {
    const std::string prefix = target.filename().string() + kTemporaryTag;
    const std::filesystem::path dir = target.parent_path().empty() ? "." : target.parent_path();
    std::vector<Leftover> found;
    std::error_code ec;
    for (std::filesystem::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
        const std::string name = it->path().filename().string();
        if (name.compare(0, prefix.size(), prefix) != 0) continue;
        const std::string rest = name.substr(prefix.size());
        const std::size_t dash = rest.rfind('-');
        if (dash == std::string::npos || dash == 0 || rest.size() - dash - 1 > 9 ||
            rest.find_first_not_of("0123456789", dash + 1) != std::string::npos || dash + 1 == rest.size())
            continue;
        found.push_back({target.parent_path() / name, rest.substr(0, dash), std::stol(rest.substr(dash + 1))});
    }
    if (ec) throw Error("cannot look for leftovers of '" + target.string() + "' in '" + dir.string() + "': " + ec.message());
    return found;
}

// Removes the temporaries of runs writing `target` whose writer is gone (on
// this host: its process no longer runs vkiso-mpi); with `any_host`, those
// of other hosts too, whose processes this one cannot see. Says on `notes`
// what it removed and what it kept; returns how many it removed.
std::size_t remove_leftovers(const std::filesystem::path& target, const std::string& host, bool any_host, std::ostream& notes) {
    std::size_t removed = 0;
    for (const Leftover& l : find_leftovers(target)) {
        if (l.host == host && writer_running(l.pid)) {
            notes << "vkiso-mpi: kept " << l.path.string() << ": process " << l.pid << " is writing it\n";
            continue;
        }
        if (l.host != host && !any_host) {
            notes << "vkiso-mpi: kept " << l.path.string() << ": written from " << l.host
                  << "; `vkiso-mpi clean` there, or `vkiso-mpi clean --any-host` once no run writes it, removes it\n";
            continue;
        }
        std::error_code ec;
        std::filesystem::remove(l.path, ec);
        if (ec) throw Error("cannot remove '" + l.path.string() + "': " + ec.message());
        notes << "vkiso-mpi: removed " << l.path.string() << ", left by a run that was killed\n";
        ++removed;
    }
    return removed;
}

// --- writing, with every status checked -----------------------------------

std::string cannot_write(const std::string& out, const std::string& why) { return "cannot write '" + out + "': " + why; }

std::string mpi_error_text(int rc) {
    char text[MPI_MAX_ERROR_STRING] = {};
    int n = 0;
    MPI_Error_string(rc, text, &n);
    return std::string(text, std::size_t(std::max(n, 0)));
}

// Throws unless an MPI-IO write of `wanted` bytes wrote them all. Open MPI
// reports a full disk as a short count with MPI_SUCCESS (and prints its own
// line); errno, when the I/O layer left a telling one, says why.
void check_write(const std::string& out, const char* call, int rc, const MPI_Status& status, std::uint64_t wanted, int err) {
    int got = 0;
    if (rc == MPI_SUCCESS) MPI_Get_count(&status, MPI_BYTE, &got);
    if (rc == MPI_SUCCESS && got >= 0 && std::uint64_t(got) == wanted) return;
    const bool telling = err == ENOSPC || err == EDQUOT || err == EFBIG || err == EIO;
    const std::string why = rc != MPI_SUCCESS ? mpi_error_text(rc)
                            : telling         ? std::strerror(err)
                                              : "the write stopped short (is the disk full?)";
    throw Error(cannot_write(out, why + " (" + call + " wrote " + (rc == MPI_SUCCESS ? std::to_string(got) : "none") +
                                      " of " + std::to_string(wanted) + " bytes)"));
}

// Space for `bytes` in `tmp`, where the file system can give it
// (fallocate): a full disk or a quota then fails here, before anything is
// written, with its reason. Where it cannot say, the writes' checks find it
// (for tests, VKISO_TEST_NO_FALLOCATE=1 makes any file system such a one).
void reserve(const std::string& out, const std::string& tmp, std::uint64_t bytes) {
    if (std::getenv("VKISO_TEST_NO_FALLOCATE")) return;
    const int fd = ::open(tmp.c_str(), O_WRONLY | O_CLOEXEC | O_NOFOLLOW);
    if (fd < 0) throw Error(cannot_write(out, std::strerror(errno)));
    int rc = 0;
    do rc = ::fallocate(fd, FALLOC_FL_KEEP_SIZE, 0, off_t(bytes));
    while (rc != 0 && errno == EINTR);
    const int err = rc == 0 ? 0 : errno;
    ::close(fd);
    if (err == 0 || err == EOPNOTSUPP || err == ENOSYS || err == EINVAL) return;
    throw Error(cannot_write(out, std::string(std::strerror(err)) + " (" + std::to_string(bytes) + " bytes needed)"));
}

// Writes `count` bytes at `offset` collectively, in rounds of at most 1 GiB
// (MPI counts are ints); every rank takes part in every round.
void write_all(const Comm& comm, const std::string& out, MPI_File file, MPI_Offset offset, const char* data,
               std::uint64_t count) {
    constexpr std::uint64_t kRound = std::uint64_t(1) << 30;
    const std::uint64_t rounds = std::uint64_t(comm.max(double((count + kRound - 1) / kRound)));
    for (std::uint64_t r = 0; r < rounds; ++r) {
        const std::uint64_t first = std::min(count, r * kRound), n = std::min(kRound, count - first);
        MPI_Status status;
        errno = 0;
        const int rc = MPI_File_write_at_all(file, offset + MPI_Offset(first), data + first, int(n), MPI_BYTE, &status);
        const int err = errno;
        comm.agree([&] { check_write(out, "MPI_File_write_at_all", rc, status, n, err); });
    }
}

int run(int argc, char** argv, const Comm& comm) {
    CLI::App app{"vkiso-mpi: iso-surface extraction over MPI ranks, one file out"};
    app.require_subcommand(1);
    Args a;
    CLI::App* cmd = app.add_subcommand("extract", "Extract an iso-surface in slabs over the ranks and write one PLY file");
    cmd->add_option("FILE", a.file, "A volume file: .nii, .nii.gz, .nrrd, .nhdr, .mha, .mhd, or raw with --raw-dims");
    cmd->add_option("--object", a.object, "A paper object, NAME[:key=value,...]");
    cmd->add_option("--grid", a.grid, "Grid for --object: N or NX,NY,NZ")->capture_default_str();
    cmd->add_option("--method", a.method, std::string(kMethodChoices))->capture_default_str();
    cmd->add_option("--iso", a.iso, "The iso-value; inside is value >= iso")->capture_default_str();
    cmd->add_option("--device", a.device, "auto, cpu, reference, lavapipe, gpu or gpu:K (per rank)")->capture_default_str();
    cmd->add_option("-o,--output", a.out, "Output mesh (.ply)");
    cmd->add_flag("--json", a.json, "Print one JSON object with the figures and the split (rank 0)");
    cmd->add_option("--raw-dims", a.raw_dims, "Raw FILE: X,Y,Z samples");
    cmd->add_option("--raw-type", a.raw_type, "Raw FILE: u8, i8, u16, i16, u32, i32, f32 or f64");
    cmd->add_option("--spacing", a.spacing, "Raw FILE: SX,SY,SZ sample spacing (default 1,1,1)");
    cmd->add_flag("--raw-big-endian", a.raw_big_endian, "Raw FILE: samples are big-endian");
    cmd->add_option("--space", a.space.name, "Mesh coordinates: ras (a file's default), lps or index");
    cmd->add_option("--inside", a.inside, "The object's side: above (a file's default) or below (an object's)");
    cmd->add_option("--series", a.series, "A DICOM folder's series (its SeriesInstanceUID), as vkiso extract's");
    cmd->add_option("--volume", a.volume, "A time series' volume T (from 0), as vkiso extract's");
    std::string clean_out;
    bool any_host = false;
    CLI::App* clean = app.add_subcommand(
        "clean", "Remove the temporary files that killed runs writing OUTPUT left beside it (OUTPUT.tmp-vkiso-mpi-HOST-PID)");
    clean->add_option("OUTPUT", clean_out, "The output the runs were writing")->required();
    clean->add_flag("--any-host", any_host, "Also those written from other hosts (make sure no run writes OUTPUT)");
    cli::refuse_empty_values(app);

    // Parsing ends the run on every rank if it ends it on one: rank 0 prints
    // its error (or --help); another rank's error comes as "rank R: ...".
    int stop = -1;  // the exit code, where parsing ended the run here
    std::string why;
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        why = e.get_exit_code() == 0 ? "it was asked for --help" : e.what();
        stop = comm.rank() == 0 ? app.exit(e) : e.get_exit_code();
    }
    int rank0_stop = stop, rank0_clean = clean->parsed();
    MPI_Bcast(&rank0_stop, 1, MPI_INT, 0, MPI_COMM_WORLD);
    if (rank0_stop >= 0) return rank0_stop;
    MPI_Bcast(&rank0_clean, 1, MPI_INT, 0, MPI_COMM_WORLD);
    comm.agree([&] {
        if (stop >= 0) throw Error("its arguments do not parse: " + why);
        if (clean->parsed() != bool(rank0_clean)) throw Error("its subcommand is not rank 0's");
    });
    if (clean->parsed()) {
        // Rank 0 cleans (a clean needs no mpirun).
        return comm.agree([&] {
            if (comm.rank() == 0) remove_leftovers(io::link_target(clean_out), host_name(), any_host, std::cout);
            return 0;
        });
    }
    const auto start = Clock::now();

    // --- what to read, and the even first split --------------------------
    const Method method = comm.agree([&] { return parse_method(a.method); });
    const bool from_file = !a.file.empty();
    const Inside inside = comm.agree([&] {
        cli::check_space(a.space, from_file);
        return a.inside.empty() ? (from_file ? Inside::above : Inside::below) : parse_inside(a.inside);
    });
    const std::filesystem::path out = a.out;
    comm.agree([&] {
        validate_iso(a.iso);
        if (!out.empty() && out.extension() != ".ply")
            throw Error("vkiso-mpi writes PLY (its records have fixed sizes, so ranks write in parallel): '" + a.out +
                        "' is not .ply");
    });
    const io::RawOptions raw =
        comm.agree([&] { return io::parse_raw_options(a.raw_dims, a.raw_type, a.spacing, a.raw_big_endian); });
    std::unique_ptr<SlabSource> source = comm.agree([&] {
        maybe_fail(comm, "read");
        return open_source(a.file, a.object, a.grid, raw, a.series, parse_volume(a.volume));
    });
    // Before any work: the ranks' arguments and input are the same.
    check_started_alike(comm, comm.agree([&] { return run_digests(a, method, raw, *source); }));
    const auto dims = source->dims();
    const std::string reading = source->reading();
    const std::size_t nz = dims[2], ranks = std::size_t(comm.size()), rank = std::size_t(comm.rank());
    const PlaneRange even = split_planes(std::vector<double>(nz, 1.0), ranks)[rank];

    // --- 1. the work of each plane, gathered; the split by work -----------
    std::vector<double> mine = comm.agree([&] {
        if (even.size() == 0) return std::vector<double>{};
        // The plane above the last (its cells' tops); two at least, as any volume.
        const PlaneRange read{std::min(even.begin, nz - 2), std::min(nz, even.end + 1)};
        const Volume slab = source->planes(read);
        VolumeView view = slab.view();
        view.first_plane = read.begin;
        return plane_work(view, a.iso, even, nz);
    });
    std::vector<int> counts(ranks), displs(ranks);
    const int n_mine = int(mine.size());
    MPI_Allgather(&n_mine, 1, MPI_INT, counts.data(), 1, MPI_INT, MPI_COMM_WORLD);
    for (std::size_t r = 1; r < ranks; ++r) displs[r] = displs[r - 1] + counts[r - 1];
    std::vector<double> work(nz);
    MPI_Allgatherv(mine.data(), n_mine, MPI_DOUBLE, work.data(), counts.data(), displs.data(), MPI_DOUBLE, MPI_COMM_WORLD);
    const std::vector<PlaneRange> split = split_planes(work, ranks);
    const PlaneRange own = split[rank];
    const PlaneRange held = sample_planes(own, nz);

    // --- 2. read, check and extract the slab ------------------------------
    Volume slab;
    double lo = INFINITY, hi = -INFINITY;
    comm.agree([&] {
        if (own.size() == 0) return;
        slab = source->planes(held);
        cli::place_in_space(slab, source->world(), a.space);  // as vkiso extract places the grid
        VolumeView view = slab.view();
        view.first_plane = held.begin;
        // validate()'s checks, the range's over every slab's (check_range);
        // messages name the grid's sample indices.
        const std::string name = a.file.empty() ? "volume" : a.file;  // as vkiso extract names it
        view.validate_shape(name);
        const auto [l, h] = view.checked_range(name);
        lo = l, hi = h;
    });
    source.reset();  // a whole-file source holds the grid: only the slab is needed now
    const double grid_lo = comm.min(lo), grid_hi = comm.max(hi);
    comm.agree([&] { check_range(grid_lo, grid_hi, slab.nx ? slab.spacing : glm::vec3(1.0f)); });

    const std::string device = rank_device(a.device);
    const auto extract_start = Clock::now();
    ExtractInfo info;
    double area = 0.0;
    Piece piece = comm.agree([&] {
        maybe_fail(comm, "extract");
        if (own.size() == 0) return Piece{};
        ExtractOptions options;
        options.method = method;
        options.iso = a.iso;
        options.device = device;
        options.plane_offsets = true;
        options.inside = inside;
        VolumeView view = slab.view();
        view.first_plane = held.begin;
        Mesh mesh = extract(view, options, &info);
        // The area of the own triangles, while the slab's mesh still has
        // the neighbours' vertices they use.
        const PlaneOffset first = info.plane_offsets[own.begin - held.begin], last = info.plane_offsets[own.end - held.begin];
        for (std::uint64_t t = first.triangles; t < last.triangles; ++t) {
            const glm::vec3 p = mesh.positions[mesh.indices[3 * t]], q = mesh.positions[mesh.indices[3 * t + 1]],
                            r = mesh.positions[mesh.indices[3 * t + 2]];
            area += 0.5 * double(glm::length(glm::cross(q - p, r - p)));
        }
        return own_piece(std::move(mesh), info.plane_offsets, held.begin, own);
    });
    slab = Volume{};
    const double extract_seconds = seconds_since(extract_start);

    // --- 3. the global numbering and one file ------------------------------
    const std::uint64_t vertices = comm.sum(piece.vertex_count()), triangles = comm.sum(piece.triangle_count());
    const std::uint64_t vertex_base = comm.before(piece.vertex_count()), triangle_base = comm.before(piece.triangle_count());
    comm.agree([&] {
        if (vertices > UINT32_MAX || 3 * triangles > UINT32_MAX)
            throw Error("the mesh has more than 2^32 vertices or indices; 32-bit indices cannot hold it");
    });
    for (std::uint32_t& i : piece.indices) i += std::uint32_t(vertex_base);  // wraps back for the plane below
    const double total_area = comm.sum(area);  // summed in rank order of pieces, not triangle by triangle

    double write_seconds = 0;
    if (!out.empty()) {
        const auto write_start = Clock::now();
        // Beside the file the output finally names (a link is written
        // through), under a name that says whose it is; leftovers of killed
        // runs writing it go first.
        std::string tmp, target;
        comm.agree([&] {
            if (comm.rank() != 0) return;
            const std::filesystem::path t = io::link_target(out);
            remove_leftovers(t, host_name(), false, std::cerr);
            target = t.string();
            tmp = temporary_name(t, host_name(), long(::getpid()));
        });
        tmp = comm.broadcast(tmp);
        const io::TemporaryGuard guard(tmp);  // on every rank, before the file exists
        MPI_File file;
        const int rc = MPI_File_open(MPI_COMM_WORLD, tmp.c_str(), MPI_MODE_CREATE | MPI_MODE_WRONLY, MPI_INFO_NULL, &file);
        comm.agree([&] {
            if (rc != MPI_SUCCESS) throw Error(cannot_write(a.out, "cannot create " + tmp + ": " + mpi_error_text(rc)));
        });
        bool written = false;
        const std::string header = io::ply_header(vertices, triangles, {a.space.note(from_file)});
        const std::uint64_t file_bytes = header.size() + io::kPlyVertexBytes * vertices + io::kPlyFaceBytes * triangles;
        try {
            const int size_rc = MPI_File_set_size(file, 0);
            comm.agree([&] {
                if (size_rc != MPI_SUCCESS) throw Error(cannot_write(a.out, "MPI_File_set_size: " + mpi_error_text(size_rc)));
                if (comm.rank() != 0) return;
                reserve(a.out, tmp, file_bytes);
                MPI_Status status;
                errno = 0;
                const int header_rc = MPI_File_write_at(file, 0, header.data(), int(header.size()), MPI_BYTE, &status);
                check_write(a.out, "MPI_File_write_at", header_rc, status, header.size(), errno);
            });
            std::vector<char> records(io::kPlyVertexBytes * piece.vertex_count());
            for (std::size_t v = 0; v < piece.vertex_count(); ++v) {
                std::memcpy(&records[io::kPlyVertexBytes * v], &piece.positions[v], 12);
                std::memcpy(&records[io::kPlyVertexBytes * v + 12], &piece.normals[v], 12);
            }
            comm.agree([&] { maybe_fail(comm, "write"); });
            write_all(comm, a.out, file, MPI_Offset(header.size() + io::kPlyVertexBytes * vertex_base), records.data(),
                      records.size());
            // For tests: VKISO_TEST_PAUSE_WRITE_MS=N holds every rank still
            // N ms mid-write, as vkiso extract's writer does, to be signalled.
            if (const char* pause = std::getenv("VKISO_TEST_PAUSE_WRITE_MS"))
                std::this_thread::sleep_for(std::chrono::milliseconds(std::atol(pause)));
            records.assign(io::kPlyFaceBytes * piece.triangle_count(), 3);
            for (std::size_t t = 0; t < piece.triangle_count(); ++t)
                std::memcpy(&records[io::kPlyFaceBytes * t + 1], &piece.indices[3 * t], 12);
            write_all(comm, a.out, file,
                      MPI_Offset(header.size() + io::kPlyVertexBytes * vertices + io::kPlyFaceBytes * triangle_base),
                      records.data(), records.size());
            written = true;
        } catch (...) {
            MPI_File_close(&file);
            if (comm.rank() == 0) ::unlink(tmp.c_str());
            throw;
        }
        const int close_rc = MPI_File_close(&file);  // may report what the writes did not
        try {
            comm.agree([&] {
                if (close_rc != MPI_SUCCESS) throw Error(cannot_write(a.out, "MPI_File_close: " + mpi_error_text(close_rc)));
            });
            comm.agree([&] {
                if (comm.rank() != 0 || !written) return;
                // The last word on what reached the file, whatever the layers below said.
                struct stat st {};
                if (::stat(tmp.c_str(), &st) != 0) throw Error(cannot_write(a.out, tmp + ": " + std::strerror(errno)));
                if (std::uint64_t(st.st_size) != file_bytes)
                    throw Error(cannot_write(a.out, "the file holds " + std::to_string(st.st_size) + " of its " +
                                                        std::to_string(file_bytes) + " bytes"));
                if (::rename(tmp.c_str(), target.c_str()) != 0) throw Error(cannot_write(a.out, std::strerror(errno)));
            });
        } catch (...) {
            if (comm.rank() == 0) ::unlink(tmp.c_str());
            throw;
        }
        write_seconds = seconds_since(write_start);
    }

    // --- figures, from rank 0 ----------------------------------------------
    std::vector<double> rank_work(ranks, 0.0), rank_counts(2 * ranks, 0.0), rank_seconds(ranks, 0.0);
    double own_work = 0;
    for (std::size_t k = own.begin; k < own.end; ++k) own_work += work[k];
    const double counts_mine[2] = {double(piece.vertex_count()), double(piece.triangle_count())};
    MPI_Gather(&own_work, 1, MPI_DOUBLE, rank_work.data(), 1, MPI_DOUBLE, 0, MPI_COMM_WORLD);
    MPI_Gather(counts_mine, 2, MPI_DOUBLE, rank_counts.data(), 2, MPI_DOUBLE, 0, MPI_COMM_WORLD);
    MPI_Gather(&extract_seconds, 1, MPI_DOUBLE, rank_seconds.data(), 1, MPI_DOUBLE, 0, MPI_COMM_WORLD);
    if (comm.rank() != 0) return 0;
    const std::string input = a.file.empty() ? a.object : a.file;
    if (a.json) {
        nlohmann::json ranks_json = nlohmann::json::array();
        for (std::size_t r = 0; r < ranks; ++r)
            ranks_json.push_back({{"rank", r},
                                  {"planes", {split[r].begin, split[r].end}},
                                  {"work", rank_work[r]},
                                  {"vertices", std::uint64_t(rank_counts[2 * r])},
                                  {"triangles", std::uint64_t(rank_counts[2 * r + 1])},
                                  {"extract_seconds", rank_seconds[r]}});
        nlohmann::json j = {{"input", input},   {"method", a.method},     {"iso", a.iso},
                            {"grid", dims},     {"ranks", ranks},         {"device", info.device.empty() ? device : info.device},
                            {"vertices", vertices}, {"triangles", triangles}, {"area", total_area},
                            {"split", ranks_json},     {"reading", reading},
                            {"phase_seconds", {{"write", write_seconds}, {"total", seconds_since(start)}}},
                            {"output", a.out}};
        cli::print_json(j);
    } else {
        std::printf("%s %s on %zux%zux%zu over %zu ranks: %llu triangles, %llu vertices, area %.4f, %.3f s%s%s\n",
                    a.method.c_str(), input.c_str(), dims[0], dims[1], dims[2], ranks, (unsigned long long)triangles,
                    (unsigned long long)vertices, total_area, seconds_since(start), a.out.empty() ? "" : " -> ",
                    a.out.c_str());
    }
    return 0;
}

}  // namespace
}  // namespace vkiso::mpi

int main(int argc, char** argv) {
    MPI_Init(&argc, &argv);
    int rc = 0;
    {
        const vkiso::mpi::Comm comm;
        try {
            rc = vkiso::mpi::run(argc, argv, comm);
        } catch (const std::exception& e) {
            // Every rank has the same message (Comm::agree); one prints it.
            if (comm.rank() == 0) std::fprintf(stderr, "vkiso-mpi: %s\n", e.what());
            rc = 1;
        }
    }
    MPI_Finalize();
    return rc;
}
