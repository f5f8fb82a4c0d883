// Small text helpers shared by the text-header readers (NRRD, MetaImage).
#pragma once

#include <vkiso/vkiso.hpp>

#include <string>
#include <string_view>
#include <vector>

namespace vkiso::io {

std::string_view trim(std::string_view s);
std::string lower_case(std::string_view s);

// Whitespace-separated words.
std::vector<std::string_view> words(std::string_view s);

// Parses one whole number or throws vkiso::Error "NAME: FIELD 'TEXT' is not ...".
double parse_double(std::string_view text, const std::string& name, std::string_view field);
std::size_t parse_size(std::string_view text, const std::string& name, std::string_view field);
long long parse_integer(std::string_view text, const std::string& name, std::string_view field);

// Exactly `n` numbers from `text` (separated by spaces, commas or parentheses).
std::vector<double> parse_doubles(std::string_view text, std::size_t n, const std::string& name, std::string_view field);

}  // namespace vkiso::io
