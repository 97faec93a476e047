// SPDX-License-Identifier: GPL-3.0-or-later
// JSON output through nlohmann::json: strings escaped by the library,
// doubles written round-trip (max_digits10), keys in the order written.
// JSON has no NaN or infinity: a non-finite number is written as null (a
// result that is not a number must not become an unreadable file); the
// writers document which keys can be null.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "core/Error.hpp"

namespace snapfoam::shell::json {

using Json = nlohmann::ordered_json;

/// v, or null when v is NaN or infinite.
inline Json number(double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); }

/// An array of numbers (non-finite entries as null).
inline Json array(const Eigen::Ref<const Eigen::VectorXd>& v)
{
    Json a = Json::array();
    for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(number(v[i]));
    return a;
}

/// Writes `value` to `path` (indented, newline-terminated); InputError when
/// the file cannot be written.
inline void writeFile(const std::string& path, const Json& value, int indent = 2)
{
    std::ofstream os(path);
    if (!os) throw InputError("cannot write " + path);
    os << value.dump(indent) << '\n';
    if (!os) throw InputError("error while writing " + path);
}

}  // namespace snapfoam::shell::json
