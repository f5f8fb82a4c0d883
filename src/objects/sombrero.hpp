// The sombrero's height field and its derivatives, shared by its distance
// (distance.cpp) and its reference area and volume (reference_values.cpp).
// The paper's field is F = y - h(x, z) with h = a cos(b (x^2 + z^2)) / (c + x^2 + z^2).
#pragma once

#include "objects.hpp"

#include <cmath>

namespace vkiso::objects {

struct SombreroHeight {
    double a, b, c;

    explicit SombreroHeight(const Object& o) : a(o.param("a")), b(o.param("b")), c(o.param("c")) {}

    double height(double x, double z) const {
        const double s = x * x + z * z;
        return a * std::cos(b * s) / (c + s);
    }

    // h, its gradient (hx, hz) and Hessian (hxx, hxz, hzz). With s = x^2 + z^2
    // and h = f(s): f' = a N / (c+s)^2, N = -b sin(bs)(c+s) - cos(bs), and
    // f'' = a (N'(c+s) - 2N) / (c+s)^3 with N' = -b^2 cos(bs)(c+s).
    struct Jet {
        double h, hx, hz, hxx, hxz, hzz;
    };
    Jet jet(double x, double z) const {
        const double s = x * x + z * z, q = c + s, cs = std::cos(b * s), sn = std::sin(b * s);
        const double n = -b * sn * q - cs, dn = -b * b * cs * q;
        const double f1 = a * n / (q * q), f2 = a * (dn * q - 2.0 * n) / (q * q * q);
        return {a * cs / q, 2.0 * x * f1, 2.0 * z * f1, 2.0 * f1 + 4.0 * x * x * f2, 4.0 * x * z * f2,
                2.0 * f1 + 4.0 * z * z * f2};
    }

    // The same along a meridian: h as a function of rho = sqrt(x^2 + z^2),
    // with dh/drho = 2 rho f' and d2h/drho2 = 2 f' + 4 rho^2 f''.
    struct Radial {
        double h, dh, ddh;
    };
    Radial radial(double rho) const {
        const double s = rho * rho, q = c + s, cs = std::cos(b * s), sn = std::sin(b * s);
        const double n = -b * sn * q - cs, dn = -b * b * cs * q;
        const double f1 = a * n / (q * q), f2 = a * (dn * q - 2.0 * n) / (q * q * q);
        return {a * cs / q, 2.0 * rho * f1, 2.0 * f1 + 4.0 * s * f2};
    }
};

}  // namespace vkiso::objects
