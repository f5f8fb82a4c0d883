// generate_tables — the one hand-checked source of vkiso's case tables.
//
// Everything the CPU reference and the shaders need to know about the
// methods is written in src/tables/ once, as data (generator.hpp lists the
// files), and emitted at build time into
//   <out>/vkiso/tables.hpp          (C++ constexpr arrays, read by reference/ and src/)
//   <out>/vkiso/tables.glsl         (GLSL, included by shaders/)
//   <out>/vkiso/methods.glsl        (the shaders' method ids and per-method switches)
//   <out>/vkiso/method_scheme.glsl  (includes the compiled method's shaders/<name>.glsl)
//   <out>/vkiso/cpu_methods.hpp     (includes each tetrahedral method's src/cpu/<name>.hpp)
//   <public>/vkiso/methods.hpp      (the installed Method enum, its list and names)
// The methods and their order come from src/tables/methods.txt; each name
// there needs its scheme, src/tables/<name>.cpp. No output is committed;
// each says "generated, do not edit".
#include "generator.hpp"

#include <cstdio>
#include <cstdlib>
#include <fstream>

namespace vkiso::generator {

void fail(const std::string& what) {
    std::fprintf(stderr, "generate_tables: %s\n", what.c_str());
    std::exit(1);
}

namespace {

void write_file(const std::string& path, const std::string& text) {
    // Write beside and rename, so an interrupted build leaves no half file.
    const std::string tmp = path + ".tmp";
    {
        std::ofstream f(tmp, std::ios::binary);
        f << text;
        if (!f) fail("cannot write " + tmp);
    }
    if (std::rename(tmp.c_str(), path.c_str()) != 0) fail("cannot rename " + tmp);
}

}  // namespace

}  // namespace vkiso::generator

int main(int argc, char** argv) {
    using namespace vkiso::generator;
    if (argc != 4) fail("usage: generate_tables METHODS.txt OUT_DIR PUBLIC_DIR");
    const std::string out = std::string(argv[2]) + "/vkiso/", pub = std::string(argv[3]) + "/vkiso/";

    const std::vector<Method> methods = read_methods(argv[1]);
    const auto tet = tet_cases();
    const NearReach reach = near_reach(methods);
    const GpuTables gpu = gpu_tables(methods, tet, reach);

    write_file(out + "tables.hpp", tables_hpp(methods, tet, reach, gpu));
    write_file(out + "tables.glsl", tables_glsl(gpu));
    write_file(out + "methods.glsl", methods_glsl(methods));
    write_file(out + "method_scheme.glsl", method_scheme_glsl(methods));
    write_file(out + "cpu_methods.hpp", cpu_methods_hpp(methods));
    write_file(pub + "methods.hpp", methods_hpp(methods));
    return 0;
}
