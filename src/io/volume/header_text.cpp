#include "header_text.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>

namespace vkiso::io {

namespace {
bool space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\v' || c == '\f'; }

std::string shown(std::string_view text) {
    // Keep the one-line error short and printable whatever the file holds.
    std::string s(text.substr(0, 40));
    for (char& c : s)
        if (!std::isprint(static_cast<unsigned char>(c))) c = '?';
    return text.size() > 40 ? s + "..." : s;
}
}  // namespace

std::string_view trim(std::string_view s) {
    while (!s.empty() && space(s.front())) s.remove_prefix(1);
    while (!s.empty() && space(s.back())) s.remove_suffix(1);
    return s;
}

std::string lower_case(std::string_view s) {
    std::string out(s);
    std::transform(out.begin(), out.end(), out.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    return out;
}

std::vector<std::string_view> words(std::string_view s) {
    std::vector<std::string_view> out;
    std::size_t i = 0;
    while (i < s.size()) {
        while (i < s.size() && space(s[i])) ++i;
        const std::size_t start = i;
        while (i < s.size() && !space(s[i])) ++i;
        if (i > start) out.push_back(s.substr(start, i - start));
    }
    return out;
}

double parse_double(std::string_view text, const std::string& name, std::string_view field) {
    text = trim(text);
    if (!text.empty() && text.front() == '+') text.remove_prefix(1);
    double v = 0;
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
    if (ec != std::errc() || end != text.data() + text.size() || text.empty() || !std::isfinite(v))
        throw Error(name + ": " + std::string(field) + " '" + shown(text) + "' is not a finite number");
    return v;
}

long long parse_integer(std::string_view text, const std::string& name, std::string_view field) {
    text = trim(text);
    if (!text.empty() && text.front() == '+') text.remove_prefix(1);
    long long v = 0;
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
    if (ec == std::errc::result_out_of_range && end == text.data() + text.size())
        throw Error(name + ": " + std::string(field) + " '" + shown(text) + "' is too " +
                    (text.front() == '-' ? "small" : "large") + " (beyond 64-bit integers)");
    if (ec != std::errc() || end != text.data() + text.size() || text.empty())
        throw Error(name + ": " + std::string(field) + " '" + shown(text) + "' is not an integer");
    return v;
}

std::size_t parse_size(std::string_view text, const std::string& name, std::string_view field) {
    text = trim(text);
    if (!text.empty() && text.front() == '-') {
        parse_integer(text, name, field);  // says "not an integer" for "-x"
        throw Error(name + ": " + std::string(field) + " '" + shown(text) + "' is negative");
    }
    if (!text.empty() && text.front() == '+') text.remove_prefix(1);
    // Unsigned, so every size the 64-bit count could hold parses; the callers
    // then say which sizes are too large for them.
    std::uint64_t v = 0;
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
    if (ec == std::errc::result_out_of_range && end == text.data() + text.size())
        throw Error(name + ": " + std::string(field) + " '" + shown(text) + "' is too large (beyond 64 bits)");
    if (ec != std::errc() || end != text.data() + text.size() || text.empty())
        throw Error(name + ": " + std::string(field) + " '" + shown(text) + "' is not an integer");
    return std::size_t(v);
}

std::vector<double> parse_doubles(std::string_view text, std::size_t n, const std::string& name,
                                  std::string_view field) {
    std::string cleaned(text);
    for (char& c : cleaned)
        if (c == ',' || c == '(' || c == ')') c = ' ';
    std::vector<double> out;
    for (const auto w : words(cleaned)) out.push_back(parse_double(w, name, field));
    if (out.size() != n)
        throw Error(name + ": " + std::string(field) + " has " + std::to_string(out.size()) + " numbers, expected " +
                    std::to_string(n));
    return out;
}

}  // namespace vkiso::io
