// vkiso-mpi extract: `vkiso extract` over MPI ranks, each extracting a slab
// of z-planes on its own device, all writing one PLY file, byte for byte the
// file `vkiso extract -o` writes on one machine (slabs.hpp says why).
//
//   1. Every rank reads an even share of planes and estimates their work
//      (plane_work); the work is gathered and every rank computes the same
//      split (split_planes).
//   2. Each rank reads its slab (its planes and kSlabMargin around them),
//      checks it (the one-machine checks, with the grid's sample indices),
//      extracts it with plane offsets and cuts out its piece.
//   3. Offsets by MPI_Exscan over the pieces' counts; rank 0 writes the
//      header, every rank its vertices and faces at their offsets (MPI-IO,
//      collective), into a temporary file renamed once all have written.
#include "collective.hpp"
#include "slabs.hpp"
#include "slab_source.hpp"

#include <io/mesh/mesh_writers.hpp>
#include <vkiso/gpu.hpp>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <mpi.h>

#include <glm/geometric.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <string>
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
};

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
    if (asked != "auto" && asked != "gpu") return asked;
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

// Writes `count` bytes at `offset` collectively, in rounds of at most 1 GiB
// (MPI counts are ints); every rank takes part in every round.
void write_all(const Comm& comm, MPI_File file, MPI_Offset offset, const char* data, std::uint64_t count) {
    constexpr std::uint64_t kRound = std::uint64_t(1) << 30;
    const std::uint64_t rounds = std::uint64_t(comm.max(double((count + kRound - 1) / kRound)));
    for (std::uint64_t r = 0; r < rounds; ++r) {
        const std::uint64_t first = std::min(count, r * kRound), n = std::min(kRound, count - first);
        MPI_Status status;
        const int rc = MPI_File_write_at_all(file, offset + MPI_Offset(first), data + first, int(n), MPI_BYTE, &status);
        comm.agree([&] {
            if (rc != MPI_SUCCESS) throw Error("writing the output failed (MPI_File_write_at_all)");
        });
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
    cmd->add_option("--method", a.method, "mc, mt5, mt6 or ccl")->capture_default_str();
    cmd->add_option("--iso", a.iso, "The iso-value; inside is value >= iso")->capture_default_str();
    cmd->add_option("--device", a.device, "auto, cpu, reference, lavapipe, gpu or gpu:K (per rank)")->capture_default_str();
    cmd->add_option("-o,--output", a.out, "Output mesh (.ply)");
    cmd->add_flag("--json", a.json, "Print one JSON object with the figures and the split (rank 0)");
    cmd->add_option("--raw-dims", a.raw_dims, "Raw FILE: X,Y,Z samples");
    cmd->add_option("--raw-type", a.raw_type, "Raw FILE: u8, i8, u16, i16, u32, i32, f32 or f64");
    cmd->add_option("--spacing", a.spacing, "Raw FILE: SX,SY,SZ sample spacing (default 1,1,1)");
    cmd->add_flag("--raw-big-endian", a.raw_big_endian, "Raw FILE: samples are big-endian");
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        if (comm.rank() != 0) return e.get_exit_code() == 0 ? 0 : 2;
        return app.exit(e);
    }
    const auto start = Clock::now();

    // --- what to read, and the even first split --------------------------
    const Method method = comm.agree([&] { return parse_method(a.method); });
    const std::filesystem::path out = a.out;
    comm.agree([&] {
        validate_iso(a.iso);
        if (!out.empty() && out.extension() != ".ply")
            throw Error("vkiso-mpi writes PLY (its records have fixed sizes, so ranks write in parallel): '" + a.out +
                        "' is not .ply");
    });
    std::unique_ptr<SlabSource> source = comm.agree([&] {
        maybe_fail(comm, "read");
        return open_source(a.file, a.object, a.grid, io::parse_raw_options(a.raw_dims, a.raw_type, a.spacing, a.raw_big_endian));
    });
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
        // As write_atomically names it: beside the target, renamed at the end.
        const std::string tmp = comm.broadcast(out.string() + ".tmp-" + std::to_string(::getpid()));
        MPI_File file;
        const int rc = MPI_File_open(MPI_COMM_WORLD, tmp.c_str(), MPI_MODE_CREATE | MPI_MODE_WRONLY, MPI_INFO_NULL, &file);
        comm.agree([&] {
            if (rc != MPI_SUCCESS) throw Error(a.out + ": cannot create " + tmp);
        });
        bool written = false;
        try {
            MPI_File_set_size(file, 0);
            const std::string header = io::ply_header(vertices, triangles);
            if (comm.rank() == 0) {
                MPI_Status status;
                MPI_File_write_at(file, 0, header.data(), int(header.size()), MPI_BYTE, &status);
            }
            std::vector<char> records(io::kPlyVertexBytes * piece.vertex_count());
            for (std::size_t v = 0; v < piece.vertex_count(); ++v) {
                std::memcpy(&records[io::kPlyVertexBytes * v], &piece.positions[v], 12);
                std::memcpy(&records[io::kPlyVertexBytes * v + 12], &piece.normals[v], 12);
            }
            comm.agree([&] { maybe_fail(comm, "write"); });
            write_all(comm, file, MPI_Offset(header.size() + io::kPlyVertexBytes * vertex_base), records.data(), records.size());
            records.assign(io::kPlyFaceBytes * piece.triangle_count(), 3);
            for (std::size_t t = 0; t < piece.triangle_count(); ++t)
                std::memcpy(&records[io::kPlyFaceBytes * t + 1], &piece.indices[3 * t], 12);
            write_all(comm, file,
                      MPI_Offset(header.size() + io::kPlyVertexBytes * vertices + io::kPlyFaceBytes * triangle_base),
                      records.data(), records.size());
            written = true;
        } catch (...) {
            MPI_File_close(&file);
            if (comm.rank() == 0) std::filesystem::remove(tmp);
            throw;
        }
        MPI_File_close(&file);
        comm.agree([&] {
            if (comm.rank() == 0 && written) {
                std::error_code ec;
                std::filesystem::rename(tmp, out, ec);
                if (ec) {
                    std::filesystem::remove(tmp);
                    throw Error(a.out + ": " + ec.message());
                }
            }
        });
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
        std::cout << j.dump() << "\n";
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
