#include <vkiso/vkiso.hpp>

#include <string>

namespace vkiso {

std::string_view method_name(Method m) {
    if (std::size_t(m) >= kMethodCount) throw Error("invalid method value " + std::to_string(int(m)));
    return kMethodNames[std::size_t(m)];
}

Method parse_method(std::string_view name) {
    for (Method m : kAllMethods)
        if (method_name(m) == name) return m;
    throw Error("unknown method '" + std::string(name) + "'; expected " + std::string(kMethodChoices));
}

}  // namespace vkiso
