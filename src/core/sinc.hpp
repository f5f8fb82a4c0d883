// The windowed-sinc filter's coefficients, shared by the CPU's smoothing
// (src/post/smooth.cpp) and the GPU's (src/gpu/smooth.cpp), so both apply
// the same polynomial.
#pragma once

#include <cmath>
#include <numbers>
#include <vector>

namespace vkiso {

// VTK's coefficients (vtkWindowedSincPolyDataFilter.cxx, CoefficientsWorker,
// HAMMING): a Hamming-windowed sinc low-pass in Chebyshev form, its cut-off
// shifted by sigma (Newton-Raphson) until the filter is 1 at the pass band.
inline std::vector<double> sinc_coefficients(unsigned n, double k_pb) {
    const double pi = std::numbers::pi;
    std::vector<double> w(n + 1), c(n + 1), cprime(n + 1);
    const double theta_pb = std::acos(1.0 - 0.5 * k_pb);
    for (unsigned i = 0; i <= n; ++i) w[i] = 0.54 + 0.46 * std::cos(double(i) * pi / double(n + 1));
    double sigma = 0.0;
    bool done = false;
    for (int j = 0; !done && j < 500; ++j) {
        c[0] = w[0] * (theta_pb + sigma) / pi;
        for (unsigned i = 1; i <= n; ++i) c[i] = 2.0 * w[i] * std::sin(double(i) * (theta_pb + sigma)) / (double(i) * pi);
        cprime[n] = 0.0;
        cprime[n - 1] = 0.0;
        if (n > 1) cprime[n - 2] = 2.0 * double(n - 1) * c[n - 1];
        for (int i = int(n) - 3; i >= 0; --i) cprime[i] = cprime[i + 2] + 2.0 * double(i + 1) * c[i + 1];
        double f = c[0], fprime = cprime[0];
        for (unsigned i = 1; i <= n; ++i) {
            const double t = i == 1 ? 1.0 - 0.5 * k_pb : std::cos(double(i) * std::acos(1.0 - 0.5 * k_pb));
            f += c[i] * t;
            fprime += cprime[i] * t;
        }
        if (n > 1) {
            if (std::fabs(f - 1.0) >= 1e-3) sigma -= (f - 1.0) / fprime;
            else done = true;
        } else {
            done = true;  // degree 1: no offset to search (VTK: the object will most likely shrink)
        }
    }
    // Our one departure from VTK: the gain at frequency 0 (the sum of the
    // coefficients, T_j(1) = 1) made exactly 1. VTK's search stops within
    // 1e-3 of its target, which leaves a gain of 0.99839 at degree 20: a
    // uniform shrink by 0.16 % about the centre (about the origin without
    // NormalizeCoordinates), 0.48 % of the volume.
    double sum = 0.0;
    for (double ci : c) sum += ci;
    for (double& ci : c) ci /= sum;
    return c;
}

}  // namespace vkiso
