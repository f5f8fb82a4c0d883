#include <vkiso/vkiso.hpp>

#include <string>

namespace vkiso {

std::string_view method_name(Method m) {
    switch (m) {
        case Method::mc: return "mc";
        case Method::mt5: return "mt5";
        case Method::mt6: return "mt6";
        case Method::ccl: return "ccl";
    }
    throw Error("invalid method value " + std::to_string(int(m)));
}

Method parse_method(std::string_view name) {
    for (Method m : kAllMethods)
        if (method_name(m) == name) return m;
    throw Error("unknown method '" + std::string(name) + "'; expected mc, mt5, mt6 or ccl");
}

}  // namespace vkiso
