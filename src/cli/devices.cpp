// vkiso devices: the Vulkan devices vkiso can see, and what it knows of them.
#include "commands.hpp"
#include "json_out.hpp"

#include <vkiso/gpu.hpp>

#include <nlohmann/json.hpp>

#include <cstdio>
#include <iostream>
#include <memory>
#include <string>

namespace vkiso::cli {

void add_devices(CLI::App& app) {
    auto json = std::make_shared<bool>(false);
    CLI::App* cmd = app.add_subcommand("devices", "List the Vulkan devices vkiso can use");
    cmd->add_flag("--json", *json, "Print one JSON object");
    cmd->callback([json] {
        const auto devices = gpu::list_devices();
        if (*json) {
            nlohmann::json list = nlohmann::json::array();
            for (const auto& d : devices)
                list.push_back({{"index", d.index},
                                {"name", d.name},
                                {"type", std::string(gpu::device_type_name(d.type))},
                                {"driver", d.driver},
                                {"driver_info", d.driver_info},
                                {"api_version", d.api_version},
                                {"select_as", gpu::select_as(d)},
                                {"usable", d.usable},
                                {"why_unusable", d.why_unusable},
                                {"subgroup_size", d.subgroup_size},
                                {"subgroup_arithmetic", d.subgroup_arithmetic},
                                {"max_storage_buffer_range", d.max_storage_buffer_range},
                                {"max_memory_allocation_size", d.max_memory_allocation_size},
                                {"device_local_bytes", d.device_local_heap_bytes}});
            print_json(nlohmann::json{{"devices", list}});
            return;
        }
        if (devices.empty()) std::printf("no Vulkan devices\n");
        for (const auto& d : devices) {
            const std::string as = gpu::select_as(d).empty() ? "-" : gpu::select_as(d);
            std::printf("%u: %s [%s] driver %s (%s), Vulkan %s, select as %s\n", d.index, d.name.c_str(),
                        std::string(gpu::device_type_name(d.type)).c_str(),
                        d.driver.c_str(), d.driver_info.c_str(), d.api_version.c_str(), as.c_str());
            std::printf("   subgroup size %u%s, storage buffer range %llu MiB, max allocation %llu MiB, device-local %llu MiB%s%s\n",
                        d.subgroup_size, d.subgroup_arithmetic ? " (arithmetic)" : "",
                        (unsigned long long)(d.max_storage_buffer_range >> 20),
                        (unsigned long long)(d.max_memory_allocation_size >> 20),
                        (unsigned long long)(d.device_local_heap_bytes >> 20), d.usable ? "" : ", unusable: ",
                        d.why_unusable.c_str());
        }
    });
}

}  // namespace vkiso::cli
