// The method list: methods.txt gives the names and their order, and each
// name's scheme comes from the <method>.cpp that registered it.
#include "generator.hpp"

#include <algorithm>
#include <cctype>
#include <fstream>
#include <map>
#include <sstream>

namespace vkiso::generator {

namespace {

std::map<std::string, MakeScheme>& schemes() {
    static std::map<std::string, MakeScheme> registry;  // filled before main, in any order
    return registry;
}

}  // namespace

bool register_scheme(const std::string& name, MakeScheme make) {
    check(schemes().emplace(name, make).second, "two schemes for " + name);
    return true;
}

std::string upper(std::string s) {
    for (char& c : s) c = char(std::toupper(static_cast<unsigned char>(c)));
    return s;
}

int max_triangles(const Scheme& s) {
    switch (s.kind) {
        case Kind::cube: return s.cube.max_triangles;
        case Kind::tetrahedra: return 2 * s.tets_per_point;
    }
    fail("no such kind");
}

std::vector<Method> read_methods(const std::string& path) {
    std::ifstream f(path);
    if (!f) fail("cannot read " + path);
    std::vector<Method> methods;
    for (std::string line; std::getline(f, line);) {
        line = line.substr(0, line.find('#'));
        std::istringstream words(line);
        std::string name, title, word;
        if (!(words >> name)) continue;
        while (words >> word) title += (title.empty() ? "" : " ") + word;
        bool ident = name[0] >= 'a' && name[0] <= 'z';
        for (char c : name) ident &= (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9');
        check(ident, path + ": '" + name + "' is no method name (a lower-case letter, then letters and digits)");
        for (const Method& m : methods) check(m.name != name, path + " names " + name + " twice");
        const auto scheme = schemes().find(name);
        check(scheme != schemes().end(), path + " names " + name + ", for which no src/tables/" + name + ".cpp registers a scheme");
        methods.push_back({name, title, scheme->second()});
    }
    for (const auto& scheme : schemes()) {
        const std::string& name = scheme.first;  // not a structured binding: clang's lambdas cannot capture one
        check(std::any_of(methods.begin(), methods.end(), [&](const Method& m) { return m.name == name; }),
              "src/tables has a scheme for " + name + ", which " + path + " does not list");
    }
    return methods;
}

}  // namespace vkiso::generator
