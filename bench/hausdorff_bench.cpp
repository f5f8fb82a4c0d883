// How long Metro's comparison takes on big meshes: two sphere meshes of about
// 1.4 million triangles each (MT6 on a 232^3 grid, radii 111 and 111.5), at
// Metro's default density (10 samples per face of the larger mesh, both
// ways). Not a ctest test: run it by hand,
//     build/vkiso_bench_hausdorff [--benchmark_filter=...]
// and read the time and the counters it prints.
#include <measure/measure.hpp>
#include <objects/objects.hpp>
#include <vkiso/vkiso.hpp>

#include <benchmark/benchmark.h>

#include <cstdio>
#include <ctime>

namespace {

// The oracle's mesh at iso 0, through the public API.
vkiso::Mesh reference_mesh(const vkiso::Volume& v, vkiso::Method method) {
    vkiso::ExtractOptions options;
    options.method = method;
    options.device = "reference";
    return vkiso::extract(v, options);
}

vkiso::Mesh sphere(double r, std::size_t n) {
    const vkiso::objects::Object o = vkiso::objects::parse_object("sphere:r=" + std::to_string(r));
    return reference_mesh(vkiso::objects::sample_object(o, {n, n, n}), vkiso::Method::mt6);
}

void BM_HausdorffOfTwo14MTriangleMeshes(benchmark::State& state) {
    const vkiso::Mesh a = sphere(111.0, 232), b = sphere(111.5, 232);
    vkiso::measure::Comparison c;
    double process_cpu = 0.0;  // CPU seconds of every thread, to tell waiting on a busy machine from work
    for (auto _ : state) {
        const std::clock_t start = std::clock();
        c = vkiso::measure::compare(a, b);
        process_cpu = double(std::clock() - start) / CLOCKS_PER_SEC;
        benchmark::ClobberMemory();
    }
    state.counters["cpu_s_all_threads"] = process_cpu;
    state.counters["triangles_a"] = double(a.triangle_count());
    state.counters["triangles_b"] = double(b.triangle_count());
    state.counters["samples"] = double(c.forward.samples + c.backward.samples);
    char label[160];
    std::snprintf(label, sizeof label, "hausdorff %.6f, forward max %.6f, backward max %.6f, RMS %.6f", c.hausdorff,
                  c.forward.max, c.backward.max, c.forward.rms);
    state.SetLabel(label);
}
BENCHMARK(BM_HausdorffOfTwo14MTriangleMeshes)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();

// The same query structure on the study's size: a 64^3 sphere, MT6 against MC.
void BM_HausdorffOnTheStudysSphere(benchmark::State& state) {
    const vkiso::objects::Object o = vkiso::objects::parse_object("sphere");
    const vkiso::Volume v = vkiso::objects::sample_object(o, {64, 64, 64});
    const vkiso::Mesh a = reference_mesh(v, vkiso::Method::mt6);
    const vkiso::Mesh b = reference_mesh(v, vkiso::Method::mc);
    for (auto _ : state) benchmark::DoNotOptimize(vkiso::measure::compare(a, b).hausdorff);
}
BENCHMARK(BM_HausdorffOnTheStudysSphere)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
