#include "atomic_file.hpp"

#include <vkiso/vkiso.hpp>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <string>
#include <unistd.h>

namespace vkiso::io {

void write_atomically(const std::filesystem::path& path, const std::function<void(std::ostream&)>& write) {
    const std::filesystem::path tmp = path.string() + ".tmp-" + std::to_string(::getpid());
    auto fail = [&](const std::string& why) {
        std::error_code ignored;
        std::filesystem::remove(tmp, ignored);
        throw Error("cannot write '" + path.string() + "': " + why);
    };
    {
        std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
        if (!out) fail(std::strerror(errno));
        try {
            write(out);
        } catch (const std::exception& e) {
            out.close();
            fail(e.what());
        }
        out.flush();
        if (!out) fail("write failed (disk full?)");
    }
    std::error_code ec;
    std::filesystem::rename(tmp, path, ec);
    if (ec) fail(ec.message());
}

}  // namespace vkiso::io
