// SPDX-License-Identifier: GPL-3.0-or-later
// Numbers in messages and notes: a few significant digits, not std::to_string's
// six decimals (which prints 2.1e-05 as 0.000021 and 3e7 as 30000000.000000).
#pragma once

#include <iomanip>
#include <sstream>
#include <string>

namespace snapfoam::shell {

inline std::string formatNumber(double v, int digits = 4)
{
    std::ostringstream os;
    os << std::setprecision(digits) << v;
    return os.str();
}

}  // namespace snapfoam::shell
