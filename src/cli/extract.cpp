// vkiso extract: a volume (an object or a file) in, a mesh file and its figures out.
#include "commands.hpp"

#include <io/mesh_writers.hpp>
#include <measure/measure.hpp>
#include <objects/objects.hpp>
#include <vkiso/vkiso.hpp>

#include <nlohmann/json.hpp>

#include <cstdio>
#include <iostream>
#include <memory>
#include <string>

namespace vkiso::cli {

namespace {

struct ExtractArgs {
    std::string object;
    std::string method = "mc";
    float iso = 0.0f;
    std::string grid = "64";
    std::string device = "cpu";
    std::string out;
    bool json = false;
    bool drop_degenerate = false;
};

void run_extract(const ExtractArgs& a) {
    ExtractOptions options;
    options.method = parse_method(a.method);
    options.iso = a.iso;
    options.device = a.device;
    options.drop_degenerate = a.drop_degenerate;
    if (a.object.empty()) throw Error("extract: give --object NAME[:key=value,...]");
    const objects::Object object = objects::parse_object(a.object);
    const Volume volume = objects::sample_object(object, objects::parse_grid(a.grid));

    ExtractInfo info;
    const Mesh mesh = extract(volume, options, &info);
    if (!a.out.empty()) io::write_mesh(mesh, a.out);

    const double area = measure::surface_area(mesh);
    if (a.json) {
        nlohmann::json j = {{"object", a.object},    {"method", a.method},
                            {"iso", a.iso},          {"grid", {volume.nx, volume.ny, volume.nz}},
                            {"device", info.device}, {"triangles", mesh.triangle_count()},
                            {"vertices", mesh.vertex_count()}, {"area", area},
                            {"seconds", info.seconds}, {"output", a.out}};
        std::cout << j.dump() << "\n";
    } else {
        std::printf("%s %s on %zux%zux%zu (%s): %zu triangles, %zu vertices, area %.4f, %.3f s%s%s\n",
                    a.method.c_str(), a.object.c_str(), volume.nx, volume.ny, volume.nz, info.device.c_str(),
                    mesh.triangle_count(), mesh.vertex_count(), area, info.seconds, a.out.empty() ? "" : " -> ",
                    a.out.c_str());
    }
}

}  // namespace

void add_extract(CLI::App& app) {
    auto args = std::make_shared<ExtractArgs>();
    CLI::App* cmd = app.add_subcommand("extract", "Extract an iso-surface and write it as a mesh");
    cmd->add_option("--object", args->object, "A paper object, NAME[:key=value,...], e.g. torus:c=20,a=8");
    cmd->add_option("--method", args->method, "mc, mt5, mt6 or ccl")->capture_default_str();
    cmd->add_option("--iso", args->iso, "The iso-value; inside is value >= iso")->capture_default_str();
    cmd->add_option("--grid", args->grid, "Grid for --object: N or NX,NY,NZ")->capture_default_str();
    cmd->add_option("--device", args->device, "cpu")->capture_default_str();
    cmd->add_option("-o,--output", args->out, "Output mesh (.ply)");
    cmd->add_flag("--json", args->json, "Print one JSON object with the figures");
    cmd->add_flag("--drop-degenerate", args->drop_degenerate,
                  "Merge coinciding vertices and drop the triangles that collapse");
    cmd->callback([args] { run_extract(*args); });
}

}  // namespace vkiso::cli
