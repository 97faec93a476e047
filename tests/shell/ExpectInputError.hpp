// SPDX-License-Identifier: GPL-3.0-or-later
// One check for the test files: f throws snapfoam::shell::InputError and its
// message names what is wrong (contains fragment).
#pragma once

#include "core/Error.hpp"

#include <gtest/gtest.h>

#include <functional>
#include <string>

namespace snapfoam::shell::testing {

inline void expectInputError(const std::function<void()>& f, const std::string& fragment)
{
    try {
        f();
        ADD_FAILURE() << "no InputError; expected one mentioning '" << fragment << "'";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos)
            << "message '" << e.what() << "' does not mention '" << fragment << "'";
    }
}

}  // namespace snapfoam::shell::testing
