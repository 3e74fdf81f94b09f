#include "strata/preview/material_point.h"

#include <cmath>
#include <stdexcept>

namespace strata::preview {

Stack load_stack_at(const std::string& path, const std::optional<std::pair<double, double>>& uv) {
    const MaterialTemplate t = load_material_template(path);
    if (t.textured() && !uv)
        throw MaterialError(path + ": " + t.textures.front().path +
                            ": is textured; pass --uv U,V to study the material at one point (or use `strata render`)");
    try {
        return Stack(uv ? t.at(uv->first, uv->second) : t.base);
    } catch (const std::invalid_argument& e) {
        throw MaterialError(path + ": " + e.what());
    }
}

std::pair<double, double> parse_uv(const std::string& text, const std::string& option) {
    const auto comma = text.find(',');
    auto number = [&](const std::string& s) {
        char* end = nullptr;
        const double v = std::strtod(s.c_str(), &end);
        if (s.empty() || end != s.c_str() + s.size() || !std::isfinite(v) || v < 0 || v > 1)
            throw std::invalid_argument(option + ": expected U,V with numbers in [0, 1], got \"" + text + "\"");
        return v;
    };
    if (comma == std::string::npos)
        throw std::invalid_argument(option + ": expected U,V with numbers in [0, 1], got \"" + text + "\"");
    return {number(text.substr(0, comma)), number(text.substr(comma + 1))};
}

}  // namespace strata::preview
