// vkiso measure: a mesh file's area, volume, counts, closedness and, given the
// object it was extracted from, its P_ERR and errors against the object.
#include "commands.hpp"
#include "json_out.hpp"
#include "labels.hpp"

#include <io/mesh/mesh_readers.hpp>
#include <measure/measure.hpp>
#include <objects/objects.hpp>
#include <vkiso/post.hpp>
#include <vkiso/vkiso.hpp>

#include <nlohmann/json.hpp>

#include <cstdio>
#include <iostream>
#include <memory>
#include <string>

namespace vkiso::cli {

namespace {

struct MeasureArgs {
    std::string mesh;
    std::string object;
    std::string grid = "64";
    bool json = false;
    std::string inside = "below";
    bool components = false;  // --components: list them in the text too
    LabelArgs labels;  // --labels: `mesh` is a label map (labels.cpp)
};

void run_measure(const MeasureArgs& a) {
    const Mesh mesh = io::read_mesh(a.mesh);
    const measure::Counts counts = measure::counts(mesh);
    const measure::EdgeCounts edges = measure::edge_counts(mesh);
    nlohmann::json j = {{"mesh", a.mesh},
                        {"triangles", counts.triangles},
                        {"vertices", counts.vertices},
                        {"triangles_nondegenerate", counts.triangles_nondegenerate},
                        {"vertices_nondegenerate", counts.vertices_nondegenerate},
                        {"area", measure::surface_area(mesh)},
                        {"closed", edges.closed()},
                        {"edges", edges.edges},
                        {"boundary_edges", edges.boundary},
                        {"nonmanifold_edges", edges.nonmanifold},
                        {"misoriented_edges", edges.misoriented}};
    // Connected components (docs/postprocess.md), in the order of their first triangles.
    const std::vector<Component> parts = components(mesh);
    j["component_count"] = parts.size();
    j["components"] = nlohmann::json::array();
    for (const Component& c : parts)
        j["components"].push_back({{"first_triangle", c.first_triangle},
                                   {"triangles", c.triangles},
                                   {"vertices", c.vertices},
                                   {"area", c.area},
                                   {"closed", c.closed},
                                   {"volume", c.closed ? nlohmann::json(c.volume) : nlohmann::json(nullptr)},
                                   {"lo", {c.lo.x, c.lo.y, c.lo.z}},
                                   {"hi", {c.hi.x, c.hi.y, c.hi.z}}});
    // Without the grid, a closed, consistently oriented mesh gives the volume
    // of the side it encloses (the other reaches past it: null), and an open
    // one (it left its grid) neither.
    j["volume_below_iso"] = nullptr;
    j["volume_above_iso"] = nullptr;
    j["enclosed_side"] = nullptr;
    // The side is told by the mesh's facing and the side its object is on
    // (--inside, as extract was given it): a mesh that faces out of the
    // object above the iso faces toward decreasing values.
    const bool reversed = parse_inside(a.inside) == Inside::above;
    if (edges.closed() && edges.misoriented == 0) {
        measure::EnclosedSide enclosed = measure::enclosed_side(mesh);
        enclosed.above_iso = enclosed.above_iso != reversed;
        const char* side = enclosed.above_iso ? "volume_above_iso" : "volume_below_iso";
        j[side] = enclosed.volume;
        j["enclosed_side"] = enclosed.above_iso ? "above_iso" : "below_iso";
    }
    if (!a.object.empty()) {
        const objects::Object object = objects::parse_object(a.object);
        const auto dims = objects::parse_grid(a.grid);
        const Volume volume = objects::sample_object(object, dims);
        const glm::dvec3 centre = objects::grid_centre(dims);
        const double v = measure::enclosed_volume(mesh, volume, 0.0f);
        j["object"] = a.object;
        j["grid"] = dims;
        j["volume_below_iso"] = v;
        j["volume_above_iso"] = measure::box_volume(measure::grid_box(volume)) - v;
        j["enclosed_side"] = "grid_box";  // both sides, closed against the object's grid box
        j["p_err"] = measure::position_error(drop_degenerate(mesh), [&](const glm::dvec3& p) {
            return objects::surface_distance(object, p - centre);
        });
        // The paper's objects are negative inside: the object is below the iso.
        const objects::ReferenceValues ref = objects::reference_values(object, dims);
        j["area_reference"] = ref.area;
        j["volume_reference"] = ref.volume;
        j["area_error"] = (j["area"].get<double>() - ref.area) / ref.area;
        j["volume_error"] = (v - ref.volume) / ref.volume;
    }
    if (a.json) {
        print_json(j);
        return;
    }
    std::string shape = edges.closed() ? "closed" : "not closed";
    if (edges.boundary) shape += ", " + std::to_string(edges.boundary) + " boundary edges";
    if (edges.nonmanifold) shape += ", " + std::to_string(edges.nonmanifold) + " non-manifold edges";
    if (edges.misoriented) shape += ", " + std::to_string(edges.misoriented) + " misoriented edges";
    std::printf("%s: %zu triangles (%zu not degenerate), %zu vertices, area %.6f, %s", a.mesh.c_str(), counts.triangles,
                counts.triangles_nondegenerate, counts.vertices, j["area"].get<double>(), shape.c_str());
    if (!j["volume_below_iso"].is_null()) std::printf(", volume below iso %.6f", j["volume_below_iso"].get<double>());
    if (!j["volume_above_iso"].is_null()) std::printf(", volume above iso %.6f", j["volume_above_iso"].get<double>());
    if (!a.object.empty())
        std::printf("\n  against %s: area error %+.4f%%, volume error (below iso) %+.4f%%, P_ERR %.6f", a.object.c_str(),
                    100 * j["area_error"].get<double>(), 100 * j["volume_error"].get<double>(), j["p_err"].get<double>());
    std::printf("\n  %zu connected components%s\n", parts.size(), a.components || parts.size() <= 1 ? "" : " (--components lists them)");
    if (a.components)
        for (std::size_t i = 0; i < parts.size(); ++i) {
            const Component& c = parts[i];
            std::printf("  component %zu: %zu triangles from %zu, area %.6f, %s", i, c.triangles, c.first_triangle, c.area,
                        c.closed ? "closed" : "open");
            if (c.closed) std::printf(", volume %.6f", c.volume);
            std::printf(", box (%.4f, %.4f, %.4f) to (%.4f, %.4f, %.4f)\n", c.lo.x, c.lo.y, c.lo.z, c.hi.x, c.hi.y, c.hi.z);
        }
}

}  // namespace

void add_measure(CLI::App& app) {
    auto args = std::make_shared<MeasureArgs>();
    CLI::App* cmd = app.add_subcommand("measure", "Measure a mesh: area, volume, counts, closed, P_ERR");
    cmd->add_option("mesh", args->mesh, "The mesh (" + io::mesh_reader_extensions() + ")")->required();
    cmd->add_option("--object", args->object,
                    "The paper object it was extracted from (iso 0), for P_ERR, errors and the grid box");
    cmd->add_option("--grid", args->grid, "The object's grid: N or NX,NY,NZ")->capture_default_str();
    cmd->add_flag("--json", args->json, "Print one JSON object with the figures");
    cmd->add_option("--inside", args->inside,
                    "The side of the iso the mesh's object is on, as extract was given it: below (the default, an "
                    "object's) or above (a file's); names the side a closed mesh encloses")
        ->capture_default_str();
    cmd->add_flag("--components", args->components,
                  "List the connected components (triangles, area, closed, volume, box); --json always lists them");
    add_label_options(cmd, args->labels);
    cmd->callback([args] {
        if (args->labels.given()) return run_measure_labels(args->labels, args->mesh, args->json);
        if (!args->labels.names.empty()) throw Error("measure: --label-names needs --labels");
        run_measure(*args);
    });
}

}  // namespace vkiso::cli
